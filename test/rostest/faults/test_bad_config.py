#!/usr/bin/env python3
"""Each node with one bad parameter or a stray argument (or the graph with its timeouts or speed limits out of order) exits non-zero at
start and its message names the key, the value and the allowed range. The nodes run against this
test's master under names of their own, so their private parameters do not meet."""

import os
import subprocess
import sys
import unittest

import rospy
import rostest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "support"))
from harness import record  # noqa: E402  (test/support: the rostests' shared harness)

# (script, private parameter assignments, what its message must contain)
CASES = [
    ("ca", ["_inscribed_radius:=-0.07"], "inscribed_radius = -0.07; allowed: a number in (0.0, 0.5] m"),
    ("ca", ["_samples:=abc"], "samples = 'abc'; allowed: a list of 2 items"),
    ("ca", ["_inscribed_raduis:=0.07"], "inscribed_raduis = 0.07; allowed: no such parameter"),
    ("sc", ["_max_speed:=-0.5"], "max_speed = -0.5; allowed: a number in (0.0, 2.0] m/s"),
    ("blend", ["_timeout:=-0.25"], "timeout = -0.25; allowed: a number in (0.0, 5.0] s"),
    ("blend", ["_timeout:=0.9"], "blend/timeout (0.9 s) must be below blend/user_timeout (0.8 s)"),
    ("octomap", ["_resolution:=-0.01"], "resolution = -0.01; allowed: a number in [0.001, 1.0] m"),
    ("ur_control", ["_tick_rate:=0"], "tick_rate = 0; allowed: a number in [1.0, 1000.0] Hz"),
    # bad_config.test sets /blend/max_speed 0.5: the graph's speed limits out of order
    ("ur_control", ["_max_speed:=0.4"], "blend/max_speed (0.5 m/s) must be at most ur_control/max_speed (0.4 m/s)"),
    ("myo_control", ["_imu_frames:=[]"], "imu_frames = []; allowed: a list of at least 1 items"),
    ("sim_input", ["_error_index:=7"], "error_index = 7; allowed: an integer in [-2, 2]"),
    # a stray word (rospy ignores it): every node refuses it in node_params, before its parameters
    ("sim_input", ["sim_once"], "unexpected arguments sim_once: a node takes only remappings"),
]


class BadConfigTest(unittest.TestCase):
    def test_every_bad_value_stops_its_node_naming_it(self):
        runs = [
            subprocess.Popen(
                ["rosrun", "hybrid_sa", script, "__name:=bad_%d" % n] + assignments,
                stdout=subprocess.PIPE,
                stderr=subprocess.STDOUT,
                text=True,
            )
            for n, (script, assignments, _) in enumerate(CASES)
        ]  # together: each start-up takes seconds
        for run, (script, assignments, expected) in zip(runs, CASES):
            output, _ = run.communicate(timeout=200)
            with self.subTest(script=script, assignments=assignments):
                record(
                    {
                        "kind": "parameter",
                        "case": "%s %s" % (script, " ".join(assignments)),
                        "exit": run.returncode,
                        "message": next((line.strip() for line in output.splitlines() if expected in line), ""),
                    }
                )
                self.assertEqual(
                    run.returncode, 2, "%s %s: exit %d\n%s" % (script, assignments, run.returncode, output[-2000:])
                )
                self.assertIn(expected, output)
                self.assertNotIn("Traceback", output)


if __name__ == "__main__":
    rospy.init_node("bad_config_test")
    rostest.rosrun("hybrid_sa", "bad_config", BadConfigTest)
