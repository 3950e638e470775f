#!/usr/bin/env python3
"""The fault matrix's cases (make reliability): the JSON lines the fault rostests wrote (dead nodes, bad
parameters, a rogue ca/clear, users' worlds; $HYBRID_SA_FAULTS_OUT) plus the launch-argument cases of
test/unit/test_launch_args.py and the command-line cases of test/unit/test_command_lines.py, run here,
into OUT.json (docs/results/reliability/cases.json); then docs/reliability.md is regenerated from it
(hybrid_sa.campaigns.pages.fault_matrix, make docs). Usage: reliability.py FAULTS.jsonl OUT.json, or
reliability.py --keep-faults OUT.json (make reliability-args): the fault rostests' rows kept from OUT.json as
they were last measured, the launch-argument and command-line cases (seconds, no master) run again."""

import json
import os
import re
import sys
import tempfile

from hybrid_sa.campaigns.pages import verdicts
from hybrid_sa.campaigns.publish import write_docs

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "test", "unit"))
# the cases live with their unit tests
from test_command_lines import CASES as COMMAND_LINES  # noqa: E402
from test_command_lines import run as run_script  # noqa: E402
from test_launch_args import BAD, NO_ADDRESS, parse  # noqa: E402


def main(faults_path, out_path):
    if faults_path == "--keep-faults":
        with open(out_path) as f:
            old = json.load(f)
        kills, params, messages, worlds = (old.get(k, []) for k in ("kills", "parameters", "messages", "worlds"))
    else:
        with open(faults_path) as f:
            rows = [json.loads(line) for line in f if line.strip()]
        kills = [r for r in rows if r["kind"] == "kill"]
        params = [r for r in rows if r["kind"] == "parameter"]
        messages = [r for r in rows if r["kind"] == "message"]
        worlds = [r for r in rows if r["kind"] == "world"]
    args = []
    for arg, expected in BAD.items():
        run = parse(arg)
        text = run.stdout + run.stderr
        args.append(
            {
                "case": arg,
                "exit": run.returncode,
                "message": next((line.strip() for line in text.splitlines() if expected in line), ""),
            }
        )
    run = parse(ROS_HOSTNAME=None, ROS_IP=None)
    args.append(
        {
            "case": "(no argument; neither ROS_HOSTNAME nor ROS_IP set)",
            "exit": run.returncode,
            "message": next(
                (line.strip() for line in (run.stdout + run.stderr).splitlines() if NO_ADDRESS in line), ""
            ),
        }
    )
    lines = []
    for script, argv, status, expected in COMMAND_LINES:
        with tempfile.TemporaryDirectory() as tmp:
            code, out, err = run_script(script, argv, tmp)
            expected = expected.format(tmp=tmp)
            message = next((ln for ln in err.splitlines() if expected in ln), "")
            lines.append(
                {
                    "case": " ".join([script] + argv),
                    "exit": code,
                    "expected_exit": status,
                    "message": re.sub(r"\x1b\[[0-9;]*m", "", message)
                    .strip()  # roslaunch's colours
                    .replace(tmp, "{tmp}")
                    .replace(ROOT + "/", ""),
                }
            )
    cases = {
        "kills": kills,
        "parameters": params,
        "messages": messages,
        "worlds": worlds,
        "launch_arguments": args,
        "command_lines": lines,
    }
    os.makedirs(os.path.dirname(out_path), exist_ok=True)
    with open(out_path, "w") as f:
        json.dump(cases, f, indent=1, sort_keys=True)
        f.write("\n")
    problems = []
    print("publish: regenerated %s" % (", ".join(write_docs(problems=problems)) or "nothing (all current)"))
    for p in problems:
        print("publish: left as it was: %s" % p)
    safe, clear = verdicts(cases)
    print("%s: %d cases, %d safe, %d clear messages" % (out_path, len(safe), sum(safe), sum(clear)))
    return 0 if all(safe) else 1


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
