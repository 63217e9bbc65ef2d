#!/usr/bin/env bash
# The Kubernetes manifests of deploy/kubernetes/ validated against the OpenAPI schemas of a pinned
# Kubernetes version with kubernetes-validate (PyPI; the schemas ship inside the package, so no
# cluster and no network beyond PyPI). Strict: a field the schema does not know is an error, as is
# a missing required one or a wrong type. kustomization.yaml is not a Kubernetes resource and is
# left out. One line per file; exits non-zero on any error.
#
#   bash .ci/kubernetes.sh
#   KUBERNETES_VERSION=1.33.0 bash .ci/kubernetes.sh   # another version the package has schemas for
set -euo pipefail
cd "$(dirname "$0")/.."

KUBERNETES_VALIDATE_VERSION=1.37.0
KUBERNETES_VERSION=${KUBERNETES_VERSION:-1.37.0}

echo "== tools: kubernetes-validate (PyPI)"
PIP_ROOT_USER_ACTION=ignore python3 -m pip install -q --disable-pip-version-check \
    "kubernetes-validate==$KUBERNETES_VALIDATE_VERSION"
SCRIPTS=$(python3 -c 'import sysconfig; print(sysconfig.get_path("scripts"))')
echo "kubernetes-validate $("$SCRIPTS/kubernetes-validate" --version)"
# .ci/run fetches every step's tools in the background first (CI_TOOLS_ONLY=1 stops here).
if [ -n "${CI_TOOLS_ONLY:-}" ]; then exit 0; fi

echo "== deploy/kubernetes/*.yaml against Kubernetes $KUBERNETES_VERSION (strict)"
failed=0 count=0
for file in deploy/kubernetes/*.yaml; do
    [ "$(basename "$file")" = kustomization.yaml ] && continue
    count=$((count + 1))
    # It prints one line per resource (INFO when valid, ERROR with the reason when not) and
    # exits non-zero when any resource is invalid.
    if ! "$SCRIPTS/kubernetes-validate" --strict -k "$KUBERNETES_VERSION" "$file"; then
        failed=$((failed + 1))
    fi
done
[ "$count" -gt 0 ] || { echo "no manifest found in deploy/kubernetes/" >&2; exit 1; }
echo "kubernetes: $((count - failed)) passed, $failed failed"
[ "$failed" -eq 0 ]
