#!/usr/bin/env bash
# Builds every libFuzzer harness in fuzz/ (clang-14, ASan + UBSan, in build-fuzz), makes the
# seed corpora from ../shared/data and samples/, runs each target for SECONDS (default 60)
# and prints per target: executions, coverage (cov = edges, ft = features), corpus size and
# crashes. Exits 1 when any target found something (inputs in build-fuzz/fuzz/runs/NAME/artifacts).
#
#   scripts/fuzz.sh [SECONDS] [TARGET...]
#   PARALLEL=2 RUNS=1000000 scripts/fuzz.sh 600     # the long run: 1M executions or 10 min each
#   scripts/fuzz.sh --smoke [SECONDS]                # CI (.ci/run): ctest's fuzz.* tests, SECONDS (5) each
# clang-14 and libFuzzer are installed first when missing (scripts/install_packages.sh).
#
# A finding is fixed in the reader and its input copied to fuzz/regression/NAME/, which the
# normal build replays under ctest (fuzz_regression.NAME).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
smoke=0
if [[ ${1:-} == --smoke ]]; then
  smoke=1
  shift
fi
seconds=${1:-$((smoke == 1 ? 5 : 60))}
shift || true
configure=()
if [[ $smoke == 1 ]]; then
  # ctest runs every target, so the smoke run takes no target list.
  [[ $# == 0 ]] || { echo "usage: scripts/fuzz.sh --smoke [SECONDS]" >&2; exit 2; }
  configure=(-DPRIME_FUZZ_SECONDS="$seconds")
fi
parallel=${PARALLEL:-1}
runs=${RUNS:--1}
build=${BUILD_DIR:-build-fuzz}
launcher=()
command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)

bash scripts/install_packages.sh clang-14 libfuzzer-14-dev libclang-rt-14-dev python3
started=$SECONDS
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++-14 "${launcher[@]}" \
  -DPRIME_FUZZ=ON -DPRIME_BUILD_TESTS=ON -DPRIME_BUILD_BENCHMARKS=OFF "${configure[@]}" > /dev/null
targets=("$@")
if [[ ${#targets[@]} == 0 ]]; then
  # Every target the configuration builds (fuzz/CMakeLists.txt lists them).
  mapfile -t targets < "$build/fuzz/targets.txt"
fi
cmake --build "$build" -j "${JOBS:-2}" --target "${targets[@]/#/fuzz_}"
echo "fuzz: configured and built ${#targets[@]} targets in $((SECONDS - started)) s" >&2
# ASan's leak check runs at exit of each libFuzzer process (and per input with -detect_leaks).
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
if [[ $smoke == 1 ]]; then
  # fuzz.seeds makes the seed corpora, then fuzz.NAME runs each target; any crash, leak,
  # sanitizer report or timeout fails its test (fuzz/run_target.sh).
  started=$SECONDS
  status=0
  ctest --test-dir "$build" -R '^fuzz\.' --output-on-failure -j "${JOBS:-2}" || status=$?
  echo "fuzz: smoke run (${seconds} s per target) took $((SECONDS - started)) s" >&2
  exit $status
fi
python3 fuzz/make_seeds.py fuzz "$build/fuzz/seeds" > /dev/null

summary="$build/fuzz/summary.txt"
: > "$summary"
status=0
run_one() {
  sh fuzz/run_target.sh "$root/$build/fuzz/fuzz_$1" "$1" "$seconds" "$root/$build/fuzz/runs" \
    "$root/$build/fuzz/seeds" "$root/fuzz/regression/$1" "$runs" >> "$summary"
}
pids=()
for name in "${targets[@]}"; do
  run_one "$name" &
  pids+=($!)
  if [[ ${#pids[@]} -ge $parallel ]]; then
    wait "${pids[0]}" || status=1
    pids=("${pids[@]:1}")
  fi
done
for pid in "${pids[@]}"; do wait "$pid" || status=1; done
echo "fuzz: ${seconds} s per target (runs cap ${runs}), ASan + UBSan"
cat "$summary"
exit $status
