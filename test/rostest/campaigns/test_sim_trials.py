#!/usr/bin/env python3
"""run_experiments smoke (sc, direct, hybrid in sim1_central) through the real sim.launch, 2 workers:
every trial finishes (success or time-out, never a process failure) with a TrialResult-derived row,
and its time series holds what its architecture publishes."""

import csv
import os
import subprocess
import tempfile
import unittest

import numpy as np
import rospy
import rostest

from hybrid_sa.campaigns.suite import load_suite
from hybrid_sa.protocol.trial import read_series_csv

EXPECTED = {
    "sc": ("v_in_x", "v_sc_x", "p_box1"),
    "direct": ("v_in_x", "v_sc_x", "v_ca_x", "p_box1"),
    "hybrid": ("v_in_x", "v_sc_x", "v_ca_x", "v_blend_x", "w_sc", "p_box1"),
}


class SimTrialsTest(unittest.TestCase):
    def test_smoke_suite_through_sim_launch(self):
        trials = load_suite("smoke")["trials"]
        with tempfile.TemporaryDirectory() as out:
            run = subprocess.run(
                [
                    "rosrun",
                    "hybrid_sa",
                    "run_experiments",
                    "smoke",
                    "--out",
                    out,
                    "--jobs",
                    "2",
                    "--no-progress",
                    "--timeout",
                    "180",
                ],
                capture_output=True,
                text=True,
                timeout=330,
            )
            print(run.stdout[-2000:])
            with open(os.path.join(out, "smoke", "trials.csv")) as f:
                rows = {r["trial_id"]: r for r in csv.DictReader(f)}
            for t in trials:
                r = rows[t.trial_id]
                self.assertEqual(r["status"], "ok", r)
                self.assertIn(r["reason"], ("success", "timeout"))
                self.assertTrue(0.0 < float(r["time_s"]) <= 20.0)
                s = read_series_csv(os.path.join(out, "smoke", "series", t.trial_id + ".csv"))
                self.assertEqual(s["t"][0], 0.0)
                self.assertAlmostEqual(s["t"][-1], float(r["time_s"]), places=3)
                for column in EXPECTED[t.arch]:
                    self.assertIn(column, s, "%s: no %s" % (t.arch, column))
                    self.assertTrue(np.isfinite(s[column][5:]).all(), "%s: gaps in %s" % (t.arch, column))
                self.assertTrue(np.all(s["v_in_z"] == 0.0))  # the simulated user has no z
            self.assertEqual(run.returncode, 0, run.stdout[-2000:] + run.stderr[-2000:])
            self.assertTrue(os.path.exists(os.path.join(out, "smoke", "report.md")))


if __name__ == "__main__":
    rospy.init_node("test_sim_trials")
    rostest.rosrun("hybrid_sa", "test_sim_trials", SimTrialsTest)
