#!/usr/bin/env bash
# The OpenAPI document as clients read it: valid (openapi-spec-validator, PyPI) and lint-clean
# (Redocly CLI's recommended rules, npm, with the rules openapi/redocly.yaml switches off and
# why; every example must validate against its schema). That the committed copy is the one the
# binary generates is tests/it/openapi.rs's check. Pinned versions.
set -euo pipefail
cd "$(dirname "$0")/.."

REDOCLY_VERSION=2.83.0

echo "== tools: openapi-spec-validator (PyPI), Redocly CLI (npm)"
PIP_ROOT_USER_ACTION=ignore python3 -m pip install -q --disable-pip-version-check "openapi-spec-validator==0.9.0"
npx --yes "@redocly/cli@$REDOCLY_VERSION" --version
# .ci/run fetches every step's tools in the background first (CI_TOOLS_ONLY=1 stops here).
if [ -n "${CI_TOOLS_ONLY:-}" ]; then exit 0; fi

echo "== openapi-spec-validator openapi/openapi.json"
python3 -m openapi_spec_validator openapi/openapi.json

echo "== redocly lint (recommended rules; no error, no warning)"
npx --yes "@redocly/cli@$REDOCLY_VERSION" lint openapi/openapi.json --config openapi/redocly.yaml --format stylish \
    --max-problems 1000 2>&1 | tee target/redocly.txt
if grep -E "^\s+[0-9]+:[0-9]+\s+(warning|error)" target/redocly.txt; then
    echo "redocly reported problems" >&2
    exit 1
fi
echo "contract: the document is valid and lints clean"
