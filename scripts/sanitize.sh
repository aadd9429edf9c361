#!/usr/bin/env bash
# The sanitizer pass: the whole test suite built with AddressSanitizer + UndefinedBehavior-
# Sanitizer (build-asan), then the web and work-queue tests built with ThreadSanitizer
# (build-tsan). Exits non-zero when a build fails, a test fails or a sanitizer reports.
#
#   scripts/sanitize.sh            both passes
#   scripts/sanitize.sh asan|tsan  one of them
#   ASAN_TARGETS="io_tests engine_tests" scripts/sanitize.sh asan
#                                  only those test programs (run directly, not through
#                                  ctest): a quick pass that skips the libtorch builds
#
# Both are cold builds with other flags than build/ (ccache helps on a rerun only): run it
# in the background, e.g. `nohup nice -n 10 scripts/sanitize.sh > sanitize.log 2>&1 &`.
# Suppressions (libtorch and other uninstrumented libraries only) are in scripts/sanitizers/,
# each with the reason it is there.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
jobs=${JOBS:-2}
which=${1:-all}
launcher=()
command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)

# halt_on_error: the first report fails the test that caused it. Leak checking stays on.
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$root/scripts/sanitizers/lsan.supp:print_suppressions=0"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$root/scripts/sanitizers/tsan.supp"

status=0
if [[ $which == all || $which == asan ]]; then
  echo "== ASan + UBSan: every test (build-asan)"
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "${launcher[@]}" \
    -DPRIME_SANITIZE=ON -DPRIME_BUILD_BENCHMARKS=OFF > /dev/null
  if [[ -n ${ASAN_TARGETS:-} ]]; then
    read -r -a programs <<< "$ASAN_TARGETS"
    cmake --build build-asan -j "$jobs" --target "${programs[@]}"
    for program in "${programs[@]}"; do
      exe=$(find build-asan -name "$program" -type f -perm -u+x | head -n 1)
      echo "-- $exe"
      case $program in
        fuzz_*_replay) name=${program#fuzz_}; "$exe" "fuzz/regression/${name%_replay}" > /dev/null || status=1 ;;
        *) "$exe" --gtest_brief=1 || status=1 ;;
      esac
    done
  else
    cmake --build build-asan -j "$jobs"
    # The browser test drives a sanitized `prime serve` too; it skips where Chromium is absent.
    ctest --test-dir build-asan -j "$jobs" --output-on-failure || status=1
  fi
fi
if [[ $which == all || $which == tsan ]]; then
  echo "== TSan: web and work-queue tests (build-tsan)"
  cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "${launcher[@]}" \
    -DPRIME_BUILD_BENCHMARKS=OFF -DCMAKE_CXX_FLAGS="-fsanitize=thread" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" > /dev/null
  cmake --build build-tsan -j "$jobs" --target web_tests
  # The tests expect the repository root as working directory (../shared/data, samples/).
  "$root/build-tsan/tests/web_tests" || status=1
fi
if [[ $status == 0 ]]; then echo "sanitize: clean"; else echo "sanitize: FAILED (see the reports above)"; fi
exit $status
