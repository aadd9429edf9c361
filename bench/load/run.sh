#!/usr/bin/env bash
# Load and soak benchmark of `prime serve`, on the loopback only, bounded in time.
#
#   bench/load/run.sh                      60 s at 32 connections, then a 10 min soak
#   bench/load/run.sh --soak 120           a shorter soak; --soak 0 skips it
#   bench/load/run.sh --load 30 --connections 16 --prime build/bin/prime --data samples
#
# Starts `prime serve --host 127.0.0.1 --port 0` (a free port), runs wrk with mix.lua
# (cached and uncached predicts with varied parameters, figures, failure jobs, static files)
# and prints a table: requests, statuses (200/202 expected, 503 the documented "busy"
# answer of a full queue or of a second failure scan, 504 the documented answer past the
# request time budget, anything else an error), p50/p99 latency, and the machine's load. The soak runs the same
# mix at --soak-connections for --soak seconds, samples the server's resident memory every
# 10 s, and says whether it stops growing after warm-up (the first fifth, at least 60 s):
# the samples after it must vary by less than 10 %. The server is stopped at the end (or
# on Ctrl-C). Exit status 1 when there were unexpected statuses, socket errors or growth.
set -euo pipefail
cd "$(dirname "$0")/../.."
load_s=60 connections=32 soak_s=600 soak_connections=8 prime=build/bin/prime data=samples interval=10
while [[ $# -gt 0 ]]; do
  case $1 in
    --load) load_s=$2; shift 2 ;;
    --connections) connections=$2; shift 2 ;;
    --soak) soak_s=$2; shift 2 ;;
    --soak-connections) soak_connections=$2; shift 2 ;;
    --prime) prime=$2; shift 2 ;;
    --data) data=$2; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
command -v wrk > /dev/null || { echo "wrk is not installed (apt-get install wrk)" >&2; exit 2; }
[[ -x $prime ]] || { echo "no $prime: build it first (cmake --build build --target prime)" >&2; exit 2; }

work=$(mktemp -d /tmp/prime-load.XXXXXX)
server_pid=
cleanup() {
  if [[ -n $server_pid ]] && kill -0 "$server_pid" 2> /dev/null; then
    kill -TERM "$server_pid" 2> /dev/null || true
    for _ in $(seq 50); do kill -0 "$server_pid" 2> /dev/null || break; sleep 0.2; done
    kill -KILL "$server_pid" 2> /dev/null || true
  fi
  rm -rf "$work"
}
trap cleanup EXIT INT TERM

# The server: loopback, a free port, its log kept apart (one line per request is a lot).
"$prime" serve --host 127.0.0.1 --port 0 --data "$data" > "$work/serve.out" 2> "$work/serve.log" &
server_pid=$!
url=
for _ in $(seq 600); do
  url=$(grep -o 'http://127\.0\.0\.1:[0-9]*/' "$work/serve.out" || true)
  [[ -n $url ]] && break
  kill -0 "$server_pid" 2> /dev/null || { cat "$work/serve.log" >&2; echo "prime serve exited" >&2; exit 2; }
  sleep 0.1
done
[[ -n $url ]] || { echo "prime serve printed no URL within 60 s" >&2; exit 2; }
base=${url%/}
scenes=$(curl -sf "$base/api/scenes?limit=6" | python3 -c 'import json,sys; print(",".join(s["id"] for s in json.load(sys.stdin)["scenes"]))')
export PRIME_SCENES=$scenes
rss_mb() { awk '/^VmRSS/ {printf "%.1f", $2 / 1024}' "/proc/$server_pid/status"; }
echo "prime serve at $url (pid $server_pid, $(head -n 1 "$work/serve.out" | sed 's/.*(//; s/)$//'))"
echo "scenes in the mix: $scenes"
# The failure job the mix polls (job-1); the mix's own POSTs reuse it or start the others.
curl -sf -H 'Content-Type: application/json' -d '{"metric": "oracleFDE", "threshold": 1}' "$base/api/failures" > /dev/null
echo "resident memory at start: $(rss_mb) MB"

# Prints the wrk summary of one phase as a table; returns 1 on unexpected statuses.
table() {
  local out=$1 title=$2
  awk -v title="$title" '
    $1 == "status" { st[$2] = $3 } $1 == "kind" { kind[$2] = $3 }
    $1 ~ /^(requests|socket_errors|unexpected|duration_s|rps|latency_)/ { v[$1] = $2 }
    END {
      printf "\n%s\n", title
      printf "| %-34s | %12s |\n", "measure", "value"
      printf "|------------------------------------|--------------|\n"
      printf "| %-34s | %12s |\n", "requests", v["requests"]
      printf "| %-34s | %12s |\n", "requests/s", v["rps"]
      for (s in st) printf "| %-34s | %12s |\n", "status " s (s == 503 ? " (busy, documented)" : s == 504 ? " (time budget, documented)" : (s == 200 || s == 202 ? "" : " (ERROR)")), st[s]
      printf "| %-34s | %12s |\n", "unexpected statuses", v["unexpected"]
      printf "| %-34s | %12s |\n", "socket errors", v["socket_errors"]
      printf "| %-34s | %12s |\n", "latency p50 (ms)", v["latency_p50_ms"]
      printf "| %-34s | %12s |\n", "latency p90 (ms)", v["latency_p90_ms"]
      printf "| %-34s | %12s |\n", "latency p99 (ms)", v["latency_p99_ms"]
      printf "| %-34s | %12s |\n", "latency max (ms)", v["latency_max_ms"]
      printf "request kinds sent:"; for (k in kind) printf " %s %s", k, kind[k]; printf "\n"
      exit (v["unexpected"] + v["socket_errors"] > 0)
    }' "$out"
}

status=0
# --timeout: above the server's request budget (limits.request_time_s, 30 s), whose 504
# must arrive first; anything slower is a socket timeout, an error.
load_before=$(cut -d' ' -f1-3 /proc/loadavg)
wrk -t 2 -c "$connections" -d "${load_s}s" --timeout 40s -s bench/load/mix.lua "$base" > "$work/load.txt" 2>&1 &
wrk_pid=$!
rss_during=()
while kill -0 "$wrk_pid" 2> /dev/null; do rss_during+=("$(rss_mb)"); sleep "$interval"; done
wait "$wrk_pid" || { cat "$work/load.txt"; exit 2; }
table "$work/load.txt" "== load: ${load_s} s, ${connections} connections, 2 wrk threads" || status=1
echo "resident memory during the load, every ${interval} s: ${rss_during[*]} MB; after it: $(rss_mb) MB"
echo "machine load average (1/5/15 min) before: $load_before, after: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores"

# What the caches may hold: declared in MB (web/cache_budget.h), reported by /api/health
# with what each holds now.
caches_line() {
  curl -s --max-time 10 "$base/api/health" | python3 -c '
import json, sys
c = json.load(sys.stdin)["caches"]
print("  ".join("%s %.1f/%.0f MB (%d)" % (k, v["mb"], v["max_mb"], v["entries"]) for k, v in c.items() if k != "max_mb")
      + "  declared total %.0f MB" % c["max_mb"])' 2> /dev/null || echo "(health did not answer within 10 s)"
}
cache_mb() {
  curl -s --max-time 10 "$base/api/health" |
    python3 -c 'import json, sys; c = json.load(sys.stdin)["caches"]; print("%.1f" % sum(v["mb"] for k, v in c.items() if k != "max_mb"))' 2> /dev/null || echo "?"
}
echo "caches after the load: $(caches_line)"

if [[ $soak_s -gt 0 ]]; then
  warmup=$(( soak_s / 5 > 60 ? soak_s / 5 : 60 ))
  echo
  echo "== soak: ${soak_s} s at ${soak_connections} connections, resident memory every ${interval} s (warm-up ${warmup} s)"
  wrk -t 2 -c "$soak_connections" -d "${soak_s}s" --timeout 40s -s bench/load/mix.lua "$base" > "$work/soak.txt" 2>&1 &
  wrk_pid=$!
  : > "$work/rss.txt"
  start=$(date +%s)
  while kill -0 "$wrk_pid" 2> /dev/null; do
    elapsed=$(( $(date +%s) - start ))
    mb=$(rss_mb)
    echo "$elapsed $mb" >> "$work/rss.txt"
    printf '  t=%4d s  rss %8s MB  caches %6s MB\n' "$elapsed" "$mb" "$(cache_mb)"
    sleep "$interval"
  done
  wait "$wrk_pid" || { cat "$work/soak.txt"; exit 2; }
  table "$work/soak.txt" "== soak traffic" || status=1
  echo "caches after the soak: $(caches_line)"
  echo "machine load average (1/5/15 min) after the soak: $(cut -d' ' -f1-3 /proc/loadavg)"
  awk -v warmup="$warmup" '
    $1 >= warmup { n++; t[n] = $1; m[n] = $2; if (n == 1 || $2 < lo) lo = $2; if (n == 1 || $2 > hi) hi = $2 }
    END {
      if (n < 3) { print "soak too short for a verdict"; exit 1 }
      for (i = 1; i <= n; i++) { st += t[i]; sm += m[i] } st /= n; sm /= n
      for (i = 1; i <= n; i++) { num += (t[i] - st) * (m[i] - sm); den += (t[i] - st) ^ 2 }
      variation = (hi - lo) / lo * 100
      printf "after warm-up: %d samples, rss %.1f .. %.1f MB, variation %.1f %%, trend %+.2f MB/min\n", n, lo, hi, variation, num / den * 60
      if (variation < 10) print "verdict: resident memory stops growing (varies by less than 10 % after warm-up)"
      else { printf "verdict: resident memory varies by 10 %% or more after warm-up (%s)\n", (num / den > 0 ? "and grows" : "without growing"); exit 1 }
    }' "$work/rss.txt" || status=1
fi
exit $status
