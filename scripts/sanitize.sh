#!/usr/bin/env bash
# The sanitizer pass: the whole test suite built with AddressSanitizer + UndefinedBehavior-
# Sanitizer (stage 1: the tests without libtorch and the fuzz regressions, clang, in
# build-fuzz; stage 2: everything, g++, in build-asan), then the web and work-queue tests
# built with ThreadSanitizer (build-tsan: stage 1 the work queue and its tests alone, stage 2
# web_tests and `prime`). Ends with a summary of what was built, what ran and what the sanitizers
# reported; exits non-zero when a build fails, a test fails or a sanitizer reports.
#
#   scripts/sanitize.sh            both passes
#   scripts/sanitize.sh asan|tsan  one of them
#   ASAN_TARGETS="io_tests engine_tests" scripts/sanitize.sh asan
#                                  only those test programs (run directly, not through
#                                  ctest): a quick pass that skips the libtorch builds
#   TSAN_FILTER='WorkQueue*' scripts/sanitize.sh tsan
#                                  a gtest filter for the TSan run of web_tests
#   TSAN_WEB=0 scripts/sanitize.sh tsan
#                                  only the TSan work-queue stage (no libtorch build)
#
# Re-runnable: the build folders are kept, so a second run rebuilds only what changed.
# Both are cold builds with other flags than build/ (ccache helps on a rerun only), at
# -O1 -g1 (ASan's advice: fast enough to run, line numbers in every report) with ${JOBS:-1}
# compile job(s) at normal priority (`NICE=N` lowers it; on a machine whose kernel groups CPU
# per session a nice-19 job in a busy session gets next to none); on a shared machine run it
# in its own session in the background: `setsid scripts/sanitize.sh > sanitize.log 2>&1 &`.
# ASAN_STAGE1=0 skips stage 1 (stage 2 runs those tests too, with g++). Logs of every step are in
# build-fuzz/sanitize/, build-asan/sanitize/ and build-tsan/sanitize/. Suppressions (uninstrumented libraries
# only) are in scripts/sanitizers/, each with the reason it is there.
set -uo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
jobs=${JOBS:-1}
niceness=${NICE:-0}
which=${1:-all}
launcher=() launcher_exe=()
command -v ccache > /dev/null && { launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); launcher_exe=(ccache); }
flags=(-G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG"
       "${launcher[@]}" -DPRIME_BUILD_BENCHMARKS=OFF)

# halt_on_error: the first report fails the test that caused it. Leak checking stays on.
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$root/scripts/sanitizers/lsan.supp:print_suppressions=0"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$root/scripts/sanitizers/tsan.supp"

summary=()
status=0
note() { summary+=("$1"); echo "-- $1"; }
# Sanitizer reports in a log: ASan/LSan/TSan headers and UBSan's "runtime error:" lines.
reports() {
  grep -cE '^==[0-9]+==ERROR: (AddressSanitizer|LeakSanitizer)|^WARNING: ThreadSanitizer|runtime error:' "$@" 2> /dev/null |
    awk -F: '{s += $NF} END {print s + 0}'
}

# Runs test programs (gtest) or libFuzzer targets (over their regression inputs, -runs=0)
# of build folder $1 directly, one log each in $logs.
run_programs() {
  local stage=$1 dir=$2; shift 2
  local programs=("$@")
  if ! nice -n "$niceness" cmake --build "$dir" -j "$jobs" --target "${programs[@]}" > "$logs/build-$stage.log" 2>&1; then
    note "asan ($stage): build of ${programs[*]} in $dir FAILED (tail of $logs/build-$stage.log below)"
    tail -n 30 "$logs/build-$stage.log"; status=1; return
  fi
  for program in "${programs[@]}"; do
    exe=$(find "$dir" -name "$program" -type f -perm -u+x | head -n 1)
    case $program in
      fuzz_*_replay) name=${program#fuzz_}; nice -n "$niceness" "$exe" "fuzz/regression/${name%_replay}" > "$logs/$program.log" 2>&1 ;;
      fuzz_*) name=${program#fuzz_}; nice -n "$niceness" "$exe" -runs=0 "fuzz/regression/$name" > "$logs/$program.log" 2>&1 ;;
      *) nice -n "$niceness" "$exe" --gtest_brief=1 > "$logs/$program.log" 2>&1 ;;
    esac
    rc=$?
    found=$(reports "$logs/$program.log")
    line=$(grep -E '^\[  PASSED  \]|^\[  FAILED  \].*tests?, listed|^replayed|^INFO: seed corpus: files' "$logs/$program.log" | tr '\n' ' ')
    note "asan ($stage): $program exit $rc: ${line:-no summary}; $found sanitizer report(s)"
    if [[ $rc != 0 || $found != 0 ]]; then status=1; tail -n 40 "$logs/$program.log"; fi
  done
}

if [[ $which == all || $which == asan ]]; then
  if [[ -n ${ASAN_TARGETS:-} ]]; then
    echo "== ASan + UBSan: $ASAN_TARGETS (build-asan)"
    logs=build-asan/sanitize
    mkdir -p "$logs"
    rm -f "$logs"/*.log
    cmake -S . -B build-asan "${flags[@]}" -DPRIME_SANITIZE=ON > "$logs/configure.log" 2>&1
    read -r -a programs <<< "$ASAN_TARGETS"
    run_programs targets build-asan "${programs[@]}"
  else
    if [[ ${ASAN_STAGE1:-1} != 0 ]]; then
      # Stage 1, early results: the test programs that do not link libtorch and every fuzz
      # target over its regression inputs, built with clang in build-fuzz, the configuration
      # of scripts/fuzz.sh (ASan + UBSan, objects shared with the fuzz runs).
      echo "== ASan + UBSan, stage 1: engine, io and integration tests, fuzz regressions (build-fuzz, clang)"
      logs=build-fuzz/sanitize
      mkdir -p "$logs"
      rm -f "$logs"/*.log
      cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++-14 "${launcher[@]}" \
        -DPRIME_FUZZ=ON -DPRIME_BUILD_TESTS=ON -DPRIME_BUILD_BENCHMARKS=OFF > "$logs/configure.log" 2>&1
      quick=(engine_tests io_tests integration_tests)
      while read -r name; do quick+=("fuzz_$name"); done < build-fuzz/fuzz/targets.txt
      run_programs stage1 build-fuzz "${quick[@]}"
    fi
    # Stage 2: everything (libtorch included) with g++ in build-asan, the whole suite under ctest.
    echo "== ASan + UBSan, stage 2: every test (build-asan, g++)"
    logs=build-asan/sanitize
    mkdir -p "$logs"
    rm -f "$logs"/*.log
    cmake -S . -B build-asan "${flags[@]}" -DPRIME_SANITIZE=ON > "$logs/configure.log" 2>&1
    if ! nice -n "$niceness" cmake --build build-asan -j "$jobs" > "$logs/build.log" 2>&1; then
      note "asan: build FAILED (tail of $logs/build.log below)"; tail -n 30 "$logs/build.log"; status=1
    else
      # The browser tests drive a sanitized `prime serve` too; they skip where Chromium is absent.
      nice -n "$niceness" ctest --test-dir build-asan -j "$jobs" --output-on-failure --timeout 1200 \
        --output-log "$root/$logs/ctest.log" > "$logs/ctest-summary.log" 2>&1
      rc=$?
      found=$(reports "$logs/ctest.log")
      line=$(grep -E 'tests passed|tests failed' "$logs/ctest-summary.log" | tail -n 1)
      note "asan: whole suite, ctest exit $rc: ${line:-no summary line}; $found sanitizer report(s)"
      while read -r failed; do note "   failed: $failed"; done < <(grep -E '^\s+[0-9]+ - ' "$logs/ctest-summary.log")
      if [[ $rc != 0 || $found != 0 ]]; then status=1; fi
    fi
  fi
fi

if [[ $which == all || $which == tsan ]]; then
  echo "== TSan: web and work-queue tests (build-tsan)"
  logs=build-tsan/sanitize
  mkdir -p "$logs"
  rm -f "$logs"/*.log
  # Stage 1, seconds to build: the work queue and its tests alone (no libtorch, no CMake).
  if ! nice -n "$niceness" "${launcher_exe[@]}" g++ -std=c++20 -O1 -g -fsanitize=thread -I. tests/web/work_queue_test.cpp \
       web/work_queue.cpp -lgtest_main -lgtest -pthread -o build-tsan/work_queue_tests > "$logs/build-work-queue.log" 2>&1; then
    note "tsan: build of work_queue_tests FAILED (tail of $logs/build-work-queue.log below)"; tail -n 30 "$logs/build-work-queue.log"; status=1
  else
    nice -n "$niceness" build-tsan/work_queue_tests > "$logs/work_queue_tests.log" 2>&1
    rc=$?
    found=$(reports "$logs/work_queue_tests.log")
    line=$(grep -E '^\[  PASSED  \]|^\[  FAILED  \].*tests?, listed' "$logs/work_queue_tests.log" | tr '\n' ' ')
    note "tsan: work_queue_tests exit $rc: ${line:-no gtest summary}; $found sanitizer report(s)"
    if [[ $rc != 0 || $found != 0 ]]; then status=1; grep -A 30 -m 3 'WARNING: ThreadSanitizer' "$logs/work_queue_tests.log"; fi
  fi
  # Stage 2: web_tests (the work-queue tests again, the server, caches and failure jobs)
  # and the `prime` binary they run, all built with TSan; TSAN_WEB=0 skips it.
  if [[ ${TSAN_WEB:-1} == 0 ]]; then
    note "tsan: web_tests skipped (TSAN_WEB=0)"
  elif ! cmake -S . -B build-tsan "${flags[@]}" -DCMAKE_CXX_FLAGS="-fsanitize=thread" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=thread" \
    > "$logs/configure.log" 2>&1; then
    note "tsan: configure FAILED ($logs/configure.log)"; status=1
  elif ! nice -n "$niceness" cmake --build build-tsan -j "$jobs" --target web_tests > "$logs/build.log" 2>&1; then
    note "tsan: build FAILED (tail of $logs/build.log below)"; tail -n 30 "$logs/build.log"; status=1
  else
    # The tests expect the repository root as working directory (../shared/data, samples/).
    nice -n "$niceness" "$root/build-tsan/tests/web_tests" --gtest_filter="${TSAN_FILTER:-*}" > "$logs/web_tests.log" 2>&1
    rc=$?
    found=$(reports "$logs/web_tests.log")
    line=$(grep -E '^\[  PASSED  \]|^\[  FAILED  \].*tests?, listed' "$logs/web_tests.log" | tr '\n' ' ')
    note "tsan: web_tests exit $rc: ${line:-no gtest summary}; $found sanitizer report(s)"
    if [[ $rc != 0 || $found != 0 ]]; then status=1; grep -A 30 -m 3 'WARNING: ThreadSanitizer' "$logs/web_tests.log"; fi
  fi
fi

echo "== sanitize summary ($(date -u +%FT%TZ), JOBS=$jobs, nice $niceness)"
printf '%s\n' "${summary[@]}"
if [[ $status == 0 ]]; then echo "sanitize: clean"; else echo "sanitize: FAILED (see the reports above and the logs named)"; fi
exit $status
