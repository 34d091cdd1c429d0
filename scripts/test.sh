#!/usr/bin/env bash
# Every test suite: GoogleTest (ctest), pytest on the Python package, pytest inside headless
# Blender; with MESHSEG_TEST_PACKAGING=1 also tests/packaging. Set-up first. Exits non-zero when any suite fails.
set -uo pipefail
cd "$(dirname "$0")/.."
# --sanitize [--thread]: the C++ and Python tests under ASan + UBSan (or TSan) instead.
[[ "${1:-}" == --sanitize ]] && exec ./scripts/test_sanitize.sh "${@:2}"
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

# Optional (MESHSEG_TEST_PACKAGING=1): the wheel (built and repaired), `pip install .`, and the
# 4.2+ extension installed into bpy 4.2 LTS and 4.5 LTS (cached venvs, ~600 MB the first time).
if [[ "${MESHSEG_TEST_PACKAGING:-0}" == 1 ]]; then
  echo "== packaging tests (wheel, pip install ., extension in bpy 4.2 and 4.5)"
  { ./scripts/blender_envs.sh >/dev/null && /usr/bin/python3 -m pytest -q tests/packaging; } || failed+=(packaging)
fi

if ((${#failed[@]})); then
  echo "test.sh: FAILED suites: ${failed[*]}"
  exit 1
fi
echo "test.sh: all suites passed"
