#!/usr/bin/env bash
# The frontend's view of openapi/openapi.json: TypeScript types generated from it by
# openapi-typescript (clients/typescript/generated/, not committed), then `tsc --strict` over
# clients/typescript/check.ts (a request body for every operation, a reader of every 200 answer,
# and `@ts-expect-error` lines for wrong requests) and over every example of the document, each
# typed as what it is an example of. Each `@ts-expect-error TSnnnn:` line must fail with that
# very error, on its own line. Pinned versions (package.json, package-lock.json); needs Node 20
# and the npm registry.
set -euo pipefail
cd "$(dirname "$0")/.."

DIR=clients/typescript
GEN=$DIR/generated
START=$SECONDS

echo "== tools: openapi-typescript and typescript (npm ci)"
(cd "$DIR" && npm ci --no-audit --no-fund --ignore-scripts --loglevel=error)
BIN=$DIR/node_modules/.bin
node --version
"$BIN/openapi-typescript" --version
"$BIN/tsc" --version
# .ci/run fetches every step's tools in the background first (CI_TOOLS_ONLY=1 stops here).
if [ -n "${CI_TOOLS_ONLY:-}" ]; then exit 0; fi

echo "== generate $GEN/api.d.ts from openapi/openapi.json"
rm -rf "$GEN" && mkdir -p "$GEN"
# One copy of the document for the types and the examples both (it is regenerated in place).
DOC=$GEN/openapi.json
cp openapi/openapi.json "$DOC"
node -e 'JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"))' "$DOC"
# --empty-objects-unknown: a schema that is only `type: object` (GeoJSON feature properties)
# allows any member; by default openapi-typescript makes it Record<string, never> (no member).
# Run in clients/typescript: openapi-typescript reads a redocly.yaml in its working directory, and
# one with `apis` would replace the input given here.
(cd "$DIR" && node_modules/.bin/openapi-typescript generated/openapi.json --empty-objects-unknown --output generated/api.d.ts)

echo "== $GEN/examples.ts: every example of the document, typed"
node - "$DOC" "$GEN/examples.ts" <<'EOF'
const fs = require("fs");
const [docPath, outPath] = process.argv.slice(2);
const doc = JSON.parse(fs.readFileSync(docPath, "utf8"));
const deref = (v) => {
    while (v && typeof v === "object" && typeof v.$ref === "string" && v.$ref.startsWith("#/")) {
        v = v.$ref.slice(2).split("/").reduce((o, k) => o[k.replace(/~1/g, "/").replace(/~0/g, "~")], doc);
    }
    return v;
};
const examplesOf = (media) => {
    const out = [];
    if (media.example !== undefined) out.push(["example", media.example]);
    for (const [name, ex] of Object.entries(media.examples ?? {})) {
        const e = deref(ex);
        if (e && "value" in e) out.push([name, e.value]);
    }
    return out;
};
const q = JSON.stringify;
const lines = ['import type { components, paths } from "./api";', ""];
let count = 0;
const nulls = [];
const emit = (what, type, value) => {
    count += 1;
    lines.push(`// ${what}`, `export const example${count}: ${type} = ${JSON.stringify(value, null, 4)};`, "");
};
const methods = ["get", "put", "post", "delete", "options", "head", "patch", "trace"];
for (const [path, item] of Object.entries(doc.paths ?? {})) {
    for (const method of methods.filter((m) => item[m])) {
        const op = item[method];
        const at = `paths[${q(path)}][${q(method)}]`;
        const body = deref(op.requestBody);
        for (const [ct, media] of Object.entries(body?.content ?? {})) {
            for (const [name, value] of examplesOf(media)) {
                emit(`${method.toUpperCase()} ${path} request ${ct}: ${name}`, `${at}["requestBody"]["content"][${q(ct)}]`, value);
            }
        }
        for (const [status, response] of Object.entries(op.responses ?? {})) {
            for (const [ct, media] of Object.entries(deref(response).content ?? {})) {
                for (const [name, value] of examplesOf(media)) {
                    emit(`${method.toUpperCase()} ${path} ${status} ${ct}: ${name}`, `${at}["responses"][${status}]["content"][${q(ct)}]`, value);
                }
            }
        }
    }
}
for (const [name, schema] of Object.entries(doc.components?.schemas ?? {})) {
    const at = `components["schemas"][${q(name)}]`;
    const values = [...(schema.example !== undefined ? [schema.example] : []), ...(schema.examples ?? [])];
    for (const value of values) emit(`schema ${name}`, at, value);
    for (const [prop, sub] of Object.entries(schema.properties ?? {})) {
        const propValues = [...(sub.example !== undefined ? [sub.example] : []), ...(sub.examples ?? [])];
        for (const value of propValues) {
            // A null example is no value of a property that is never null: reported, not checked.
            if (value === null) nulls.push(`${name}.${prop}`);
            else emit(`schema ${name}, property ${prop}`, `NonNullable<${at}[${q(prop)}]>`, value);
        }
    }
}
fs.writeFileSync(outPath, lines.join("\n"));
console.log(`${count} examples`);
if (nulls.length) console.log(`warning: ${nulls.length} property examples are null, not checked: ${nulls.join(", ")}`);
EOF

echo "== tsc --strict --noEmit: check.ts and the examples"
printf '{ "extends": "../tsconfig.json", "files": ["../check.ts", "examples.ts"] }\n' >"$GEN/tsconfig.ci.json"
"$BIN/tsc" --strict --noEmit --pretty false -p "$GEN/tsconfig.ci.json"

echo "== each @ts-expect-error fails with its own error"
# check.ts again without the @ts-expect-error directives (the same lines, the import pointed at
# the same file): tsc must report exactly the errors the directives name, each on the line
# under its directive, and nothing else.
sed -e 's|// @ts-expect-error|// expected error|' -e 's|"\./generated/api"|"./api"|' "$DIR/check.ts" >"$GEN/check.expected-errors.ts"
printf '{ "extends": "../tsconfig.json", "files": ["check.expected-errors.ts"] }\n' >"$GEN/tsconfig.expected-errors.json"
{ grep -n '// @ts-expect-error' "$DIR/check.ts" || true; } | sed -E 's/^([0-9]+):.*@ts-expect-error (TS[0-9]+)?.*/\1 \2/' |
    awk '{ print $1 + 1, ($2 == "" ? "TS-unnamed" : $2) }' | sort -u >"$GEN/expected.txt"
"$BIN/tsc" --noEmit --pretty false -p "$GEN/tsconfig.expected-errors.json" >"$GEN/got.log" || true
{ grep -E '^[^ ].*\([0-9]+,[0-9]+\): error TS[0-9]+' "$GEN/got.log" || true; } |
    sed -E 's/^.*\(([0-9]+),[0-9]+\): error (TS[0-9]+).*/\1 \2/' | sort -u >"$GEN/got.txt"
if ! diff -u "$GEN/expected.txt" "$GEN/got.txt"; then
    echo "the errors (line code) of check.ts without its directives differ from what they name (- named, + reported):" >&2
    cat "$GEN/got.log" >&2
    exit 1
fi
echo "$(wc -l <"$GEN/expected.txt") expected errors, each as named"
echo "typescript: passed in $((SECONDS - START)) s"
