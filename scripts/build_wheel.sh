#!/usr/bin/env bash
# The self-contained Linux wheel: dist/meshseg-VERSION-cp311-cp311-manylinux_2_XX_x86_64.whl.
# pip builds it with scikit-build-core (pyproject.toml, CMakeLists.txt; objects kept in
# build/wheel-TAG/ between runs), then auditwheel repair copies the shared libraries the
# module needs beyond the manylinux set (OpenMesh, Embree, TBB) into the wheel's meshseg.libs/,
# sets the module's RPATH to them, and names the oldest glibc the wheel needs in its tag.
# Usage: scripts/build_wheel.sh [OUT_DIR]      (default dist/; prints the wheel's path last)
# Needs: the Debian build packages (./scripts/setup.sh installs them) and a CPython 3.11
# (WHEEL_PYTHON, else python3.11, else python3) that can reach PyPI for the build tools.
set -euo pipefail
cd "$(dirname "$0")/.."
out_dir=$(realpath -m "${1:-dist}")

python=${WHEEL_PYTHON:-}
if [[ -z "$python" ]]; then
  for candidate in python3.11 python3; do
    if command -v "$candidate" >/dev/null &&
       "$candidate" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' 2>/dev/null; then
      python=$(command -v "$candidate"); break
    fi
  done
fi
[[ -n "$python" ]] || { echo "build_wheel.sh: needs CPython 3.11 (Blender 4.2 to 4.5 embed 3.11); set WHEEL_PYTHON" >&2; exit 1; }

# auditwheel and patchelf from PyPI, in a venv of their own (kept in build/).
tools=build/wheel-tools
if ! "$tools/bin/auditwheel" --version >/dev/null 2>&1; then
  echo "build_wheel.sh: installing auditwheel and patchelf into $tools"
  "$python" -m venv "$tools"
  "$tools/bin/pip" install -q auditwheel patchelf
fi

raw=build/wheel-raw
rm -rf "$raw"
echo "build_wheel.sh: building with $python (first build: about 5 minutes on 2 cores)"
start=$SECONDS
CMAKE_BUILD_PARALLEL_LEVEL=${CMAKE_BUILD_PARALLEL_LEVEL:-$(nproc)} \
  "$python" -m pip wheel . --no-deps --no-cache-dir -q -w "$raw"
wheel=$(ls "$raw"/meshseg-*.whl)
echo "build_wheel.sh: built $(basename "$wheel") in $((SECONDS - start)) s; repairing"

mkdir -p "$out_dir"
rm -f "$out_dir"/meshseg-*-linux*.whl "$out_dir"/meshseg-*-manylinux*.whl
# PATH: auditwheel runs the patchelf installed beside it.
PATH="$PWD/$tools/bin:$PATH" "$tools/bin/auditwheel" repair --wheel-dir "$out_dir" "$wheel" >&2
repaired=$(ls "$out_dir"/meshseg-*manylinux*.whl)
PATH="$PWD/$tools/bin:$PATH" "$tools/bin/auditwheel" show "$repaired" | sed 's/^/  /' >&2
echo "build_wheel.sh: wrote $repaired ($(du -h "$repaired" | cut -f1))"
echo "$repaired"
