#!/usr/bin/env bash
# Every test suite: GoogleTest (ctest), pytest on the Python package, pytest inside headless
# Blender. Set-up first. Exits non-zero when any suite fails.
set -uo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh || exit 1
BUILD_DIR=${MESHSEG_BUILD_DIR:-build}

failed=()
echo "== native tests (ctest)"
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)" || failed+=(native)

echo "== Python tests (pytest)"
/usr/bin/python3 -m pytest -q tests/python || failed+=(python)

echo "== Blender tests (headless Blender, pytest inside)"
blender -b --factory-startup --python-exit-code 1 --python tests/blender/run_in_blender.py \
  -- -q tests/blender || failed+=(blender)

if ((${#failed[@]})); then
  echo "test.sh: FAILED suites: ${failed[*]}"
  exit 1
fi
echo "test.sh: all suites passed"
