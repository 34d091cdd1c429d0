#!/usr/bin/env bash
# Every test suite: GoogleTest (ctest), pytest on the Python package, and the Blender suite
# (tests/blender) in each Blender the add-on claims, each with the add-on installed from the
# built zip into a temporary user profile: Debian's Blender 3.4 (legacy zip) and bpy 4.2 LTS
# and 4.5 LTS from PyPI (extension zip; cached venvs from scripts/blender_envs.sh, ~600 MB the
# first time). With MESHSEG_TEST_PACKAGING=1 also tests/packaging (wheel, `pip install .`).
# Set-up first. Prints each suite's time; exits non-zero when any suite fails.
set -uo pipefail
cd "$(dirname "$0")/.."
# --sanitize [--thread]: the C++ and Python tests under ASan + UBSan (or TSan) instead.
[[ "${1:-}" == --sanitize ]] && exec ./scripts/test_sanitize.sh "${@:2}"
./scripts/setup.sh || exit 1
BUILD_DIR=${MESHSEG_BUILD_DIR:-build}

failed=()
timings=()
# run NAME COMMAND...: one suite, timed (wall and CPU of the command and its children).
run() {
  local name=$1 start=$SECONDS times_file
  shift
  times_file=$(mktemp)
  /usr/bin/time -q -f "%U %S" -o "$times_file" "$@" || failed+=("$name")
  timings+=("$(printf '%-14s %5d s wall, %7.0f s CPU' "$name" $((SECONDS - start)) \
    "$(awk '{ print $1 + $2 }' "$times_file" 2>/dev/null || echo 0)")")
  rm -f "$times_file"
  echo "== $name: $((SECONDS - start)) s"
}

echo "== native tests (ctest)"
run native ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)"

echo "== Python tests (pytest)"
run python /usr/bin/python3 -m pytest -q tests/python

# The zips the Blender suites install (the wheel's objects are kept in build/wheel-dist).
dist=$BUILD_DIR/test-dist
echo "== packaging the add-on into $dist (scripts/package_addon.sh)"
run package ./scripts/package_addon.sh "$dist"
legacy_zip=$(ls "$dist"/meshseg-*-legacy.zip 2>/dev/null)
extension_zip=$(ls "$dist"/meshseg-*-linux_x64.zip 2>/dev/null)

# blender_suite NAME COMMAND...: the Blender suite with ZIP installed into a fresh profile.
blender_suite() {
  local name=$1 zip=$2 profile
  shift 2
  [[ -f "$zip" ]] || { echo "test.sh: no zip for $name"; failed+=("$name"); return; }
  profile=$(mktemp -d)
  MESHSEG_ADDON_ZIP=$zip BLENDER_USER_RESOURCES=$profile/resources \
    BLENDER_USER_SCRIPTS=$profile/scripts BLENDER_USER_CONFIG=$profile/config run "$name" "$@"
  rm -rf "$profile"
}

echo "== Blender tests in Debian's Blender 3.4 (legacy zip)"
blender_suite blender-3.4 "$legacy_zip" blender -b --factory-startup --python-exit-code 1 \
  --python tests/blender/run_in_blender.py -- -q tests/blender

echo "== bpy venvs (scripts/blender_envs.sh)"
envs=$(./scripts/blender_envs.sh) || failed+=(bpy-venvs)
for python in $envs; do
  version=$("$python" -c 'import importlib.metadata as m; print(m.version("bpy").rsplit(".", 1)[0])')
  echo "== Blender tests in bpy $version (extension zip)"
  blender_suite "bpy-$version" "$extension_zip" "$python" tests/blender/run_in_bpy.py -q tests/blender
done

# Optional (MESHSEG_TEST_PACKAGING=1): the wheel (built and repaired), `pip install .` into a
# fresh venv, and the extension installed from disk and uninstalled in bpy 4.2 and 4.5.
if [[ "${MESHSEG_TEST_PACKAGING:-0}" == 1 ]]; then
  echo "== packaging tests (wheel, pip install ., extension in bpy 4.2 and 4.5)"
  run packaging /usr/bin/python3 -m pytest -q tests/packaging
fi

echo "== times"
printf '  %s\n' "${timings[@]}"
if ((${#failed[@]})); then
  echo "test.sh: FAILED suites: ${failed[*]}"
  exit 1
fi
echo "test.sh: all suites passed"
