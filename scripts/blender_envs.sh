#!/usr/bin/env bash
# Blender as a Python module (bpy from PyPI) for the Blender versions the add-on claims, each in
# its own cached venv: ${MESHSEG_VENVS:-/work/venvs}/bpy42 (4.2 LTS) and bpy45 (4.5 LTS), with
# pytest and numpy 1.26 (the numpy those Blender releases bundle; bpy 4.2 from PyPI would
# take numpy 2). Idempotent: a venv whose bpy already matches is left as it is (a second or two).
# bpy needs CPython 3.11 (the one Blender 4.2 to 4.5 embed): BPY_PYTHON, else python3.11, else python3.
# Usage: scripts/blender_envs.sh [42 45 ...]   (default: all); prints the venvs' pythons.
set -euo pipefail
VENVS=${MESHSEG_VENVS:-/work/venvs}
declare -A SPEC=([42]="bpy==4.2.*" [45]="bpy==4.5.*")
NUMPY="numpy==1.26.*"
wanted=("$@")
((${#wanted[@]})) || wanted=(42 45)

source "$(dirname "${BASH_SOURCE[0]}")/lib/python311.sh" "${BPY_PYTHON:-}"
[[ -n "$python" ]] || { echo "blender_envs.sh: bpy needs CPython 3.11; set BPY_PYTHON" >&2; exit 1; }

for version in "${wanted[@]}"; do
  spec=${SPEC[$version]:-}
  [[ -n "$spec" ]] || { echo "blender_envs.sh: unknown version $version (known: ${!SPEC[*]})" >&2; exit 1; }
  venv=$VENVS/bpy$version
  want="${version:0:1}.${version:1}"
  if [[ -x "$venv/bin/python" ]] &&
     "$venv/bin/python" -c "import importlib.metadata as m, sys
sys.exit(not (m.version('bpy').startswith('$want.') and m.version('numpy').startswith('1.26.')
              and m.version('pytest')))" 2>/dev/null; then
    echo "$venv/bin/python"
    continue
  fi
  echo "blender_envs.sh: setting up $venv ($spec, about 300 MB from PyPI)" >&2
  [[ -x "$venv/bin/python" ]] || "$python" -m venv "$venv"
  "$venv/bin/pip" install -q --upgrade pip >&2
  "$venv/bin/pip" install -q "$spec" "$NUMPY" pytest >&2
  echo "$venv/bin/python"
done
