#!/usr/bin/env bash
# The independent references of the parachute tests (tests/reference/parachutes.py) and of the
# sounding tests (tests/reference/soundings.py), both scipy DOP853 at 1e-12, regenerated and
# compared with the committed figures that tests/reference.rs and tests/sounding_reference.rs
# check the service against, and their own convergence checks run. Pinned versions: the figures
# are printed in full precision.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== tools: numpy and scipy (PyPI)"
PIP_ROOT_USER_ACTION=ignore python3 -m pip install -q --disable-pip-version-check "numpy==2.4.6" "scipy==1.17.1"

echo "== tests/reference/parachutes.py: regenerated figures equal the committed ones"
OUT=target/ci-reference
mkdir -p "$OUT"
python3 tests/reference/parachutes.py >"$OUT/parachutes.json"
diff -u tests/reference/parachutes.json "$OUT/parachutes.json"
python3 tests/reference/parachutes.py --check >/dev/null

echo "== tests/reference/soundings.py: regenerated figures equal the committed ones"
python3 tests/reference/soundings.py >"$OUT/soundings.json"
diff -u tests/reference/soundings.json "$OUT/soundings.json"
python3 tests/reference/soundings.py --check >/dev/null
echo "reference: figures reproduced, convergence checks passed"
