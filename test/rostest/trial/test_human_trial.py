#!/usr/bin/env python3
"""Human mode of the trial supervisor on the real graph (sim.launch input:=myo, a recording replayed):
the fist ends the trial at the next tick with reason "user_pick", without a 20 s limit or the
simulated user's hold service; v_in's direction changes up to the fist are in the TrialResult, the
JSON and the series CSV, written next to an earlier run's without overwriting it. Cases (~case): fist_off_target (human_trial.test, myo_demo.csv: +y, +x, +z
then a fist far from box0, a failure) and pick_on_target (human_pick.test, myo_reach_box0.csv, 3.6.1:
+y, +x to 1.4 cm from box0's target, through the 3 cm sphere without ending, then a fist: a success)."""

import json
import os
import shutil
import sys
import time
import unittest

import numpy as np
import rospy
import rostest
from sensor_msgs.msg import Imu
from std_msgs.msg import Empty, String
from std_srvs.srv import SetBool, SetBoolResponse

from hybrid_sa.msg import TrialResult
from hybrid_sa.protocol.params import load_defaults
from hybrid_sa.protocol.trial import direction_changes, read_series_csv, world_goal
from hybrid_sa.protocol.world import goal_target, load_world

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "support"))
import harness  # noqa: E402  (test/support: the rostests' shared harness)

TEST_TMP = harness.scratch_dir()

# fist_at: s after the recording's first sample (see the recordings' headers).
CASES = {
    "fist_off_target": dict(
        arch="hybrid",
        out=os.path.join(TEST_TMP, "hybrid_sa_rostest_human"),
        name="human_trial",
        fist_at=4.0,
        success=False,
        changes=2,
    ),
    "pick_on_target": dict(
        arch="none",
        out=os.path.join(TEST_TMP, "hybrid_sa_rostest_human_pick"),
        name="human_pick",
        fist_at=6.8,
        success=True,
        changes=1,
    ),
}
RADIUS = 0.03  # sim.launch's success_radius for a human (3.6.2)


class HumanTrialTest(unittest.TestCase):
    def setUp(self):
        self.lock = harness.Events()  # the recorded messages' lock; waits wake on each of them
        self.results, self.picks, self.fists, self.imu, self.holds = [], [], [], [], []
        rospy.Subscriber("/trial/result", TrialResult, self.add, callback_args=self.results)
        rospy.Subscriber("/user/pick", Empty, lambda m: self.add(rospy.get_time(), self.picks))
        rospy.Subscriber(
            "/myo_raw/myo_gest_str", String, lambda m: m.data == "FIST" and self.add(rospy.get_time(), self.fists)
        )
        rospy.Subscriber("/myo_raw/myo_imu", Imu, lambda m: self.add(m.header.stamp.to_sec(), self.imu))
        # Stands in for the simulated user's hold: a human trial must never call it.
        rospy.Service(
            "/sim_input/hold", SetBool, lambda req: (self.add(req.data, self.holds), SetBoolResponse(True, ""))[1]
        )

    def add(self, item, store):
        with self.lock:
            store.append(item)
            self.lock.notify_all()

    def test_fist_ends_the_trial(self):
        case = CASES[rospy.get_param("~case")]
        started = time.time()
        # An earlier run of the same name: a human run must not overwrite it (it becomes <name>-2).
        series_dir = os.path.join(case["out"], "series")
        shutil.rmtree(series_dir, ignore_errors=True)
        os.makedirs(series_dir)
        earlier = os.path.join(series_dir, case["name"] + ".json")
        with open(earlier, "w") as f:
            f.write("{}")
        rospy.sleep(0.5)
        self.assertFalse(self.results, "the trial ended before the test started")
        self.lock.wait_until(lambda: self.results, 200.0, lambda: "/trial/result (sim time %.2f)" % rospy.get_time())
        r = self.results[0]
        self.assertEqual((r.arch, r.world, r.input, r.goal), (case["arch"], "sim1_central", "myo", "box0"))
        self.assertEqual((r.reason, r.success), ("user_pick", case["success"]))
        if case["success"]:
            self.assertLessEqual(r.final_distance_m, RADIUS)
        else:
            self.assertGreater(r.final_distance_m, RADIUS)

        # The trial ends at the first tick at or after the pick, the fist's (one pick).
        self.assertEqual(len(self.picks), 1, self.picks)
        self.assertEqual(len(self.fists), 1, self.fists)
        self.assertAlmostEqual(self.fists[0] - self.imu[0], case["fist_at"], delta=0.1)
        decided = r.header.stamp.to_sec()
        self.assertGreaterEqual(decided, self.picks[0] - 1e-6)
        self.assertLess(
            decided - self.picks[0], 0.1, "the trial ended %.3f s after the pick" % (decided - self.picks[0])
        )
        self.assertLess(decided - r.time_s, self.imu[0], "the trial started after the replay")

        # Direction changes of v_in up to the fist (the 45 deg-apart MYO directions count).
        self.assertEqual(r.direction_changes, case["changes"])
        with open(earlier) as f:
            self.assertEqual(f.read(), "{}")
        path = os.path.join(series_dir, case["name"] + "-2")
        with open(path + ".json") as f:
            saved = json.load(f)
        self.assertGreater(os.path.getmtime(path + ".json"), started)
        self.assertEqual(
            (saved["reason"], saved["success"], saved["direction_changes"]),
            ("user_pick", case["success"], case["changes"]),
        )
        self.assertIn(
            "arch:=%s world:=sim1_central input:=myo" % case["arch"],  # a human run carries its provenance
            saved["provenance"]["launch"]["args"],
        )
        series = read_series_csv(path + ".csv")
        self.assertAlmostEqual(series["t"][-1], r.time_s, places=5)
        v_in = np.stack([series["v_in_" + a] for a in "xyz"], axis=1)
        cfg = load_defaults("trial_supervisor")
        self.assertEqual(direction_changes(v_in, np.radians(cfg["direction_change_deg"])), case["changes"])
        v = load_defaults("myo_control")["speed"]
        moving = v_in[np.linalg.norm(np.nan_to_num(v_in), axis=1) > 0]
        self.assertTrue(np.allclose(np.abs(moving).max(axis=1), v), "v_in is not the MYO's per-axis v_o")
        if case["success"]:
            # 3.6.1: the gripper was within 3 cm for a while before the fist, and the trial went on.
            target = goal_target(world_goal(load_world("sim1_central"), "box0"), cfg["pick_offset"])
            d = np.linalg.norm(np.stack([series[a] for a in "xyz"], axis=1) - target, axis=1)
            inside = np.flatnonzero(d <= RADIUS)
            self.assertGreater(len(inside), 10)
            self.assertLess(series["t"][inside[0]], r.time_s - 0.5)
            np.testing.assert_array_equal(v_in[:, 2][~np.isnan(v_in[:, 2])], 0.0)  # planar
        self.assertEqual(self.holds, [])


if __name__ == "__main__":
    rospy.init_node("test_human_trial")
    rostest.rosrun("hybrid_sa", "test_human_trial", HumanTrialTest)
