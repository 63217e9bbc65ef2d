#!/usr/bin/env bash
# The planner page (GET /) in a real browser: Debian's chromium and chromium-driver, headless,
# driven by selenium from PyPI (pinned, in a venv under target/), against the release binary on a
# free port of 127.0.0.1 with an elevation model (tests/data/terrain/srtm_ref.tif) and a second
# one without any that requires an access key (--api-keys-file). Runs
# tests/browser/test_planner.py with pytest (pinned), which also runs axe-core (npm, pinned,
# installed under target/ with --no-save) on the page, and saves a screenshot of the first view
# to target/ci-browser/planner.png (a CI artifact). Needs root for apt-get when chromium is missing. Set AIRDROP_BIN to test a binary already built.
set -euo pipefail
cd "$(dirname "$0")/.."
START=$SECONDS

SELENIUM_VERSION=4.51.0
PYTEST_VERSION=9.2.0
AXE_VERSION=4.14.1
OUT=target/ci-browser
VENV=target/browser-venv
AXE_DIR=target/browser-axe
AXE_JS=$AXE_DIR/node_modules/axe-core/axe.min.js
mkdir -p "$OUT"
rm -f "$OUT/planner.png"

echo "== tools: chromium and chromium-driver (Debian), selenium $SELENIUM_VERSION and pytest $PYTEST_VERSION (PyPI)"
if ! command -v chromium >/dev/null || ! command -v chromedriver >/dev/null; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver >/dev/null
fi
# selenium's own driver manager never runs: the test names Debian's chromedriver and chromium.
export SE_OFFLINE=true
if ! "$VENV/bin/python" - "$SELENIUM_VERSION" "$PYTEST_VERSION" 2>/dev/null <<'EOF'; then
import sys, pytest, selenium
sys.exit(0 if (selenium.__version__, pytest.__version__) == tuple(sys.argv[1:3]) else 1)
EOF
    rm -rf "$VENV"
    python3 -m venv "$VENV"
    PIP_ROOT_USER_ACTION=ignore "$VENV/bin/pip" install -q --disable-pip-version-check \
        "selenium==$SELENIUM_VERSION" "pytest==$PYTEST_VERSION"
fi
echo "== axe-core $AXE_VERSION (npm)"
if [ "$(node -p "require('./$AXE_DIR/node_modules/axe-core/package.json').version" 2>/dev/null)" != "$AXE_VERSION" ]; then
    rm -rf "$AXE_DIR"
    mkdir -p "$AXE_DIR"
    npm install --no-save --no-audit --no-fund --silent --prefix "$AXE_DIR" "axe-core@$AXE_VERSION"
fi
test -s "$AXE_JS"
chromium --version 2>/dev/null | head -1
chromedriver --version | head -1
# .ci/run fetches every step's tools in the background first (CI_TOOLS_ONLY=1 stops here).
if [ -n "${CI_TOOLS_ONLY:-}" ]; then exit 0; fi

if [ -n "${AIRDROP_BIN:-}" ]; then
    BIN=$AIRDROP_BIN
    echo "== using $BIN"
else
    echo "== release build (reused when up to date)"
    cargo build --release --locked
    BIN=target/release/airdrop-planner
fi

free_port() {
    python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}
wait_healthy() {
    for _ in $(seq 100); do
        if "$BIN" healthcheck --bind "$1" 2>/dev/null; then return; fi
        sleep 0.1
    done
    "$BIN" healthcheck --bind "$1"
}

echo "== start the release binary, open (with an elevation model) and with an access key (without)"
ADDR=127.0.0.1:$(free_port)
KEYED_ADDR=127.0.0.1:$(free_port)
KEY=browser-test-$RANDOM$RANDOM$RANDOM
printf '# the browser test'"'"'s key\nbrowser:%s\n' "$KEY" >"$OUT/keys"
"$BIN" --bind "$ADDR" --terrain tests/data/terrain/srtm_ref.tif --log-level warn >"$OUT/server.log" 2>&1 &
PID=$!
"$BIN" --bind "$KEYED_ADDR" --api-keys-file "$OUT/keys" --log-level warn >"$OUT/keyed-server.log" 2>&1 &
KEYED_PID=$!
trap 'kill "$PID" "$KEYED_PID" 2>/dev/null || true' EXIT
wait_healthy "$ADDR"
wait_healthy "$KEYED_ADDR"
echo "serving at http://$ADDR/ and, with a key, at http://$KEYED_ADDR/"

echo "== browser test: tests/browser/test_planner.py"
AIRDROP_URL="http://$ADDR" AIRDROP_KEYED_URL="http://$KEYED_ADDR" AIRDROP_KEY="$KEY" AIRDROP_SCREENSHOT="$OUT/planner.png" \
    AXE_JS="$AXE_JS" \
    "$VENV/bin/python" -m pytest -p no:cacheprovider -rs -q tests/browser/test_planner.py

echo "== stop the servers"
kill "$PID" "$KEYED_PID"
wait "$PID" "$KEYED_PID" 2>/dev/null || true
trap - EXIT
test -s "$OUT/planner.png"
echo "screenshot of the first view: $OUT/planner.png"
echo "browser test: $((SECONDS - START)) s in all"
