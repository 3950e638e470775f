#!/usr/bin/env python3
"""The fresh-machine check's record (make fresh-check PUBLISH=1): per release, whether it passed, the phase times of
logs/summary.txt, the set-up steps and the test counts of logs/<release>.log, into OUT.json
(docs/results/fresh_check/summary.json); docs/setup.md's block is rendered from it (make docs).
Usage: fresh_summary.py CACHE_LOGS COMMIT OUT.json RELEASE..."""

import json
import os
import re
import sys
import time


def release_record(logs, release):
    phases = {}
    with open(os.path.join(logs, "summary.txt")) as f:
        for line in f:
            m = re.match(r"fresh-check %s: (.+?)\s+(\d+) s$" % re.escape(release), line.strip())
            if m:
                phases[m.group(1)] = int(m.group(2))
    with open(os.path.join(logs, release + ".log")) as f:
        log = f.read()
    steps = dict(re.findall(r"\] (apt|venv|build): (?:done|ready) in (\d+) s", log))
    unit = re.findall(r"\] unit tests: (.+)", log)
    rostests = re.findall(r"\] rostests: (\d+) passed, (\d+) failed", log)
    return {
        "passed": "make: *** " not in log and bool(unit),
        "phases": phases,
        "steps": {k: int(v) for k, v in steps.items()},
        "unit_tests": unit[-1].strip() if unit else None,
        "rostests_passed": int(rostests[-1][0]) if rostests else None,
    }


def main(logs, commit, out, *releases):
    ended = os.path.getmtime(os.path.join(logs, "summary.txt"))  # the run's, not this script's
    record = {
        "commit": commit,
        "date": time.strftime("%Y-%m-%d", time.gmtime(ended)),
        "cpus": os.cpu_count(),
        "releases": {r: release_record(logs, r) for r in releases},
    }
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out, "w") as f:
        json.dump(record, f, indent=1, sort_keys=True)
        f.write("\n")
    print("fresh-check: published %s" % out)


if __name__ == "__main__":
    main(*sys.argv[1:])
