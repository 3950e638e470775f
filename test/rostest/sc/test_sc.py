#!/usr/bin/env python3
"""SC node with a real master: this node plays the simulator (pose ticks, integrating v_sc), the user
(commands towards a goal) and the goal node; it checks belief convergence, one output per tick stamped
with it, bad-input rejection with its status code while the node keeps running, belief resets, and picks.

Two SC nodes run: / (always attracted, threshold off, user pick on) and /threshold (threshold on),
both with the latest blend weights; /waiting (wait_for_weights auto, default config) waits in
lockstep for the weights of its previous tick (eq. 2.33, docs/architecture.md) and announces its goals.
"""

import math
import os
import sys
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped, TwistStamped
from std_msgs.msg import Empty
from std_srvs.srv import Trigger

from hybrid_sa.msg import BlendWeights, Goal, GoalArray, GoalBelief, PickRequest
from hybrid_sa.protocol.params import load_defaults
from hybrid_sa.protocol.status import SCStatus
from hybrid_sa.ros.conversions import array_to_twist, make_pose, make_pose_stamped, pose_to_position, twist_to_array

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "support"))
import harness  # noqa: E402  (test/support: the rostests' shared harness)
from statuses import StatusRecorder  # noqa: E402

DOWN = (1.0, 0.0, 0.0, 0.0)  # gripper pointing down
X0 = np.array([0.45, 0.0, 0.2])
TARGETS = {"box0": np.array([0.95, 0.25, 0.09]), "box1": np.array([0.95, -0.25, 0.09])}
DT = 1.0 / 60.0
SPEED = 0.1
WEIGHTS_WAIT = load_defaults("sc")["weights_wait"]


def goal_msg(goal_id, targets, pose=None):
    return Goal(
        id=goal_id,
        pose=make_pose(pose if pose is not None else targets[0] - (0, 0, 0.06), DOWN),
        targets=[make_pose(t, DOWN) for t in targets],
        size=0.06,
    )


def goals_msg(goals):
    msg = GoalArray(goals=goals)
    msg.header.frame_id = "base_link"
    return msg


GOOD_GOALS = goals_msg([goal_msg(i, [t]) for i, t in TARGETS.items()])


class Stamps:
    """Strictly increasing tick stamps shared by every graph of this test (60 Hz of sim time)."""

    n = 0

    @classmethod
    def next(cls):
        cls.n += 1
        return rospy.Time(1000 + cls.n // 60, (cls.n % 60) * 16666666)


class Graph:
    """Publishers and recorders around one SC node in namespace ns."""

    def __init__(self, ns, free_run=False):
        self.ns = ns
        self.free_run = free_run  # free-run: the command goes first, the pose tick then uses the latest
        self.cond = harness.Events()
        self.outputs, self.beliefs, self.picks, self.received_at = {}, {}, [], {}
        self.goals_pub = rospy.Publisher(ns + "/goals", GoalArray, queue_size=1, latch=True)
        self.pose_pub = rospy.Publisher(ns + "/ur/gripper_pose", PoseStamped, queue_size=10)
        self.cmd_pub = rospy.Publisher(ns + "/user/cmd_vel", TwistStamped, queue_size=10)
        self.weights_pub = rospy.Publisher(ns + "/blend/weights", BlendWeights, queue_size=10)
        self.user_pick_pub = rospy.Publisher(ns + "/user/pick", Empty, queue_size=10)
        self.subs = [
            rospy.Subscriber(ns + "/sc/cmd_vel", TwistStamped, self.on_cmd),
            rospy.Subscriber(ns + "/sc/belief", GoalBelief, self.on_belief),
            rospy.Subscriber(ns + "/sc/pick", PickRequest, self.on_pick),
        ]
        self.reset = rospy.ServiceProxy(ns + "/sc/reset", Trigger)

    def wait_connected(self, timeout=20.0):
        deadline = time.monotonic() + timeout
        harness.wait_connected(
            [self.goals_pub, self.pose_pub, self.cmd_pub, self.weights_pub, self.user_pick_pub] + self.subs,
            timeout,
            "the SC node in %r" % self.ns,
        )
        rospy.wait_for_service(self.ns + "/sc/reset", timeout=max(1.0, deadline - time.monotonic()))

    def on_cmd(self, msg):
        with self.cond:
            self.received_at.setdefault(msg.header.stamp, time.perf_counter())
            self.outputs.setdefault(msg.header.stamp, []).append((twist_to_array(msg), msg.header.frame_id))
            self.cond.notify_all()

    def on_belief(self, msg):
        with self.cond:
            self.beliefs.setdefault(msg.header.stamp, []).append((list(msg.ids), np.array(msg.probabilities)))
            self.cond.notify_all()

    def on_pick(self, msg):
        with self.cond:
            self.picks.append(msg)
            self.cond.notify_all()

    def tick(self, x, u, frame="base_link", timeout=30.0, cmd_frame="base_link", then=None):
        """Publish the pose tick and the command (None: none) of one tick, then call then() if given;
        (stamp, v_sc, ids, p, latency s)."""
        stamp = Stamps.next()
        if self.free_run and u is not None:
            self.cmd_pub.publish(array_to_twist(u, stamp, cmd_frame))
            harness.apart(0.1)  # the command before the pose tick: the tick then uses it (the SC answers ticks only)
        start = time.perf_counter()
        self.pose_pub.publish(make_pose_stamped(x, DOWN, stamp, frame))
        if not self.free_run:
            self.cmd_pub.publish(array_to_twist(u, stamp, cmd_frame))
        if then is not None:
            then()
        self.cond.wait_until(
            lambda: stamp in self.outputs and stamp in self.beliefs,
            timeout,
            "sc/cmd_vel + sc/belief stamped %s from %r" % (stamp, self.ns),
        )
        ((v, frame_id),) = self.outputs[stamp][:1]
        assert frame_id == "base_link", frame_id
        ids, p = self.beliefs[stamp][0]
        return stamp, v, ids, p, self.received_at[stamp] - start

    def set_goals(self, msg, expected_ids, x=X0):
        """Publish goals and tick (u = 0 at x) until the belief lists expected_ids uniformly."""
        self.goals_pub.publish(msg)
        for _ in range(200):
            _, v, ids, p, _ = self.tick(x, np.zeros(3))
            if ids == expected_ids and np.allclose(p, 1.0 / len(ids)):
                return v
            time.sleep(0.01)
        raise AssertionError("belief of %r never became uniform over %s (last %s %s)" % (self.ns, expected_ids, ids, p))

    def drive(self, goal_id, x, ticks, until=None, pace=False):
        """The user heads for goal_id at SPEED while this 'simulator' integrates v_sc; the last x and history."""
        history = []
        next_time = time.perf_counter()
        for _ in range(ticks):
            to_goal = TARGETS[goal_id] - x
            u = SPEED * to_goal / max(np.linalg.norm(to_goal), 0.05)
            stamp, v, ids, p, latency = self.tick(x, u)
            history.append((stamp, ids, p, latency))
            x = x + v * DT
            if until is not None and until(ids, p):
                break
            if pace:  # 60 Hz of wall time, as in a live run
                next_time += DT
                time.sleep(max(0.0, next_time - time.perf_counter()))
        return x, history


class ScNodeTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.status = StatusRecorder(["/sc/status", "/threshold/sc/status", "/waiting/sc/status"])
        cls.sc = Graph("")
        cls.threshold = Graph("/threshold")
        cls.waiting = Graph("/waiting")
        cls.sc.wait_connected()
        cls.threshold.wait_connected()
        cls.waiting.wait_connected()
        cls.status.wait_connected()

    def setUp(self):
        self.status.clear()  # a test sees only the statuses of what it did

    def p_of(self, ids, p, goal_id):
        return p[ids.index(goal_id)]

    def test_1_belief_converges_one_output_per_tick_no_pick_when_disabled(self):
        g = self.sc
        g.set_goals(GOOD_GOALS, ["box0", "box1"])
        picks_before = len(g.picks)
        x, history = g.drive("box1", X0.copy(), 400, pace=True, until=lambda ids, p: self.p_of(ids, p, "box1") > 0.9)
        ticks = len(history)
        self.assertGreater(self.p_of(*history[-1][1:3], "box1"), 0.9, "p(box1) never above 0.9 in 400 ticks")
        self.assertLess(ticks, 300, "p(box1) > 0.9 only after %d ticks" % ticks)
        x, more = g.drive("box1", x, 30, pace=True)
        history += more
        self.assertGreater(self.p_of(*more[-1][1:3], "box1"), 0.9)
        harness.absence(0.3)  # a second output for a tick would have come by now
        with g.cond:
            for stamp, _, p, _ in history:
                self.assertEqual(len(g.outputs[stamp]), 1, "not exactly one sc/cmd_vel for tick %s" % stamp)
                self.assertEqual(len(g.beliefs[stamp]), 1, "not exactly one sc/belief for tick %s" % stamp)
                self.assertAlmostEqual(float(np.sum(p)), 1.0, places=9)
                self.assertLessEqual(float(np.max(p)), 0.99 + 1e-9)
        self.assertEqual(len(g.picks), picks_before, "sc/pick fired although the threshold is disabled")

    def test_2_bad_input_rejected_with_a_log_line_and_the_node_keeps_running(self):
        g = self.sc
        g.set_goals(GOOD_GOALS, ["box0", "box1"])
        u = np.array([0.1, -0.05, 0.0])
        _, v, _, p_before, _ = g.tick(X0, u)
        self.assertGreater(np.linalg.norm(v), 0.0)

        stamp, v, _, p, _ = g.tick(X0, (math.nan, 0.0, 0.0))
        np.testing.assert_array_equal(v, np.zeros(3))
        np.testing.assert_array_equal(p, p_before)  # no belief update on a rejected command
        self.status.wait_for("/sc/status", SCStatus.INPUT_REJECTED, stamp=stamp, detail="non-finite")

        stamp, _, _, _, _ = g.tick(X0, u)  # a good tick between: the same code again is a change
        self.status.wait_for("/sc/status", SCStatus.OK, stamp=stamp)
        stamp, v, _, _, _ = g.tick(X0, (1.0, 0.0, 0.0))
        np.testing.assert_array_equal(v, np.zeros(3))
        self.status.wait_for("/sc/status", SCStatus.INPUT_REJECTED, stamp=stamp, detail="above the limit")

        stamp, v, _, _, _ = g.tick((math.inf, 0.0, 0.2), u)
        np.testing.assert_array_equal(v, np.zeros(3))
        self.status.wait_for("/sc/status", SCStatus.POSE_REJECTED, stamp=stamp)

        stamp, v, _, p, _ = g.tick(X0, u, cmd_frame="tool0")  # a command in the tool frame is not base_link's
        np.testing.assert_array_equal(v, np.zeros(3))
        self.status.wait_for("/sc/status", SCStatus.INPUT_FRAME_REJECTED, stamp=stamp, detail="(frame 'tool0'")

        stamp, v, _, p, _ = g.tick(X0, u)  # still running, still assisting
        self.status.wait_for("/sc/status", SCStatus.OK, stamp=stamp)
        self.assertGreater(np.linalg.norm(v - u), 0.0)
        self.assertGreater(self.p_of(["box0", "box1"], p, "box1"), self.p_of(["box0", "box1"], p_before, "box1"))

        nan_target = TARGETS["box1"].copy()
        nan_target[2] = math.nan
        bad = goals_msg(
            [
                goal_msg("box0", [TARGETS["box0"]]),
                goal_msg("box0", [TARGETS["box1"]]),
                Goal(id="empty", pose=make_pose(TARGETS["box1"], DOWN), targets=[], size=0.06),
                goal_msg("nan_target", [nan_target], pose=TARGETS["box1"]),
                goal_msg("box1", [TARGETS["box1"]]),
            ]
        )
        g.set_goals(bad, ["box0", "box1"])
        for rejected in ("duplicate id 'box0'", "'empty' has no targets", "'nan_target' has a non-finite target"):
            self.status.wait_for("/sc/status", SCStatus.REFUSED_GOALS, detail=rejected)

        before = Stamps.n
        g.weights_pub.publish(BlendWeights(w_sc=math.nan, w_ca=0.0, alpha=0.0))
        harness.apart(0.2)  # the weights before the tick (the SC says nothing on taking them)
        stamp, _, _, p, _ = g.tick(X0, u)  # a NaN weight counts as 1: the belief still moves
        self.assertGreater(p[1], 0.5)
        self.status.wait_for("/sc/status", SCStatus.REFUSED_WEIGHTS, stamp=stamp)
        self.assertGreater(Stamps.n, before)

        g.goals_pub.publish(goals_msg([]))
        for _ in range(100):
            _, v, ids, _, _ = g.tick(X0, u)
            if not ids:
                break
            time.sleep(0.01)
        self.assertEqual(ids, [])
        np.testing.assert_allclose(v, u)  # no goals: v_sc = v_in
        self.status.wait_for("/sc/status", SCStatus.REFUSED_GOALS, detail="without usable goals")
        self.status.wait_for("/sc/status", SCStatus.NO_GOALS)
        g.set_goals(GOOD_GOALS, ["box0", "box1"])

    def test_3_new_goals_reset_service_and_w_sc(self):
        g = self.sc
        g.set_goals(GOOD_GOALS, ["box0", "box1"])
        x, history = g.drive("box1", X0.copy(), 60)
        self.assertGreater(history[-1][2][1], 0.6)
        g.set_goals(GOOD_GOALS, ["box0", "box1"])  # same goals again: still a reset (p(box1) 0.6 -> uniform)

        x, history = g.drive("box1", X0.copy(), 60)
        self.assertGreater(history[-1][2][1], 0.6)
        response = g.reset()
        self.assertTrue(response.success)
        _, v, ids, p, _ = g.tick(X0, np.zeros(3))
        np.testing.assert_allclose(p, [0.5, 0.5])

        # eq. 2.33: w_sc = 0 from blend (stamped at the previous tick) freezes the belief
        _, _, _, p_before, _ = g.tick(X0, np.array([0.1, -0.1, 0.0]))
        weights = BlendWeights(w_sc=0.0, w_ca=1.0, alpha=1.0)
        weights.header.stamp = rospy.Time(1000 + Stamps.n // 60, (Stamps.n % 60) * 16666666)
        g.weights_pub.publish(weights)
        harness.apart(0.2)  # the weights before the tick (the SC says nothing on taking them)
        _, _, _, p, _ = g.tick(X0, np.array([0.1, -0.1, 0.0]))
        np.testing.assert_allclose(p, p_before, atol=1e-12)
        g.reset()

    def test_4_threshold_pick_fires_once_per_trial(self):
        g = self.threshold
        g.set_goals(GOOD_GOALS, ["box0", "box1"])
        self.assertEqual(g.picks, [])
        x, history = g.drive("box1", X0.copy(), 400, until=lambda ids, p: bool(g.picks))
        self.assertEqual(len(g.picks), 1, "no pick within 400 ticks")
        pick = g.picks[0]
        self.assertEqual(pick.goal_id, "box1")
        np.testing.assert_allclose(pose_to_position(pick.target), TARGETS["box1"])
        self.assertIn(pick.header.stamp, [h[0] for h in history])
        p = history[-1][2]
        self.assertGreaterEqual(p[1], p[0] + 0.5)  # eq. 2.24 with p_thresh 0.5
        g.drive("box1", x, 60)
        harness.absence(0.2)  # a pick sent with the last ticks would have come by now
        self.assertEqual(len(g.picks), 1, "a second pick in the same trial")
        g.reset()  # a new trial picks again
        g.drive("box1", X0.copy(), 400, until=lambda ids, p: len(g.picks) > 1)
        self.assertEqual(len(g.picks), 2)

    def test_5_user_pick_once_per_trial(self):
        g = self.sc
        g.set_goals(GOOD_GOALS, ["box0", "box1"])
        x, _ = g.drive("box0", X0.copy(), 80)
        picks = len(g.picks)

        def pick_then_drive(n):
            """user/pick, then ticks until the pick the next tick sends came (at most 60)."""
            g.user_pick_pub.publish(Empty())
            g.drive("box0", x, 60, until=lambda ids, p: len(g.picks) >= n)
            g.cond.wait_until(lambda: len(g.picks) >= n, 30.0, quiet=True)  # the assertions say what is missing

        pick_then_drive(picks + 1)
        self.assertEqual(len(g.picks), picks + 1)
        self.assertEqual(g.picks[-1].goal_id, "box0")
        np.testing.assert_allclose(pose_to_position(g.picks[-1].target), TARGETS["box0"])
        g.user_pick_pub.publish(Empty())
        harness.wait_until(
            lambda: self.status.matching("/sc/status", SCStatus.REFUSED_PICK, detail="already picked"),
            30.0,
            cond=self.status.cond,
            quiet=True,
        )  # the second user/pick taken (and refused)
        g.drive("box0", x, 3)
        harness.absence(0.2)  # a pick sent with these ticks would have come by now
        self.assertEqual(len(g.picks), picks + 1, "two picks in one trial")
        self.status.wait_for("/sc/status", SCStatus.REFUSED_PICK, detail="already picked")
        g.reset()
        pick_then_drive(picks + 2)
        self.assertEqual(len(g.picks), picks + 2, "no pick after a reset")

    def test_6_always_attracted_moves_on_with_the_last_command(self):
        g = self.sc
        g.set_goals(GOOD_GOALS, ["box0", "box1"])
        u = np.array([0.1, -0.05, 0.0])
        _, v_cmd, _, _, _ = g.tick(X0, u)
        for _ in range(5):  # user idle: the last command goes on, assisted
            _, v, _, _, _ = g.tick(X0, np.zeros(3))
            self.assertGreater(float(v @ u), 0.9 * float(u @ u))
            np.testing.assert_allclose(v, v_cmd, atol=0.01)
        _, v, _, _, _ = g.tick(X0, (math.nan, 0.0, 0.0))
        np.testing.assert_array_equal(v, np.zeros(3))
        _, v, _, _, _ = g.tick(X0, np.zeros(3))  # the rejected input dropped the held command
        self.assertLess(np.linalg.norm(v), 0.07)  # the goals' pull alone: 2.45 / 40 m/s at most
        self.assertGreater(np.linalg.norm(v), 0.0)

    def test_7_lockstep_uses_exactly_the_previous_ticks_weights(self):
        g = self.waiting

        def weights(stamp, w_sc):
            msg = BlendWeights(w_sc=w_sc, w_ca=1.0 - w_sc, alpha=0.0)
            msg.header.stamp = stamp
            g.weights_pub.publish(msg)

        # readiness: the goals' uniform belief, latched, stamped 0 (no tick yet)
        g.goals_pub.publish(GOOD_GOALS)
        g.cond.wait_until(
            lambda: any(ids == ["box0", "box1"] for ids, _ in g.beliefs.get(rospy.Time(0), [])),
            30.0,
            "the readiness belief of /waiting/sc",
        )  # the latched one below is then this one
        ready = rospy.wait_for_message("/waiting/sc/belief", GoalBelief, timeout=30.0)
        self.assertEqual((ready.header.stamp, list(ready.ids)), (rospy.Time(0), ["box0", "box1"]))
        np.testing.assert_allclose(ready.probabilities, [0.5, 0.5])

        u = np.array([0.05, -0.1, 0.0])  # towards box1
        stamp_a, _, _, p_a, latency = g.tick(X0, u)  # the first tick has no previous one: w_sc = 1 at once
        self.assertGreater(p_a[1], 0.5)
        self.assertLess(latency, WEIGHTS_WAIT)
        # the weights of tick A say 0; a later message (not a tick's) says 1: the next tick uses A's
        weights(stamp_a, 0.0)
        weights(stamp_a + rospy.Duration(0, 1000000), 1.0)
        harness.apart(0.2)  # both before tick B (it would wait weights_wait for A's, not for the later one)
        stamp_b, _, _, p_b, _ = g.tick(X0, u)
        np.testing.assert_allclose(p_b, p_a, atol=1e-12, err_msg="tick B did not use the weights of tick A")
        # the weights of tick B come 0.1 s after tick C: C waits for them
        timer = threading.Timer(0.1, weights, (stamp_b, 0.0))
        _, _, _, p_c, latency = g.tick(X0, u, then=timer.start)  # 0.1 s from the pose tick on
        timer.join()
        self.assertGreater(latency, 0.09, "tick C did not wait for the weights of tick B")
        np.testing.assert_allclose(p_c, p_b, atol=1e-12)
        # the weights of tick C never come: after weights_wait the latest (B's, w_sc 0), logged
        stamp_d, _, _, p_d, latency = g.tick(X0, u)
        self.assertGreater(latency, 0.9 * WEIGHTS_WAIT)
        np.testing.assert_allclose(p_d, p_c, atol=1e-12)
        self.status.wait_for("/waiting/sc/status", SCStatus.WEIGHTS_LATE, stamp=stamp_d)
        # after a reset there is no previous tick again: w_sc = 1 without waiting
        self.assertTrue(g.reset().success)
        _, _, _, p_e, latency = g.tick(X0, u)
        self.assertGreater(p_e[1], 0.5)
        self.assertLess(latency, WEIGHTS_WAIT)


if __name__ == "__main__":
    rospy.init_node("test_sc")
    rostest.rosrun("hybrid_sa", "test_sc", ScNodeTest)
