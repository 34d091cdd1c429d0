#!/usr/bin/env bash
# Coverage-guided fuzzing of every reader, the Mesh constructor, segment() and the skeleton
# pipeline: libFuzzer targets built with clang, ASan and UBSan (fuzz/CMakeLists.txt, in
# build-fuzz/), and atheris targets for the Python readers (normal build of the module).
#
#   scripts/fuzz.sh [SECONDS] [TARGET...]     (default 600 s each, every target, one at a time)
#
# Targets: off obj ply labels mesh segment skeleton (C++), pc2 mdd obj_frames model
# vertex_labels (Python). Each run starts from the committed seeds fuzz/corpus/<target>/ and a
# working corpus build-fuzz/corpus/<target>/ that grows across runs; crashes, leaks and
# undefined behaviour land in build-fuzz/artifacts/<target>/. Prints per target the
# executions, exec/s, coverage (cov, ft), corpus size and findings; exits 1 on any finding.
# Runs under `nice -n 10` (MESHSEG_FUZZ_NICE to change).
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)

SECONDS_EACH=${1:-600}
shift || true
CPP_TARGETS=(off obj ply labels mesh segment skeleton)
PY_TARGETS=(pc2 mdd obj_frames model vertex_labels)
TARGETS=("$@")
((${#TARGETS[@]})) || TARGETS=("${CPP_TARGETS[@]}" "${PY_TARGETS[@]}")
NICE=${MESHSEG_FUZZ_NICE:-10}
OUT=build-fuzz

is_cpp() { [[ " ${CPP_TARGETS[*]} " == *" $1 "* ]]; }
is_py() { [[ " ${PY_TARGETS[*]} " == *" $1 "* ]]; }
need_cpp=0 need_py=0
for t in "${TARGETS[@]}"; do
  if is_cpp "$t"; then need_cpp=1
  elif is_py "$t"; then need_py=1
  else echo "fuzz.sh: unknown target '$t' (${CPP_TARGETS[*]} ${PY_TARGETS[*]})" >&2; exit 2
  fi
done

# ---- what is missing: clang 16 and its fuzzer runtime (Debian), atheris (PyPI) ---------------
# clang 16, not bookworm's default 14: the library captures structured bindings in lambdas
# (C++20, accepted by GCC 12 in C++17 mode), which clang supports from 16 on.
CLANG_VERSION=16
if ((need_cpp)) && ! { command -v clang++-$CLANG_VERSION >/dev/null &&
                       ls /usr/lib/llvm-$CLANG_VERSION/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a \
                          >/dev/null 2>&1; }; then
  echo "fuzz.sh: installing clang-$CLANG_VERSION and libclang-rt-$CLANG_VERSION-dev"
  SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends \
    clang-$CLANG_VERSION libclang-rt-$CLANG_VERSION-dev >/dev/null || exit 1
fi
if ((need_py)); then
  if ! /usr/bin/python3 -c "import atheris" 2>/dev/null; then
    echo "fuzz.sh: installing atheris for /usr/bin/python3"
    /usr/bin/python3 -m pip install -q --break-system-packages atheris || exit 1
  fi
  ./scripts/setup.sh || exit 1  # the Python module the atheris targets load
fi

# ---- build -------------------------------------------------------------------------------------
if ((need_cpp)); then
  if [[ ! -f $OUT/CMakeCache.txt ]]; then
    CC=clang-$CLANG_VERSION CXX=clang++-$CLANG_VERSION cmake -S fuzz -B $OUT >/dev/null || exit 1
  fi
  build_targets=()
  for t in "${TARGETS[@]}"; do is_cpp "$t" && build_targets+=("fuzz_$t"); done
  log=$(mktemp)
  if ! nice -n "$NICE" cmake --build $OUT -j2 --target "${build_targets[@]}" >"$log" 2>&1; then
    cat "$log" >&2; rm -f "$log"
    echo "fuzz.sh: the fuzz build failed" >&2; exit 1
  fi
  rm -f "$log"
fi

# ---- run ---------------------------------------------------------------------------------------
# halt_on_error etc.: the first error of either sanitizer ends the run with an artifact.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:halt_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
summary=()
findings=0
for t in "${TARGETS[@]}"; do
  corpus=$OUT/corpus/$t artifacts=$OUT/artifacts/$t log=$OUT/logs/$t.log
  mkdir -p "$corpus" "$artifacts" "$(dirname "$log")"
  dict=()
  [[ -f fuzz/dict/$t.dict ]] && dict=(-dict=fuzz/dict/$t.dict)
  flags=(-max_total_time="$SECONDS_EACH" -timeout=30 -rss_limit_mb=2560 -max_len=4096
         -print_final_stats=1 -artifact_prefix="$artifacts/" "${dict[@]}")
  if is_cpp "$t"; then
    cmd=("$OUT/fuzz_$t")
  else
    cmd=(/usr/bin/python3 "fuzz/fuzz_$t.py")
  fi
  echo "== $t: ${SECONDS_EACH} s"
  start=$(date +%s)
  nice -n "$NICE" "${cmd[@]}" "${flags[@]}" "$corpus" "fuzz/corpus/$t" >"$log" 2>&1
  rc=$?
  elapsed=$(( $(date +%s) - start ))
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  speed=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' <<<"$last" | grep -o '[0-9]*')
  ft=$(grep -o 'ft: [0-9]*' <<<"$last" | grep -o '[0-9]*')
  corp=$(grep -o 'corp: [0-9]*' <<<"$last" | grep -o '[0-9]*')  # libFuzzer's, after reduction
  crashes=$(ls "$artifacts" | wc -l)
  if ((rc != 0 || crashes > 0)); then
    findings=$((findings + 1))
    echo "   FINDING (exit $rc); log $log, artifacts $artifacts/:"
    grep -E 'ERROR: |runtime error|SUMMARY|Uncaught|invariant broken|Traceback' "$log" | head -5 | sed 's/^/   /'
  fi
  summary+=("$(printf '%-14s %6s %12s %8s %7s %7s %7s %7s' "$t" "$elapsed" "${runs:-?}" \
               "${speed:-?}" "${cov:-?}" "${ft:-?}" "${corp:-?}" "$crashes")")
done

echo
printf '%-14s %6s %12s %8s %7s %7s %7s %7s\n' target seconds executions exec/s cov ft corpus findings
printf '%s\n' "${summary[@]}"
((findings == 0)) || { echo "fuzz.sh: $findings target(s) with findings (see build-fuzz/logs)"; exit 1; }
echo "fuzz.sh: no crash, leak or undefined behaviour"
