#!/usr/bin/env bash
# The independent references of the parachute tests (tests/reference/parachutes.py) and of the
# sounding tests (tests/reference/soundings.py), both scipy DOP853 at 1e-12, and of the GRIB2
# forecast profiles (tests/reference/forecasts.py, eccodes; about 20 s), and of the drops onto
# terrain (tests/reference/terrain.py: DOP853 at 1e-12, pymap3d's tangent plane), and a stick's
# probabilities inside a drop zone (tests/reference/sticks.py: numpy's Monte Carlo), regenerated and
# compared with the committed figures that tests/it/reference/parachutes.rs and
# tests/it/reference/soundings.rs check the service against, and their own convergence checks
# run. Pinned versions; the figures are printed in full precision but compared field by field
# within 1e-7 (absolute or relative, whichever is larger) by tests/reference/compare.py: an
# integration at 1e-12 is not bit-reproducible across processors, and the tests hold the service
# to 1e-4 s and 1 cm.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== tools: numpy, scipy, eccodes (PyPI; eccodes bundles the library as eccodeslib) and pymap3d"
PIP_ROOT_USER_ACTION=ignore python3 -m pip install -q --disable-pip-version-check "numpy==2.4.6" "scipy==1.17.1" \
    "eccodes==2.50.1" "pymap3d==3.2.0"
# .ci/run fetches every step's tools in the background first (CI_TOOLS_ONLY=1 stops here).
if [ -n "${CI_TOOLS_ONLY:-}" ]; then exit 0; fi

echo "== tests/reference/parachutes.py: regenerated figures agree with the committed ones"
OUT=target/ci-reference
mkdir -p "$OUT"
python3 tests/reference/parachutes.py >"$OUT/parachutes.json"
python3 tests/reference/compare.py tests/reference/parachutes.json "$OUT/parachutes.json"
python3 tests/reference/parachutes.py --check >/dev/null

echo "== tests/reference/soundings.py: regenerated figures agree with the committed ones"
python3 tests/reference/soundings.py >"$OUT/soundings.json"
python3 tests/reference/compare.py tests/reference/soundings.json "$OUT/soundings.json"
python3 tests/reference/soundings.py --check >/dev/null
echo "== tests/reference/forecasts.py: regenerated eccodes profiles agree with the committed ones"
python3 tests/reference/forecasts.py >"$OUT/forecasts.json"
python3 tests/reference/compare.py tests/reference/forecasts.json "$OUT/forecasts.json"
echo "== tests/reference/terrain.py: regenerated drops onto terrain agree with the committed ones"
python3 tests/reference/terrain.py >"$OUT/terrain.json"
python3 tests/reference/compare.py tests/reference/terrain.json "$OUT/terrain.json"
python3 tests/reference/terrain.py --check >/dev/null
echo "== tests/reference/sticks.py: the independent Monte Carlo of a stick reproduces the committed shares"
python3 tests/reference/sticks.py >"$OUT/sticks.json"
python3 tests/reference/compare.py tests/reference/sticks.json "$OUT/sticks.json"
python3 tests/reference/sticks.py --passes 1000 --check >/dev/null
echo "reference: figures reproduced within 1e-7, convergence checks passed"
