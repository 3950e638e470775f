#!/usr/bin/env python3
"""arch:=hybrid_goal in sim4 (physical protocol) through run_experiments and the real sim.launch, 2 workers:
the user aiming at box1 with error -1 (the hybrid stops in front of the central block there: docs/experiments.md,
suite `physical`) reaches it without a collision, and a user who switches from box0 to box1 halfway
(switch_to) reaches box1 with the belief on box1 at the end."""

import csv
import os
import subprocess
import tempfile
import unittest

import rospy
import rostest
import yaml

from hybrid_sa.protocol.trial import read_series_csv

SUITE = {
    "name": "hybrid_goal_test",
    "experiments": [
        {
            "sim": "aimed",
            "input": "sim_periodic",
            "sc_profile": "not_attracted",
            "goals": ["box1"],
            "errors": [-1],
            "worlds": {"sim4": ["hybrid_goal"]},
        },
        {
            "sim": "switch",
            "input": "sim_periodic",
            "sc_profile": "not_attracted",
            "goals": ["box0"],
            "errors": [0],
            "launch_args": {"switch_to": "box1"},
            "worlds": {"sim4": ["hybrid_goal"]},
        },
    ],
}


class HybridGoalTest(unittest.TestCase):
    def test_sim4_passage_and_a_switching_user(self):
        with tempfile.TemporaryDirectory() as out:
            path = os.path.join(out, "hybrid_goal_test.yaml")
            with open(path, "w") as f:
                yaml.safe_dump(SUITE, f)
            run = subprocess.run(
                [
                    "rosrun",
                    "hybrid_sa",
                    "run_experiments",
                    path,
                    "--out",
                    out,
                    "--jobs",
                    "2",
                    "--no-progress",
                    "--timeout",
                    "240",
                ],
                capture_output=True,
                text=True,
                timeout=420,
            )
            print(run.stdout[-2000:])
            with open(os.path.join(out, "hybrid_goal_test", "trials.csv")) as f:
                rows = {r["sim"]: r for r in csv.DictReader(f)}
            for sim in ("aimed", "switch"):
                self.assertEqual(rows[sim]["status"], "ok", rows[sim])
                self.assertEqual(rows[sim]["success"], "1", rows[sim])
                self.assertEqual(rows[sim]["collisions"], "0", rows[sim])
            s = read_series_csv(os.path.join(out, "hybrid_goal_test", "series", rows["switch"]["trial_id"] + ".csv"))
            self.assertGreater(s["p_box1"][-1], s["p_box0"][-1], "the belief followed the switch")
            self.assertEqual(run.returncode, 0, run.stdout[-2000:] + run.stderr[-2000:])


if __name__ == "__main__":
    rospy.init_node("test_hybrid_goal")
    rostest.rosrun("hybrid_sa", "test_hybrid_goal", HybridGoalTest)
