#!/usr/bin/env python3
"""Five trials (sim2, sim1_central, hybrid, box0, i = -2..2) run in one launch with --batch 5, the
supervisor holding the user and resetting the world between them, give byte for byte the trials.csv
of five fresh launches (--batch 1): a trial's result does not depend on the trials before it."""

import os
import subprocess
import tempfile
import unittest

import rospy
import rostest

FAKE = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "trial", "fake_trial.launch"))
ONLY = ["--only", "sim=sim2", "--only", "world=sim1_central", "--only", "arch=hybrid", "--only", "goal=box0"]


def run(out, batch):
    cmd = [
        "rosrun",
        "hybrid_sa",
        "run_experiments",
        "physical",
        "--launch",
        FAKE,
        "--out",
        out,
        "--jobs",
        "2",
        "--no-progress",
        "--timeout",
        "120",
        "--batch",
        str(batch),
    ] + ONLY
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300)  # failure bounds (wall): a loaded machine


class RunnerBatchTest(unittest.TestCase):
    def test_batch_equals_fresh_launches(self):
        with tempfile.TemporaryDirectory() as a, tempfile.TemporaryDirectory() as b:
            batched = run(a, 5)
            self.assertEqual(batched.returncode, 0, batched.stdout + batched.stderr)
            self.assertIn("5 trials run", batched.stdout)
            fresh = run(b, 1)
            self.assertEqual(fresh.returncode, 0, fresh.stdout + fresh.stderr)
            with open(os.path.join(a, "physical", "trials.csv")) as f:
                batch_rows = f.read()
            with open(os.path.join(b, "physical", "trials.csv")) as f:
                fresh_rows = f.read()
            self.assertEqual(batch_rows.count(",ok,"), 5, batch_rows)
            self.assertEqual(batch_rows, fresh_rows)
            with open(os.path.join(a, "physical", "timing.csv")) as f:
                self.assertEqual(sum(",5," in line for line in f), 5)  # all five shared one launch


if __name__ == "__main__":
    rospy.init_node("test_runner_batch")
    rostest.rosrun("hybrid_sa", "test_runner_batch", RunnerBatchTest)
