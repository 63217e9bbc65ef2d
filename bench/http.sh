#!/usr/bin/env bash
# HTTP benchmark of the release binary with wrk, in one run on this machine: GET /healthz (the
# trivial baseline) against POST /v1/impact (and /v1/trajectory, 100 points) at 64 connections,
# with the resident memory of the server idle and during the load (VmRSS of /proc/PID/status).
#
#   bench/http.sh                       # 10 s per endpoint, 64 connections, the default config
#   DURATION=30s bench/http.sh          # longer runs
#   bench/http.sh --log-level warn      # extra arguments go to the server
#
# The issue's targets: impact >= 80 % of healthz's requests per second, p99 < 5 ms at 64
# connections, RSS < 20 MB idle and < 50 MB under load. Traffic goes to 127.0.0.1 only; wrk and
# the server share the machine's cores.
set -euo pipefail
cd "$(dirname "$0")/.."

DURATION=${DURATION:-10s}
CONNECTIONS=${CONNECTIONS:-64}
THREADS=${THREADS:-2}
OUT=target/bench-http
mkdir -p "$OUT"
command -v wrk >/dev/null || { echo "wrk is needed: apt-get install wrk" >&2; exit 1; }

cargo build --release --locked -q
BIN=target/release/airdrop-planner
PORT=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
ADDR=127.0.0.1:$PORT
"$BIN" --bind "$ADDR" "$@" >"$OUT/server.log" 2>&1 &
PID=$!
trap 'kill "$PID" 2>/dev/null || true' EXIT
for _ in $(seq 100); do "$BIN" healthcheck --bind "$ADDR" 2>/dev/null && break; sleep 0.1; done

rss_kib() { awk '/^VmRSS:/ {print $2}' "/proc/$PID/status"; }
hwm_kib() { awk '/^VmHWM:/ {print $2}' "/proc/$PID/status"; }

sleep 1
IDLE_KIB=$(rss_kib)

# wrk's latency figure in milliseconds (it prints us, ms or s).
to_ms() { awk '{ v = $1; if (v ~ /us$/) { sub(/us$/, "", v); v /= 1000 } else if (v ~ /ms$/) { sub(/ms$/, "", v) } else if (v ~ /s$/) { sub(/s$/, "", v); v *= 1000 } printf "%.2f", v }'; }

# run NAME URL [BODY_FILE]: one wrk run; sets RPS, P50, P99, MAX_KIB; fails on errors or non-2xx.
run() {
    local name=$1 url=$2 body=${3:-} peak=0 sampler
    (while kill -0 "$PID" 2>/dev/null; do rss_kib; sleep 0.2; done) >"$OUT/rss-$name.txt" &
    sampler=$!
    if [ -n "$body" ]; then
        BODY_FILE=$body wrk -t"$THREADS" -c"$CONNECTIONS" -d"$DURATION" --latency -s bench/post.lua "$url" >"$OUT/wrk-$name.txt"
    else
        wrk -t"$THREADS" -c"$CONNECTIONS" -d"$DURATION" --latency "$url" >"$OUT/wrk-$name.txt"
    fi
    kill "$sampler" 2>/dev/null || true
    wait "$sampler" 2>/dev/null || true
    if grep -qE "Non-2xx|Socket errors" "$OUT/wrk-$name.txt"; then
        cat "$OUT/wrk-$name.txt" >&2
        echo "$name: errors or non-2xx responses" >&2
        exit 1
    fi
    RPS=$(awk '/^Requests\/sec/ {printf "%.0f", $2}' "$OUT/wrk-$name.txt")
    P50=$(awk '$1 == "50%" {print $2}' "$OUT/wrk-$name.txt" | to_ms)
    P99=$(awk '$1 == "99%" {print $2}' "$OUT/wrk-$name.txt" | to_ms)
    peak=$(sort -n "$OUT/rss-$name.txt" | tail -1)
    MAX_KIB=${peak:-0}
}

# A short warm-up of each endpoint, not measured.
DURATION_SAVED=$DURATION
DURATION=2s
run warmup-healthz "http://$ADDR/healthz"
run warmup-impact "http://$ADDR/v1/impact" bench/impact.json
DURATION=$DURATION_SAVED

run healthz "http://$ADDR/healthz"
H_RPS=$RPS H_P50=$P50 H_P99=$P99 H_KIB=$MAX_KIB
run impact "http://$ADDR/v1/impact" bench/impact.json
I_RPS=$RPS I_P50=$P50 I_P99=$P99 I_KIB=$MAX_KIB
run trajectory "http://$ADDR/v1/trajectory" bench/trajectory.json
T_RPS=$RPS T_P50=$P50 T_P99=$P99 T_KIB=$MAX_KIB
PEAK_KIB=$(hwm_kib)

verdict() { if awk "BEGIN { exit !($1) }"; then echo "met"; else echo "MISSED"; fi; }
RATIO=$(awk "BEGIN { printf \"%.1f\", 100 * $I_RPS / $H_RPS }")
mb() { awk "BEGIN { printf \"%.1f\", $1 / 1024 }"; }

echo
echo "airdrop-planner HTTP benchmark: wrk -t$THREADS -c$CONNECTIONS -d$DURATION, server args: ${*:-(defaults)}"
echo "machine: $(nproc) cores, $(uname -m), $(wrk --version 2>&1 | head -1 | awk '{print $1, $2}')"
echo
printf "%-16s %10s %9s %9s %12s\n" endpoint "req/s" "p50 ms" "p99 ms" "max RSS MB"
printf "%-16s %10s %9s %9s %12s\n" "GET /healthz" "$H_RPS" "$H_P50" "$H_P99" "$(mb "$H_KIB")"
printf "%-16s %10s %9s %9s %12s\n" "POST /v1/impact" "$I_RPS" "$I_P50" "$I_P99" "$(mb "$I_KIB")"
printf "%-16s %10s %9s %9s %12s\n" "POST trajectory" "$T_RPS" "$T_P50" "$T_P99" "$(mb "$T_KIB")"
echo
echo "impact / healthz requests per second: $RATIO % (target >= 80 %: $(verdict "$RATIO >= 80"))"
echo "impact p99: $I_P99 ms (target < 5 ms: $(verdict "$I_P99 < 5"))"
echo "RSS idle: $(mb "$IDLE_KIB") MB (target < 20 MB: $(verdict "$IDLE_KIB < 20480"))"
echo "RSS under load: peak $(mb "$PEAK_KIB") MB (VmHWM; target < 50 MB: $(verdict "$PEAK_KIB < 51200"))"
