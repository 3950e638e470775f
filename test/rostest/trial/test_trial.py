#!/usr/bin/env python3
"""A trial through the real sim_input and trial_supervisor on the kinematic fake simulator
ends exactly as the same user, monitor and contact model predict offline, tick for tick, and its
TrialResult, JSON and time-series CSV agree; the JSON and the bag's sidecar carry the supervisor's
provenance (this checkout's commit, the world's and the node YAMLs' hashes, the launch arguments)."""

import json
import os
import sys
import threading
import time
import unittest

import numpy as np
import rospy
import rostest

from hybrid_sa.inputs.sim_input import SimulatedUser
from hybrid_sa.msg import TrialResult
from hybrid_sa.protocol.params import CONFIG_DIR, load_defaults
from hybrid_sa.protocol.provenance import code_state, sha256_file
from hybrid_sa.protocol.trial import TrialMonitor, contact_episodes, direction_changes, read_series_csv, world_goal
from hybrid_sa.protocol.world import goal_target, load_world

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fake_ur_sim  # noqa: E402  (the fake's own model: tick stamps, kinematics, contacts)

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "support"))
import harness  # noqa: E402  (test/support: the rostests' shared harness)

TEST_TMP = harness.scratch_dir()


def predict(world_name, goal_id, error_index, mode):
    """The trial computed offline: outcome, number of ticks, collision episodes, direction changes."""
    user_cfg, trial_cfg = load_defaults("sim_input"), load_defaults("trial_supervisor")
    world = load_world(world_name)
    goal = world_goal(world, goal_id)
    user = SimulatedUser(
        goal["position"], error_index, mode, np.radians(user_cfg["epsilon_deg"]), user_cfg["speed"], user_cfg["period"]
    )
    monitor = TrialMonitor(
        goal_target(goal, trial_cfg["pick_offset"]), trial_cfg["success_radius"], trial_cfg["time_limit"]
    )
    x, cmds, contacts = world["robot"]["gripper_start"].copy(), [], []
    for k in range(1, 5000):
        t = fake_ur_sim.tick_stamp(k).to_sec()
        contacts += [(t, ("gripper", name)) for name in fake_ur_sim.touching(world, x)]
        v = user.step(t, x)
        cmds.append(v)
        if monitor.update(t, x):
            break
        x = fake_ur_sim.step(x, v)
    episodes = contact_episodes([c[0] for c in contacts], [c[1] for c in contacts], trial_cfg["contact_gap"])
    return monitor.outcome, k, len(episodes), direction_changes(cmds, np.radians(trial_cfg["direction_change_deg"]))


class TrialTest(unittest.TestCase):
    def test_trial_matches_offline_prediction(self):
        started = time.time()
        got = []
        done = threading.Event()
        rospy.Subscriber("/trial/result", TrialResult, lambda m: (got.append(m), done.set()))
        self.assertTrue(done.wait(180.0), "no /trial/result within 180 s")
        r = got[0]
        outcome, ticks, collisions, changes = predict("sim1_central", "box0", -1, "sim_periodic")
        self.assertTrue(outcome.success and collisions >= 1, "the scenario must succeed and collide")
        self.assertEqual(
            (r.world, r.arch, r.input, r.goal, r.error_index), ("sim1_central", "none", "sim_periodic", "box0", -1)
        )
        self.assertEqual((r.success, r.reason), (True, "success"))
        self.assertAlmostEqual(r.time_s, outcome.time_s, places=6)
        self.assertAlmostEqual(r.final_distance_m, outcome.final_distance_m, places=9)
        self.assertEqual(r.collisions, collisions)
        self.assertEqual(r.direction_changes, changes)

        out = os.path.join(TEST_TMP, "hybrid_sa_rostest_trial", "series")
        with open(os.path.join(out, "trial_test.json")) as f:
            saved = json.load(f)
        self.assertGreater(os.path.getmtime(os.path.join(out, "trial_test.json")), started - 60)
        self.assertEqual((saved["success"], saved["collisions"]), (True, collisions))
        record = saved["provenance"]
        self.assertEqual(record["code"], code_state())
        self.assertEqual(
            record["files"]["config/worlds/sim1_central.yaml"],
            sha256_file(os.path.join(CONFIG_DIR, "worlds", "sim1_central.yaml")),
        )
        self.assertIn("config/trial_supervisor.yaml", record["files"])
        self.assertIn("error:=-1", record["launch"]["args"])
        with open(os.path.join(TEST_TMP, "hybrid_sa_rostest_trial", "bags", "trial_test.provenance.json")) as f:
            self.assertEqual(json.load(f), record)
        series = read_series_csv(os.path.join(out, "trial_test.csv"))
        self.assertEqual(len(series["t"]), ticks)
        self.assertAlmostEqual(series["t"][-1], outcome.time_s, places=5)
        self.assertEqual(int(np.nansum(series["collision"])), collisions)
        self.assertGreater(np.nansum(series["in_contact"]), collisions)  # contacts last several ticks
        v_in = np.stack([series["v_in_" + a] for a in "xyz"], axis=1)
        self.assertFalse(np.any(np.isnan(v_in)), "a tick without its v_in")
        np.testing.assert_allclose(np.linalg.norm(v_in, axis=1), 0.1, atol=1e-6)
        np.testing.assert_array_equal(v_in[:, 2], 0.0)
        np.testing.assert_allclose(series["v_out_x"], series["v_in_x"])  # the `none` chain
        self.assertNotIn("w_sc", series)  # no blend in this graph: no empty columns invented


if __name__ == "__main__":
    rospy.init_node("test_trial")
    rostest.rosrun("hybrid_sa", "test_trial", TrialTest)
