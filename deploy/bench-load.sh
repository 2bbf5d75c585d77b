#!/usr/bin/env bash
# The load benchmark: builds pdrd and pdr (Release), then for each phone count starts a fresh
# pdrd (loopback, ephemeral ports, its own data directory), runs `pdr load` against it and
# prints one table row. The generator runs on the same machine as pdrd and shares its cores:
# its own CPU is in the last column.
#
#   bash deploy/bench-load.sh                         # shipped mode model, 100..2000 phones, 20 s each
#   PHONES="500 1000" DURATION=30 bash deploy/bench-load.sh
#   MODEL=none bash deploy/bench-load.sh              # pdrd without a mode model
#   RESULTS=DIR ...                                   # also keep each row's `pdr load --json` output
#   BUILD=DIR SKIP_BUILD=1 ...                        # use the binaries already in DIR
#
# Each phone is a 100 Hz accelerometer + gyroscope + magnetometer stream (a tyrex recording
# resampled, time-shifted per phone) sending a batch every 0.1 s over WebSocket; one dashboard
# subscriber receives every position. Latency: see clients/pdr/load_generator.hpp.
# idle_wake_ms (p99/p99.9): how late a thread of the generator that does nothing but sleep
# 5 ms at a time woke up during the row. That is the machine's scheduling delay, a floor under
# every latency in the row (on a virtual machine, the host's).
set -euo pipefail
cd "$(dirname "$0")/.."

BUILD=${BUILD:-build/release}
PHONES=${PHONES:-"100 250 500 1000 1500 2000"}
DURATION=${DURATION:-20}
MODEL=${MODEL:-deploy/models/modes-default.json}  # "none": no motion-mode recognition
TRANSPORT=${TRANSPORT:-ws}
LOAD_THREADS=${LOAD_THREADS:-1}
PDRD_THREADS=${PDRD_THREADS:-0}  # 0: one per core
DATASETS=${PDR_DATASETS:-../shared/datasets}
RECORDINGS=${RECORDINGS:-$(ls -d "$DATASETS"/tyrex-attitude/*_NoDist_{Texting,Phoning,FrontPocket,Swinging} 2>/dev/null | head -8)}
if [ -z "$RECORDINGS" ]; then
  echo "bench-load: no tyrex-attitude recordings under $DATASETS (set PDR_DATASETS or RECORDINGS)" >&2
  exit 2
fi

# A new build directory is configured Release; an existing one keeps its configuration.
if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  cmake --preset release -B "$BUILD" > /dev/null
fi
if [ -z "${SKIP_BUILD:-}" ]; then cmake --build "$BUILD" -j "$(nproc)" --target pdr pdrd > /dev/null; fi
build_type=$(awk -F= '/^CMAKE_BUILD_TYPE:/ { print $2 }' "$BUILD/CMakeCache.txt")
build_type=${build_type:-RelWithDebInfo}  # the project default when none is set
ulimit -n "$(ulimit -Hn)"  # a socket per phone, on both sides

if [ "$MODEL" = none ]; then model_flag=(); else model_flag=(--mode-model "$MODEL"); fi
work=$(mktemp -d)
pdrd_pid=
cleanup() {
  if [ -n "$pdrd_pid" ]; then kill "$pdrd_pid" 2> /dev/null || true; fi
  rm -rf "$work"
}
trap cleanup EXIT

# One value of `pdr load --json`'s output (one key per line).
field() { awk -v key="\"$1\":" '$1 == key { v = $2; sub(/,$/, "", v); print v; exit }' "$2"; }

echo "pdrd $(git rev-parse --short HEAD 2> /dev/null || echo '?') ($build_type), $(nproc) cores, load average $(cut -d' ' -f1 /proc/loadavg)," \
  "model: $MODEL, transport: $TRANSPORT, ${DURATION} s per row"
printf '%7s %10s %11s %8s %8s %8s %8s %8s %8s %9s %11s\n' phones samples/s positions/s p50_ms p99_ms p99.9_ms dropped pdrd_cpu rss_mb load_cpu idle_wake_ms
best=0
for n in $PHONES; do
  rm -rf "$work/db" "$work/ports"
  "$BUILD/pdrd" --port 0 --udp-port 0 --port-file "$work/ports" --data-dir "$work/db" --hyperimu-port 0 --threads "$PDRD_THREADS" \
    --max-users 100000 --log-level error "${model_flag[@]}" &
  pdrd_pid=$!
  for _ in $(seq 200); do [ -s "$work/ports" ] && break; sleep 0.05; done
  read -r http udp _ < "$work/ports"
  # shellcheck disable=SC2086  # RECORDINGS is a list of paths
  "$BUILD/pdr" load --phones "$n" --duration "$DURATION" --transport "$TRANSPORT" --port "${http#http=}" \
    --udp-port "${udp#udp=}" --pid "$pdrd_pid" --threads "$LOAD_THREADS" --model "$MODEL" --json $RECORDINGS \
    > "$work/result.json" || true
  kill -INT "$pdrd_pid"
  wait "$pdrd_pid" || true
  pdrd_pid=
  r="$work/result.json"
  printf '%7s %10s %11s %8s %8s %8s %8s %8s %8s %9s %11s\n' "$n" "$(field samples_per_s "$r")" "$(field positions_per_s "$r")" \
    "$(field latency_ms_p50 "$r")" "$(field latency_ms_p99 "$r")" "$(field latency_ms_p999 "$r")" \
    "$(field dropped "$r")" "$(field pdrd_cpu_pct "$r")" "$(field pdrd_rss_mb "$r")" "$(field own_cpu_pct "$r")" \
    "$(field idle_wake_ms_p99 "$r")/$(field idle_wake_ms_p999 "$r")"
  if [ "$(field dropped "$r")" = 0 ] && awk -v p="$(field latency_ms_p99 "$r")" 'BEGIN { exit !(p != "null" && p < 50) }'; then
    best=$n
  fi
  if [ -n "${RESULTS:-}" ]; then mkdir -p "$RESULTS" && cp "$r" "$RESULTS/pdr-load-$n.json"; fi
done
echo "most phones with p99 < 50 ms and nothing dropped: $best"
