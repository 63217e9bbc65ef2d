#!/usr/bin/env bash
# HTTP benchmark of the release binary with wrk, in one run on this machine: POST /v1/impact with
# the numerical model against the same request with the vacuum model (a free simulation: what
# the service costs around the physics), GET /healthz for scale, and /v1/trajectory (100 points),
# at 64 connections, with the resident memory of the server idle and during the load (VmRSS of
# /proc/PID/status) and the server's CPU time per request (utime + stime of /proc/PID/stat). The
# three alternate for ROUNDS rounds, so that a drift of the shared machine hits them alike; the
# figures reported are the medians over the rounds.
#
#   bench/http.sh                       # 3 rounds of 5 s per endpoint, 64 connections
#   ROUNDS=5 DURATION=10s bench/http.sh # more and longer rounds
#   bench/http.sh --log-level warn      # extra arguments go to the server
#
# The targets: the numerical model costs at most 15 % of the throughput of the same request with
# the vacuum model, impact p99 < 5 ms at 64 connections, RSS < 20 MB idle and < 50 MB under load.
# Traffic goes to 127.0.0.1 only; wrk and the server share the machine's cores.
set -euo pipefail
cd "$(dirname "$0")/.."

DURATION=${DURATION:-5s}
ROUNDS=${ROUNDS:-3}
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
cpu_ticks() { awk '{print $14 + $15}' "/proc/$PID/stat"; }
TICKS_PER_S=$(getconf CLK_TCK)
hwm_kib() { awk '/^VmHWM:/ {print $2}' "/proc/$PID/status"; }

sleep 1
IDLE_KIB=$(rss_kib)

# wrk's latency figure in milliseconds (it prints us, ms or s).
to_ms() { awk '{ v = $1; if (v ~ /us$/) { sub(/us$/, "", v); v /= 1000 } else if (v ~ /ms$/) { sub(/ms$/, "", v) } else if (v ~ /s$/) { sub(/s$/, "", v); v *= 1000 } printf "%.2f", v }'; }

# run NAME URL [BODY_FILE]: one wrk run; sets RPS, P50, P99, CPU_US (server CPU per request),
# MAX_KIB; fails on errors or non-2xx.
run() {
    local name=$1 url=$2 body=${3:-} peak=0 sampler ticks requests
    (while kill -0 "$PID" 2>/dev/null; do rss_kib; sleep 0.2; done) >"$OUT/rss-$name.txt" &
    sampler=$!
    ticks=$(cpu_ticks)
    if [ -n "$body" ]; then
        BODY_FILE=$body wrk -t"$THREADS" -c"$CONNECTIONS" -d"$DURATION" --latency -s bench/post.lua "$url" >"$OUT/wrk-$name.txt"
    else
        wrk -t"$THREADS" -c"$CONNECTIONS" -d"$DURATION" --latency "$url" >"$OUT/wrk-$name.txt"
    fi
    ticks=$(($(cpu_ticks) - ticks))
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
    requests=$(awk '/requests in/ {print $1}' "$OUT/wrk-$name.txt")
    CPU_US=$(awk "BEGIN { printf \"%.1f\", $ticks / $TICKS_PER_S * 1e6 / $requests }")
    peak=$(sort -n "$OUT/rss-$name.txt" | tail -1)
    MAX_KIB=${peak:-0}
}

# A short warm-up of each endpoint, not measured.
DURATION_SAVED=$DURATION
DURATION=2s
run warmup-healthz "http://$ADDR/healthz"
run warmup-impact "http://$ADDR/v1/impact" bench/impact.json
run warmup-vacuum "http://$ADDR/v1/impact" bench/impact-vacuum.json
DURATION=$DURATION_SAVED

median() { sort -n | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
ROUND_LINES=()
: >"$OUT/rounds.txt"
for round in $(seq "$ROUNDS"); do
    run "healthz-$round" "http://$ADDR/healthz"
    H=("$RPS" "$P50" "$P99" "$CPU_US" "$MAX_KIB")
    run "vacuum-$round" "http://$ADDR/v1/impact" bench/impact-vacuum.json
    V=("$RPS" "$P50" "$P99" "$CPU_US" "$MAX_KIB")
    run "impact-$round" "http://$ADDR/v1/impact" bench/impact.json
    echo "${H[*]} $RPS $P50 $P99 $CPU_US $MAX_KIB ${V[*]}" >>"$OUT/rounds.txt"
    ROUND_LINES+=("$(printf "%5s %14s %15s %9s %9s %11s %15s %11s %8s" "$round" "${H[0]}" "$RPS" "$P50" "$P99" "$CPU_US" \
        "${V[0]}" "${V[3]}" "$(awk "BEGIN { printf \"%.1f\", 100 * (1 - $RPS / ${V[0]}) }")")")
done
col() { awk -v c="$1" '{ print $c }' "$OUT/rounds.txt" | median; }
H_RPS=$(col 1) H_P50=$(col 2) H_P99=$(col 3) H_CPU=$(col 4) H_KIB=$(col 5)
I_RPS=$(col 6) I_P50=$(col 7) I_P99=$(col 8) I_CPU=$(col 9) I_KIB=$(col 10)
V_RPS=$(col 11) V_P50=$(col 12) V_P99=$(col 13) V_CPU=$(col 14) V_KIB=$(col 15)
SHARE=$(awk '{ printf "%.1f\n", 100 * (1 - $6 / $11) }' "$OUT/rounds.txt" | median)
run trajectory "http://$ADDR/v1/trajectory" bench/trajectory.json
T_RPS=$RPS T_P50=$P50 T_P99=$P99 T_CPU=$CPU_US T_KIB=$MAX_KIB
PEAK_KIB=$(hwm_kib)

verdict() { if awk "BEGIN { exit !($1) }"; then echo "met"; else echo "MISSED"; fi; }
mb() { awk "BEGIN { printf \"%.1f\", $1 / 1024 }"; }

echo
echo "airdrop-planner HTTP benchmark: wrk -t$THREADS -c$CONNECTIONS -d$DURATION, $ROUNDS rounds, server args: ${*:-(defaults)}"
echo "machine: $(nproc) cores, $(uname -m), $(wrk --version 2>&1 | head -1 | awk '{print $1, $2}')"
echo
printf "%5s %14s %15s %9s %9s %11s %15s %11s %8s\n" round "healthz req/s" "impact req/s" "p50 ms" "p99 ms" \
    "CPU us/req" "vacuum req/s" "CPU us/req" "share %"
printf "%s\n" "${ROUND_LINES[@]}"
echo
echo "medians over the rounds (trajectory: one run after them):"
printf "%-16s %10s %9s %9s %11s %12s\n" endpoint "req/s" "p50 ms" "p99 ms" "CPU us/req" "max RSS MB"
printf "%-16s %10s %9s %9s %11s %12s\n" "GET /healthz" "$H_RPS" "$H_P50" "$H_P99" "$H_CPU" "$(mb "$H_KIB")"
printf "%-16s %10s %9s %9s %11s %12s\n" "POST /v1/impact" "$I_RPS" "$I_P50" "$I_P99" "$I_CPU" "$(mb "$I_KIB")"
printf "%-16s %10s %9s %9s %11s %12s\n" "impact, vacuum" "$V_RPS" "$V_P50" "$V_P99" "$V_CPU" "$(mb "$V_KIB")"
printf "%-16s %10s %9s %9s %11s %12s\n" "POST trajectory" "$T_RPS" "$T_P50" "$T_P99" "$T_CPU" "$(mb "$T_KIB")"
echo
echo "numerical model's share of the throughput: $SHARE % (1 - numerical / vacuum req/s, median of the rounds; target <= 15 %: $(verdict "$SHARE <= 15"))"
echo "impact p99: $I_P99 ms (target < 5 ms: $(verdict "$I_P99 < 5"))"
echo "RSS idle: $(mb "$IDLE_KIB") MB (target < 20 MB: $(verdict "$IDLE_KIB < 20480"))"
echo "RSS under load: peak $(mb "$PEAK_KIB") MB (VmHWM; target < 50 MB: $(verdict "$PEAK_KIB < 51200"))"
