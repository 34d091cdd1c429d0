#!/usr/bin/env bash
# The C++ and Python tests under sanitizers, each build in its own directory (GCC, ccache):
#
#   scripts/test_sanitize.sh            ASan + UBSan (build-asan/): every GoogleTest with
#                                       LeakSanitizer on, then tests/python
#   scripts/test_sanitize.sh --thread   TSan (build-tsan/, the Python module only):
#                                       tests/python/test_concurrency.py
#
# (scripts/test.sh --sanitize [--thread] runs this.) Any sanitizer report fails the run: UBSan is
# built with -fno-sanitize-recover, ASan and TSan stop at their first report. The Python
# module of these builds stays in the build directory; a sitecustomize.py there makes
# `import meshseg._native` load it instead of addon/meshseg's, with the sanitizer runtime
# preloaded (CPython is not built with it). CPython's own allocations at exit are not freed,
# so LeakSanitizer is off in the Python run; the C++ tests keep it on.
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)

MODE=address
case "${1:-}" in
  "") ;;
  --thread) MODE=thread ;;
  *) echo "usage: scripts/test_sanitize.sh [--thread]" >&2; exit 2 ;;
esac
if [[ $MODE == address ]]; then BUILD=build-asan RUNTIME=libasan.so TARGETS=(all)
else BUILD=build-tsan RUNTIME=libtsan.so TARGETS=(_native)
fi
PYTHON=/usr/bin/python3
# MESHSEG_SANITIZE_SUITES: which suites of the ASan run (default both).
SUITES=${MESHSEG_SANITIZE_SUITES:-native python}
SKIP_PYTHON=0

./scripts/setup.sh >/dev/null || exit 1  # the Debian packages (and the normal build)

# Wall and CPU seconds of one step, printed after it.
timed() {
  local label=$1 rc wall user sys
  shift
  /usr/bin/time -f "%e %U %S" -o "$BUILD/.time" "$@"
  rc=$?
  read -r wall user sys < <(tail -1 "$BUILD/.time")  # after "Command exited with ..." if any
  echo "$label: $wall s wall, $user + $sys s CPU (user + sys), load $(cut -d' ' -f1 /proc/loadavg)"
  return $rc
}

# ---- build: -O1 (ASan's usual; -O0 makes Eigen far too slow), line tables, assertions on ------
mkdir -p "$BUILD"
if [[ ! -f $BUILD/CMakeCache.txt ]]; then
  launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Sanitize -DMESHSEG_SANITIZE=$MODE \
    -DCMAKE_CXX_FLAGS_SANITIZE="-O1 -g1 -D_GLIBCXX_ASSERTIONS" \
    "${launcher[@]}" -DMESHSEG_BUILD_BENCH=OFF \
    -DPython_EXECUTABLE=$PYTHON >/dev/null || exit 1
fi
export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$(dirname "$ROOT")}
log=$BUILD/build.log
if ! timed "sanitize ($MODE): build" \
     bash -c 'exec cmake --build "$0" -j"$1" --target "${@:3}" >"$2" 2>&1' \
       "$BUILD" "$(nproc)" "$log" "${TARGETS[@]}"; then
  tail -40 "$log" >&2
  echo "test_sanitize.sh: the $MODE build failed (log $log)" >&2
  exit 1
fi
module=$(ls "$BUILD"/_native*.so) || exit 1

# ---- `import meshseg._native` loads the sanitized module --------------------------------------
mkdir -p "$BUILD/python"
cat >"$BUILD/python/sitecustomize.py" <<EOF
# Written by scripts/test_sanitize.sh: meshseg._native is the $MODE build's module.
import importlib.abc
import importlib.util
import sys


class _SanitizedNative(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name == "meshseg._native":
            return importlib.util.spec_from_file_location(name, "$ROOT/$module")
        return None


sys.meta_path.insert(0, _SanitizedNative())
EOF
# libstdc++ preloaded too: else the runtime finds no __cxa_throw to intercept (python3 does not
# link libstdc++) and stops at the first C++ exception.
runtime="$(g++ -print-file-name=$RUNTIME) $(g++ -print-file-name=libstdc++.so)"
if [[ $MODE == thread ]]; then
  # TBB's allocator as plain malloc / free, so that TSan sees blocks change threads
  # (tests/tsan_tbbmalloc.c says why).
  gcc -shared -fPIC -O1 -Wl,-soname,libtbbmalloc.so.2 -o "$BUILD/libtbbmalloc.so.2" \
    tests/tsan_tbbmalloc.c || exit 1
  runtime+=" $ROOT/$BUILD/libtbbmalloc.so.2"
fi
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
python_env=(env PYTHONPATH="$ROOT/$BUILD/python${PYTHONPATH:+:$PYTHONPATH}" LD_PRELOAD="$runtime")

# Reports go to $BUILD/report.<pid> (pytest captures the test process's stderr, and a
# sanitizer stops the process before pytest can show it); printed below.
rm -f "$BUILD"/report.*
failed=()
if [[ $MODE == address ]]; then
  # ---- C++ tests, leaks detected (in the build directory, as ctest runs them) -----------------
  if [[ " $SUITES " == *" native "* ]]; then
    # One shard of the tests per core (GoogleTest's own sharding), each its own process: the
    # run is serial code under ASan for the most part, so the shards halve its wall time here.
    timed "sanitize (address): GoogleTest" \
      env ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:detect_stack_use_after_return=1 \
      bash -c 'cd "$0" || exit 1
        shards=$(nproc) pids=() rc=0
        for ((i = 0; i < shards; i++)); do
          GTEST_TOTAL_SHARDS=$shards GTEST_SHARD_INDEX=$i ./meshseg_tests --gtest_brief=1 \
            >"gtest-shard-$i.log" 2>&1 &
          pids+=($!)
        done
        for i in "${!pids[@]}"; do
          wait "${pids[$i]}" || rc=1
          echo "-- shard $i of $shards"; cat "gtest-shard-$i.log"
        done
        exit $rc' "$BUILD" || failed+=(native)
  fi
  # ---- Python tests ----------------------------------------------------------------------------
  [[ " $SUITES " == *" python "* ]] || SKIP_PYTHON=1
  if ((SKIP_PYTHON)); then :
  elif ! "${python_env[@]}" PYTHONPATH="$ROOT/$BUILD/python:$ROOT/addon" ASAN_OPTIONS=detect_leaks=0 $PYTHON -c \
       "import meshseg._native as n, sys; sys.exit(n.__file__ != '$ROOT/$module')"; then
    echo "test_sanitize.sh: the sanitized module did not load" >&2; exit 1
  else
    timed "sanitize (address): pytest tests/python" \
    "${python_env[@]}" ASAN_OPTIONS=detect_leaks=0:halt_on_error=1:log_path=$ROOT/$BUILD/report \
    UBSAN_OPTIONS=$UBSAN_OPTIONS:log_path=$ROOT/$BUILD/report \
    $PYTHON -m pytest -q -p no:cacheprovider \
    tests/python || failed+=(python)
  fi
else
  # One TBB thread (libtbb is not built with TSan: its task hand-overs would be reported as
  # races); the Python threads of the test are what meets in our code. tests/tsan.supp: Embree;
  # TBB's allocations go through tests/tsan_tbbmalloc.c (above).
  timed "sanitize (thread): pytest test_concurrency.py" \
    "${python_env[@]}" MESHSEG_TEST_MAX_THREADS=1 \
    TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:log_path=$ROOT/$BUILD/report:suppressions=$ROOT/tests/tsan.supp \
    $PYTHON -m pytest -q -p no:cacheprovider tests/python/test_concurrency.py || failed+=(python)
fi

for report in "$BUILD"/report.*; do
  [[ -f $report ]] && { echo "== $report"; cat "$report"; }
done
if ((${#failed[@]})); then
  echo "test_sanitize.sh ($MODE): FAILED: ${failed[*]}"
  exit 1
fi
echo "test_sanitize.sh ($MODE): clean"
