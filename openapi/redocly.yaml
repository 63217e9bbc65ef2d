# Redocly CLI lint of openapi/openapi.json (.ci/contract.sh): the recommended rules, with these
# switched off, each for its reason.
extends:
  - recommended
rules:
  # The rules across fields (`allOf` of `oneOf`/`anyOf`/`not` of `required` lists) name
  # properties that the parent schema defines, as JSON Schema allows; the rule only looks inside
  # the subschema that holds `required`.
  no-required-schema-properties-undefined: off
  # /healthz, /readyz and /metrics answer every request (a probe or a scrape has nothing to get
  # wrong); they have no 4xx to document.
  operation-4xx-response: off
