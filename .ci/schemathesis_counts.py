"""Reads a schemathesis NDJSON report: prints the test cases and response statuses of each
operation, and fails unless every operation was tested and every operation that takes input
(a body or parameters) got at least the wanted number of test cases.

usage: python3 .ci/schemathesis_counts.py REPORT.ndjson MIN_CASES
"""

import collections
import json
import sys


def main(path: str, minimum: int) -> int:
    cases = collections.defaultdict(collections.Counter)
    statuses = collections.defaultdict(collections.Counter)
    methods_with_input = set()
    selected = None
    for line in open(path, encoding="utf-8"):
        event = json.loads(line)
        if "LoadingFinished" in event:
            selected = event["LoadingFinished"]["statistic"]["operations"]["selected"]
        finished = event.get("ScenarioFinished")
        if not finished:
            continue
        recorder = finished["recorder"]
        label = recorder["label"]
        cases[label][finished["phase"]] += len(recorder.get("interactions", {}))
        for interaction in recorder.get("interactions", {}).values():
            response = interaction.get("response") or {}
            if "status_code" in response:
                statuses[label][response["status_code"]] += 1
            request = interaction.get("request") or {}
            if request.get("body") is not None or "?" in request.get("uri", request.get("url", "")):
                methods_with_input.add(label)
    print(f"{'operation':28} {'cases':>6}  by phase; response statuses")
    failed = []
    for label in sorted(cases):
        total = sum(cases[label].values())
        phases = ", ".join(f"{phase} {n}" for phase, n in sorted(cases[label].items()))
        codes = ", ".join(f"{code}: {n}" for code, n in sorted(statuses[label].items()))
        print(f"{label:28} {total:6}  {phases}; {codes}")
        takes_input = label.startswith(("POST", "PUT", "PATCH")) or label in methods_with_input
        if takes_input and total < minimum:
            failed.append(f"{label}: {total} test cases, fewer than {minimum}")
        if any(code >= 500 for code in statuses[label]):
            failed.append(f"{label}: a 5xx answer")
    if selected is not None and len(cases) != selected:
        failed.append(f"{len(cases)} operations tested of {selected}")
    for failure in failed:
        print(f"FAILED: {failure}", file=sys.stderr)
    print(f"schemathesis: {sum(sum(c.values()) for c in cases.values())} test cases over {len(cases)} operations")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], int(sys.argv[2])))
