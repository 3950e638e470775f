#!/usr/bin/env python3
"""Determinism on the real graph (launch/sim.launch, lockstep, sim1_central): two batched trials of the
same goal and error in one launch (trials "box0:1 box0:1": the supervisor holds the user, resets the
world and the belief in between) give exactly the same gripper pose, belief and (hybrid) blend
weight sequences, tick for tick (docs/architecture.md: same world, config, goal and seed => the same
trajectory). The second trial starts after a reset, the first after a fresh start: both the SC's
eq. 2.33 feedback (weights of the previous tick) and every node's readiness before the first tick
are exercised. ~arch: hybrid | direct. supervisor_required:=false: the graph outlives the trials.
"""

import os
import sys
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped

from hybrid_sa.msg import BlendWeights, GoalBelief, TrialResult
from hybrid_sa.protocol.params import load_defaults

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "support"))
import harness  # noqa: E402  (test/support: the rostests' shared harness)

RESULT_WAIT = 200.0  # wall s for both results, a failure bound (start-up ~3-5 s, a trial ~1-3 s on 2 cores;
#                      several times that on a loaded machine)
START = load_defaults("ur_control")["start_time"]


class DeterminismTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.arch = rospy.get_param("~arch")
        cls.cond = harness.Events()
        cls.poses, cls.beliefs, cls.weights, cls.results = {}, {}, {}, []
        rospy.Subscriber("/ur/gripper_pose", PoseStamped, cls.on_pose, queue_size=5000)
        rospy.Subscriber("/sc/belief", GoalBelief, cls.on_belief, queue_size=5000)
        rospy.Subscriber("/blend/weights", BlendWeights, cls.on_weights, queue_size=5000)
        rospy.Subscriber("/trial/result", TrialResult, cls.on_result, queue_size=10)

    @classmethod
    def on_pose(cls, msg):
        p, q = msg.pose.position, msg.pose.orientation
        with cls.cond:
            cls.poses[msg.header.stamp] = (p.x, p.y, p.z, q.x, q.y, q.z, q.w)
            cls.cond.notify_all()

    @classmethod
    def on_belief(cls, msg):
        with cls.cond:
            cls.beliefs.setdefault(msg.header.stamp, []).append((tuple(msg.ids), tuple(msg.probabilities)))
            cls.cond.notify_all()

    @classmethod
    def on_weights(cls, msg):
        with cls.cond:
            cls.weights.setdefault(msg.header.stamp, []).append((msg.w_sc, msg.w_ca, msg.alpha))
            cls.cond.notify_all()

    @classmethod
    def on_result(cls, msg):
        with cls.cond:
            cls.results.append(msg)
            cls.cond.notify_all()

    def trial(self, start, end):
        """Per tick of [start, end]: (pose, beliefs, weights), in tick order."""
        ticks = sorted(t for t in self.poses if start - 1e-6 <= t.to_sec() <= end.to_sec() + 1e-6)
        return (
            [self.poses[t] for t in ticks],
            [self.beliefs.get(t) for t in ticks],
            [self.weights.get(t) for t in ticks],
        )

    def test_two_identical_trials(self):
        self.cond.wait_until(lambda: len(self.results) >= 2, RESULT_WAIT, "two /trial/result")
        with self.cond:
            results = list(self.results)
        self.assertEqual(len(results), 2, "not two trial results within %.0f s" % RESULT_WAIT)

        def deciding_ticks_in():  # the deciding ticks' beliefs and weights may come after their results
            return all(
                r.header.stamp in self.beliefs and (self.arch != "hybrid" or r.header.stamp in self.weights)
                for r in results
            )

        self.cond.wait_until(deciding_ticks_in, 30.0, quiet=True)  # the assertions below say what is missing
        with self.cond:
            self.assertIn(rospy.Time.from_sec(START), self.poses, "missed the first tick of the launch")
            first = self.trial(START, results[0].header.stamp)
            # the simulator stops at the first trial's deciding tick: the next tick is the second trial's first
            second_start = min(t.to_sec() for t in self.poses if t.to_sec() > results[0].header.stamp.to_sec() + 1e-6)
            second = self.trial(second_start, results[1].header.stamp)
        for r in results:
            self.assertTrue(r.success, r.reason)
        poses, beliefs, weights = first
        self.assertGreater(len(poses), 60, "a trial of less than a second?")
        self.assertEqual(len(second[0]), len(poses), "the trials have %d and %d ticks" % (len(poses), len(second[0])))
        self.assertTrue(all(b is not None and len(b) == 1 for b in beliefs + second[1]), "not one belief per tick")
        for name, a, b in zip(("gripper pose", "belief", "blend weights"), first, second):
            diverged = next((i for i, (x, y) in enumerate(zip(a, b)) if x != y), None)
            self.assertIsNone(
                diverged,
                "%s differs first at tick %s: %s vs %s"
                % (name, diverged, diverged is not None and a[diverged], diverged is not None and b[diverged]),
            )
        p_box0 = [dict(zip(*b[0][:2]))["box0"] for b in beliefs]
        self.assertEqual(p_box0[0], p_box0[0])  # not NaN
        self.assertGreater(max(p_box0), 0.6, "the belief never moved towards box0")
        self.assertGreater(np.ptp(np.array(poses)[:, 1]), 0.1, "the gripper hardly moved")
        if self.arch == "hybrid":
            self.assertTrue(all(w is not None and len(w) == 1 for w in weights), "not one weights message per tick")
            w_sc = np.array([w[0][0] for w in weights])
            self.assertLess(w_sc.min(), 0.5, "w_sc never fell: the feedback of eq. 2.33 is not exercised")
        print("%s: two trials of %d ticks, identical poses, beliefs and weights" % (self.arch, len(poses)))


if __name__ == "__main__":
    rospy.init_node("test_determinism")
    rostest.rosrun("hybrid_sa", "test_determinism", DeterminismTest)
