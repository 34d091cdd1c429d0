# Sourced by the packaging scripts: sets `python` to a CPython 3.11 (Blender 4.2 to 4.5 embed
# 3.11): $1 if given, else the first python3.11 or python3 on PATH that is 3.11; empty if none.
python=${1:-}
if [[ -z "$python" ]]; then
  for candidate in python3.11 python3; do
    if command -v "$candidate" >/dev/null &&
       "$candidate" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' 2>/dev/null; then
      python=$(command -v "$candidate"); break
    fi
  done
fi
