#!/usr/bin/env python3
"""run_experiments study sim-P01 on the real graph (each trial a roslaunch of sim.launch with the
simulated operator driving myo_control in its own ROS master): two trials of part 1, their rows
in trials.csv with participant and part, the supervisor's series, the plan, the report of 3.6 with
its figures; a second run resumes with nothing left and rewrites no data; bad input exits 2."""

import csv
import os
import subprocess
import tempfile
import unittest

import rospy
import rostest

from hybrid_sa.campaigns.study import STUDY_COLUMNS

CONFIG = os.path.join(os.path.dirname(os.path.abspath(__file__)), "study_tiny.yaml")


def study(out, *args):
    cmd = ["rosrun", "hybrid_sa", "run_experiments", "study", *args, "--config", CONFIG, "--out", out]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=400)  # a failure bound (wall)


class StudyTest(unittest.TestCase):
    def test_a_tiny_simulated_study_end_to_end(self):
        with tempfile.TemporaryDirectory() as out:
            first = study(out, "sim-P01")
            self.assertEqual(first.returncode, 0, first.stdout + first.stderr)
            folder = os.path.join(out, "study", "sim-P01")
            with open(os.path.join(folder, "trials.csv")) as f:
                rows = list(csv.DictReader(f))
            self.assertEqual(tuple(rows[0]), STUDY_COLUMNS)
            self.assertEqual(sorted(r["arch"] for r in rows), ["hybrid", "none"])
            with open(os.path.join(folder, "plan.csv")) as f:
                planned = [r["trial_id"] for r in csv.DictReader(f)]
            self.assertEqual([r["trial_id"] for r in rows], planned)  # in the planned order
            for r in rows:
                self.assertEqual(
                    (r["status"], r["reason"], r["input"], r["world"], r["participant"], r["part"]),
                    ("ok", "user_pick", "myo", "myo1", "sim-P01", "1"),
                    r,
                )
                self.assertTrue(r["source"].startswith("operator:steady seed "), r)
                # the operator fisted where it believed the gripper within its 2 cm (plus its misjudgement)
                self.assertLess(float(r["final_distance_m"]), 0.06, r)
                self.assertGreater(int(r["direction_changes"]), 0)
                self.assertTrue(os.path.exists(os.path.join(folder, "series", r["trial_id"] + ".csv")))
            for fig in ("part1_paths", "part1_times", "part1_direction_changes", "all_time_vs_direction_changes"):
                self.assertGreater(os.path.getsize(os.path.join(folder, "figures", fig + ".png")), 5000, fig)
            with open(os.path.join(folder, "report.md")) as f:
                report = f.read()
            self.assertIn("Participant sim-P01 (simulated operator steady)", report)
            self.assertIn("| 1 | 3.21 | Hybrid needs the fewest direction changes |", report)

            with open(os.path.join(folder, "trials.csv"), "rb") as f:
                data = f.read()
            again = study(out, "sim-P01")
            self.assertEqual(again.returncode, 0, again.stdout + again.stderr)
            self.assertIn("0 of the 2 trials of part(s) 1 to run", again.stdout)
            with open(os.path.join(folder, "trials.csv"), "rb") as f:
                self.assertEqual(f.read(), data)

            bad = study(out, "sim-P01", "--part", "4")
            self.assertEqual(bad.returncode, 2)
            self.assertIn("part 4 does not exist; the study has parts 1", bad.stderr)
            bad = study(out, "participant-1")
            self.assertEqual(bad.returncode, 2)
            self.assertIn("does not match", bad.stderr)


if __name__ == "__main__":
    rospy.init_node("test_study", anonymous=True)
    rostest.rosrun("hybrid_sa", "test_study", StudyTest)
