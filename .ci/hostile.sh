#!/usr/bin/env bash
# Hostile clients (issue 25), in short: bench/hostile.py against the release binary that
# .ci/service.sh built (built here if it is missing), every attack for 3 s after 1 s of ramp, the
# attackers on 127.0.0.2 and the light client and the probe on 127.0.0.1. It fails when a light
# request or a probe is not answered 200, when the server's peak RSS reaches 200 MB, or when it
# does not exit 0; the light p99 is held to 250 ms here (CI machines are shared; the 50 ms target
# is what bench/hostile.py checks by default). Traffic goes to loopback only.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== hostile clients (bench/hostile.py, short)"
if [ ! -x target/release/airdrop-planner ]; then
    cargo build --release --locked
fi
python3 bench/hostile.py --duration 3 --ramp 1 --p99-target-ms 250 --rss-target-mb 200
