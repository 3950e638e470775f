#!/usr/bin/env python3
"""run_experiments on the 3-trial smoke suite with 2 workers: a valid trials.csv (one ok row per trial,
in suite order, each with the run's provenance, also in its series JSON and the report's header),
per-trial series, figures and report.md; a second run resumes (runs nothing); a fresh run gives a
byte-identical trials.csv (determinism in lockstep). Ctrl-C of a run started with SIGINT ignored (a
background job of a non-interactive shell) ends it with 130 and leaves no roslaunch, master or node.
The provenance rules of a rerun: test_runner_provenance.py."""

import csv
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
import unittest

import rospy
import rostest

from hybrid_sa.campaigns.results import COLUMNS
from hybrid_sa.campaigns.suite import load_suite

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "support"))
import harness  # noqa: E402  (test/support: the rostests' shared harness)

HERE = os.path.dirname(os.path.abspath(__file__))
FAKE = os.path.normpath(os.path.join(HERE, "..", "trial", "fake_trial.launch"))  # the trial tests' fake simulator


def run(out, *extra, suite="smoke"):
    cmd = [
        "rosrun",
        "hybrid_sa",
        "run_experiments",
        suite,
        "--launch",
        FAKE,
        "--out",
        out,
        "--jobs",
        "2",
        "--no-progress",
        "--timeout",
        "180",
    ] + list(extra)
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300)  # failure bounds (wall): a loaded machine


class RunnerTest(unittest.TestCase):
    def test_smoke_suite_end_to_end(self):
        trials = load_suite("smoke")["trials"]
        with tempfile.TemporaryDirectory() as a, tempfile.TemporaryDirectory() as b:
            first = run(a)
            self.assertEqual(first.returncode, 0, first.stdout + first.stderr)
            self.assertIn("3 trials run", first.stdout)
            out = os.path.join(a, "smoke")
            with open(os.path.join(out, "trials.csv")) as f:
                rows = list(csv.DictReader(f))
            self.assertEqual(tuple(rows[0]), COLUMNS)
            self.assertEqual([r["trial_id"] for r in rows], [t.trial_id for t in trials])
            pid = rows[0]["provenance"]
            for r in rows:
                self.assertEqual((r["status"], r["success"], r["reason"]), ("ok", "1", "success"), r)
                self.assertGreater(float(r["time_s"]), 1.0)
                self.assertLess(float(r["final_distance_m"]), 0.02 + 1e-9)
                self.assertTrue(os.path.exists(os.path.join(out, "series", r["trial_id"] + ".csv")))
                self.assertEqual(r["provenance"], pid)
                with open(os.path.join(out, "series", r["trial_id"] + ".json")) as f:
                    saved = json.load(f)
                self.assertEqual(saved["provenance"]["id"], pid)  # written by the supervisor
                self.assertIn("world:=%s input:=%s" % (r["world"], r["input"]), saved["launch"])
            with open(os.path.join(out, "provenance", pid + ".json")) as f:
                record = json.load(f)
            self.assertIn("config/experiments/smoke.yaml", record["files"])
            self.assertIn("config/worlds/sim1_central.yaml", record["files"])
            for fig in ("smoke_trajectories.png", "smoke_times.png", "smoke_z.png", "normalised_times.png"):
                self.assertGreater(os.path.getsize(os.path.join(out, "figures", fig)), 5000, fig)
            with open(os.path.join(out, "report.md")) as f:
                report = f.read()
            self.assertIn("3 trials finished, 0 failed to run", report)
            self.assertIn("All 3 finished rows have provenance `%s`" % pid, report)

            again = run(a)  # resumable: every trial has its row
            self.assertEqual(again.returncode, 0, again.stdout + again.stderr)
            self.assertIn("0 trials run", again.stdout)

            fresh = run(b, "--only", "arch=sc,hybrid")
            self.assertEqual(fresh.returncode, 0, fresh.stdout + fresh.stderr)
            self.assertIn("2 trials run", fresh.stdout)
            with open(os.path.join(out, "trials.csv")) as f:
                expected = [ln for ln in f if "-direct-" not in ln]
            with open(os.path.join(b, "smoke", "trials.csv")) as f:
                self.assertEqual(f.readlines(), expected)  # same trials, same bytes

    def test_ctrl_c_in_a_background_job_stops_every_launch(self):
        with tempfile.TemporaryDirectory() as out:
            cmd = [
                "rosrun",
                "hybrid_sa",
                "run_experiments",
                "smoke",
                "--launch",
                FAKE,
                "--out",
                out,
                "--jobs",
                "2",
                "--no-progress",
                "--batch",
                "1",
            ]
            proc = subprocess.Popen(
                cmd,
                stdout=subprocess.PIPE,
                stderr=subprocess.STDOUT,
                text=True,
                preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN),
            )
            harness.wait_until(
                lambda: [p for p in processes(out) if "fake_ur_sim" in p],
                40.0,
                "a trial's fake_ur_sim running (no trial started)",
            )
            # the trial's three nodes up (a node still in init_node may sit out SIGINT)
            harness.wait_until(lambda: harness.nodes_up(out, at_least=3), 60.0, "the trial's nodes started")
            started = time.monotonic()
            proc.send_signal(signal.SIGINT)
            text, _ = proc.communicate(timeout=120)
            self.assertEqual(proc.returncode, 130, text)
            self.assertIn("interrupted", text)
            self.assertLess(time.monotonic() - started, 12.0, "SIGINT reached roslaunch (no 15 s SIGTERM fallback)")
            harness.wait_until(lambda: not processes(out), 30.0, quiet=True)  # (exiting ones a moment more)
            self.assertEqual(processes(out), [])  # roslaunch, its master and nodes (their logs are under out)


def processes(word):
    """Command lines of the running processes that contain word (run_experiments' own left out)."""
    return harness.processes(word, exclude=("run_experiments",))


if __name__ == "__main__":
    rospy.init_node("test_runner")
    rostest.rosrun("hybrid_sa", "test_runner", RunnerTest)
