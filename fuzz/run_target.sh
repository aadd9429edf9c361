#!/bin/sh
# Runs one libFuzzer program for SECONDS (or RUNS executions, whichever comes first) on its
# seeds and regression inputs, and prints one summary line:
#   NAME  execs N  time T s  exec/s R  cov C  ft F  corpus U  crashes K  slow units L
# Usage: run_target.sh PROGRAM NAME SECONDS RUN_DIR SEEDS_DIR REGRESSION_DIR [RUNS]
# New interesting inputs go to RUN_DIR/NAME/corpus (never into the repository), crash, leak,
# out-of-memory and timeout inputs to RUN_DIR/NAME/artifacts; exit status 1 when any exist.
set -eu
program=$1 name=$2 seconds=$3 run_dir=$4 seeds=$5 regression=$6 runs=${7:--1}
out="$run_dir/$name"
mkdir -p "$out/corpus" "$out/artifacts" "$seeds/$name"
log="$out/fuzz.log"
started=$(date +%s)
# -rss_limit_mb / -malloc_limit_mb: a reader that allocates GBs for a small input is a
# finding too. -timeout: one input may not take FUZZ_TIMEOUT (10) s of wall-clock time;
# raise it on a machine so loaded that a nice-19 process waits seconds for the CPU.
"$program" "$out/corpus" "$seeds/$name" "$regression" -max_total_time="$seconds" -runs="$runs" \
  -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout="${FUZZ_TIMEOUT:-10}" -print_final_stats=1 \
  -artifact_prefix="$out/artifacts/" > "$log" 2>&1 || true
elapsed=$(( $(date +%s) - started ))
execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
cov=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1 | cut -d' ' -f2)
ft=$(grep -o 'ft: [0-9]*' "$log" | tail -n 1 | cut -d' ' -f2)
corpus=$(ls "$out/corpus" | wc -l)
# slow-unit-* files are inputs over libFuzzer's report threshold that still finished within
# -timeout: listed, not findings (wall-clock time on a loaded machine says little).
crashes=$(ls "$out/artifacts" | grep -vc '^slow-unit-' || true)
slow=$(ls "$out/artifacts" | grep -c '^slow-unit-' || true)
printf '%-22s execs %10s  time %4s s  exec/s %7s  cov %6s  ft %7s  corpus %5s  crashes %s  slow units %s\n' \
  "$name" "${execs:-?}" "$elapsed" "${rate:-?}" "${cov:-?}" "${ft:-?}" "$corpus" "$crashes" "$slow"
if [ "$crashes" -gt 0 ] || [ -z "$execs" ]; then
  echo "  findings in $out/artifacts; log $log:"
  grep -E 'ERROR|SUMMARY|uncaught|terminate|abort|==[0-9]+==' "$log" | head -n 8 | sed 's/^/  /'
  exit 1
fi
