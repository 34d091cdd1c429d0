#!/usr/bin/env bash
# Set-up: install the Debian packages meshseg needs that are missing (only those), then
# configure and build in Release. Idempotent; quick when nothing changed.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(cmake g++ make ccache
          libopenmesh-dev libeigen3-dev pybind11-dev python3-dev python3-venv python3-numpy python3-pytest python3-distributed
          libembree-dev libtbb-dev libgtest-dev libcgal-dev blender)

missing=()
for package in "${PACKAGES[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$package" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$package")
done
if ((${#missing[@]})); then
  echo "setup: installing missing Debian packages: ${missing[*]}"
  SUDO=""
  if [[ $(id -u) -ne 0 ]]; then
    command -v sudo >/dev/null || { echo "setup: need root (or sudo) to install ${missing[*]}" >&2; exit 1; }
    SUDO=sudo
  fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

BUILD_DIR=${MESHSEG_BUILD_DIR:-build}
if [[ ! -f "$BUILD_DIR/CMakeCache.txt" ]]; then
  echo "setup: configuring the build in $BUILD_DIR/ (Release)"
  # Through ccache, as g++ (the name scripts/build_wheel.sh's Ninja build uses): the wheel's
  # build then reuses these objects of the C++ core instead of compiling them again.
  launcher=$(command -v ccache || true)
  CXX=${CXX:-g++} cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release \
    ${launcher:+-DCMAKE_CXX_COMPILER_LAUNCHER=$launcher} -DPython_EXECUTABLE=/usr/bin/python3 >/dev/null
  echo "setup: building the library, the Python module and the tests (a few minutes the first time)"
fi
log=$(mktemp)
trap 'rm -f "$log"' EXIT
# The build's lines go to the log; its progress is shown one line per percentage step, so a
# long first build is seen to move (pipefail: the pipeline fails when the build does).
if ! cmake --build "$BUILD_DIR" -j"$(nproc)" 2>&1 | tee "$log" |
     { grep --line-buffered -oE '^\[ *[0-9]+%\]' || true; } |
     awk '$0 != last { print "setup: build " $0; last = $0; fflush() }'; then
  cat "$log" >&2
  echo "setup: the build failed (full log above)" >&2
  exit 1
fi
grep -E 'warning:' "$log" >&2 || true
ls addon/meshseg/_native*.so >/dev/null
