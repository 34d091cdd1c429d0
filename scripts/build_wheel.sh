#!/usr/bin/env bash
# The self-contained Linux wheel: dist/meshseg-VERSION-cp311-cp311-manylinux_2_XX_x86_64.whl.
# pip builds it with scikit-build-core (pyproject.toml, CMakeLists.txt) in a venv of build
# tools kept in build/wheel-tools (no build isolation, so the objects kept in build/wheel-dist
# stay valid and a second run recompiles only what changed), then auditwheel repair copies the shared libraries the
# module needs beyond the manylinux set (OpenMesh, Embree, TBB) into the wheel's meshseg.libs/,
# sets the module's RPATH to them, and names the oldest glibc the wheel needs in its tag.
# Usage: scripts/build_wheel.sh [OUT_DIR]      (default dist/; progress on stderr, the wheel's path alone on stdout)
# Needs: the Debian build packages (./scripts/setup.sh installs them) and a CPython 3.11
# (WHEEL_PYTHON, else python3.11, else python3) that can reach PyPI for the build tools.
set -euo pipefail
cd "$(dirname "$0")/.."
out_dir=$(realpath -m "${1:-dist}")

source scripts/lib/python311.sh "${WHEEL_PYTHON:-}"
[[ -n "$python" ]] || { echo "build_wheel.sh: needs CPython 3.11 (Blender 4.2 to 4.5 embed 3.11); set WHEEL_PYTHON" >&2; exit 1; }

# The build requirements of pyproject.toml, CMake and Ninja, auditwheel and patchelf, from PyPI.
tools=build/wheel-tools
if ! "$tools/bin/python" -c 'import scikit_build_core, pybind11, auditwheel' 2>/dev/null ||
   ! "$tools/bin/cmake" --version >/dev/null 2>&1; then
  echo "build_wheel.sh: installing the build tools into $tools" >&2
  "$python" -m venv "$tools"
  "$tools/bin/pip" install -q "scikit-build-core>=0.10" "pybind11>=2.10" cmake ninja auditwheel patchelf >&2
fi
export PATH="$PWD/$tools/bin:$PATH"

raw=build/wheel-raw
rm -rf "$raw"
echo "build_wheel.sh: building (the first build compiles the C++ core: minutes)" >&2
start=$SECONDS
# Through ccache when there (scripts/setup.sh installs it): the core's objects are then those
# of the developer build (same compiler name, flags and absolute paths), not compiled again.
launcher=${CMAKE_CXX_COMPILER_LAUNCHER-$(command -v ccache || true)}
CXX=${CXX:-g++} CMAKE_CXX_COMPILER_LAUNCHER=$launcher \
CMAKE_BUILD_PARALLEL_LEVEL=${CMAKE_BUILD_PARALLEL_LEVEL:-$(nproc)} \
  "$tools/bin/python" -m pip wheel . --no-deps --no-build-isolation -q -w "$raw" \
  --config-settings=build-dir=build/wheel-dist >&2
wheel=$(ls "$raw"/meshseg-*.whl)
echo "build_wheel.sh: built $(basename "$wheel") in $((SECONDS - start)) s; repairing" >&2

mkdir -p "$out_dir"
rm -f "$out_dir"/meshseg-*-linux*.whl "$out_dir"/meshseg-*-manylinux*.whl
"$tools/bin/auditwheel" repair --wheel-dir "$out_dir" "$wheel" >&2
repaired=$(ls "$out_dir"/meshseg-*manylinux*.whl)
"$tools/bin/auditwheel" show "$repaired" | sed 's/^/  /' >&2
echo "build_wheel.sh: wrote $repaired ($(du -h "$repaired" | cut -f1))" >&2
echo "$repaired"
