#!/usr/bin/env python3
"""CA and blend nodes on a real master, lockstep: zero before the map, then the costmap with cleared goal
squares (/late, the one CA and blend whose map comes in a test); a user heading straight at the obstacle turned aside with the same norm and the weights
favouring CA; free space left alone; NaN rejected with a log line; a missing v_sc or v_ca -> zero;
the nodes keep running throughout; closed loop (the test integrates the gripper): hybrid goes around
the obstacle with w_ca rising near it and falling after; a CA waiting for its goals (/ready) publishes
no costmap and commands zero until each goal has its clear square; lockstep determinism of the blend:
a late v_in (a paused user) is waited for and marks nothing dead, a newer pose tick ends an older
unanswered one without an answer; a clear square around no goal is refused, naming its sender. Each
zero and refusal is asserted by the status code the node publishes for it (~status, statuses.py).

One graph; each test sets up what it needs and they run in any order: the map, goals and squares of /ca
and /direct/ca (and the map of /ready/ca) come once in setUpClass, /late's and /ready's goals in the
test that checks what happens before them."""

import math
import os
import sys
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import Point, PoseStamped, TwistStamped
from nav_msgs.msg import OccupancyGrid
from rosgraph_msgs.msg import Clock
from visualization_msgs.msg import MarkerArray

from hybrid_sa.control.blend import blend, ca_weight, intervention_angle
from hybrid_sa.msg import BlendWeights, ClearRegion, Goal, GoalArray
from hybrid_sa.protocol.params import load_defaults
from hybrid_sa.protocol.status import BlendStatus, CAStatus
from hybrid_sa.ros.conversions import array_to_twist, make_pose, make_pose_stamped, twist_to_array

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "support"))
import harness  # noqa: E402  (test/support: the rostests' shared harness)
from statuses import StatusRecorder  # noqa: E402

BLEND = load_defaults("blend")
RES, ORIGIN, N = 0.01, (0.0, -1.0), 200  # 2 m x 2 m at 1 cm
OBSTACLE, OBSTACLE_R = (0.72, 0.0), 0.06  # sim1's central prism
GOALS = {"box0": (0.95, 0.25), "box1": (0.95, -0.25)}
CUBE, CLEAR_SIDE = 0.06, 0.10
NEAR = (0.55, 0.0, 0.2)  # gripper in front of the obstacle
FREE = (0.3, -0.5, 0.2)
V_USER = np.array([0.1, 0.0, 0.01])  # straight at the obstacle, a little up


def cell_centers():
    idx = np.arange(N) + 0.5
    return np.stack(np.meshgrid(ORIGIN[0] + idx * RES, ORIGIN[1] + idx * RES), axis=-1)


def test_map():
    """Occupancy (row = y): obstacle disc and both goal cubes occupied, unknown strip x < 0.05."""
    c = cell_centers()
    grid = np.zeros((N, N), np.int8)
    grid[np.linalg.norm(c - OBSTACLE, axis=-1) <= OBSTACLE_R] = 100
    for g in GOALS.values():
        grid[np.all(np.abs(c - g) <= CUBE / 2, axis=-1)] = 100
    grid[c[..., 0] < 0.05] = -1
    msg = OccupancyGrid()
    msg.header.frame_id = "world"
    msg.info.resolution, msg.info.width, msg.info.height = RES, N, N
    msg.info.origin.position.x, msg.info.origin.position.y = ORIGIN
    msg.info.origin.orientation.w = 1.0
    msg.data = grid.ravel().tolist()
    return msg


def goal_array():
    goals = GoalArray(
        goals=[Goal(id=i, pose=make_pose((x, y, 0.03), (0, 0, 0, 1)), size=CUBE) for i, (x, y) in GOALS.items()]
    )
    goals.header.frame_id = "world"
    return goals


def cell(grid, xy):
    col, row = (int(math.floor((xy[i] - ORIGIN[i]) / RES)) for i in (0, 1))
    return grid[row, col]


def grid_of(costmap):
    return np.array(costmap.data, np.int8).reshape(N, N)


def goal_squares_free(costmaps):
    """The latest costmap has both goal cells free."""
    return bool(costmaps) and all(cell(grid_of(costmaps[-1]), g) == 0 for g in GOALS.values())


def angle_deg(a, b):
    return math.degrees(math.acos(np.clip(np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b)), -1, 1)))


class CaBlendTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.cond = harness.Events()
        cls.out = {
            "/ca/cmd_vel": {},
            "/blend/cmd_vel": {},
            "/blend/weights": {},
            "/direct/ca/cmd_vel": {},
            "/ready/ca/cmd_vel": {},
            "/late/ca/cmd_vel": {},
            "/late/blend/cmd_vel": {},
            "/late/blend/weights": {},
        }
        cls.arrival, cls.counts = {}, {}
        cls.costmaps = []
        cls.clock_pub = rospy.Publisher("/clock", Clock, queue_size=10)
        cls.pose_pub = rospy.Publisher("/ur/gripper_pose", PoseStamped, queue_size=10)
        cls.user_pub = rospy.Publisher("/user/cmd_vel", TwistStamped, queue_size=10)
        cls.sc_pub = rospy.Publisher("/sc/cmd_vel", TwistStamped, queue_size=10)
        cls.map_pub = rospy.Publisher("/octomap/projected_map", OccupancyGrid, queue_size=1, latch=True)
        cls.clear_pub = rospy.Publisher("/ca/clear", ClearRegion, queue_size=10)
        cls.goals_pub = rospy.Publisher("/goals", GoalArray, queue_size=1, latch=True)
        cls.ready_clear_pub = rospy.Publisher("/ready/ca/clear", ClearRegion, queue_size=10)
        cls.ready_goals_pub = rospy.Publisher("/ready/goals", GoalArray, queue_size=1, latch=True)
        cls.late_map_pub = rospy.Publisher("/late/octomap/projected_map", OccupancyGrid, queue_size=1, latch=True)
        cls.late_clear_pub = rospy.Publisher("/late/ca/clear", ClearRegion, queue_size=10)
        cls.late_goals_pub = rospy.Publisher("/late/goals", GoalArray, queue_size=1, latch=True)
        subs = []
        for topic, kind in [
            ("/ca/cmd_vel", TwistStamped),
            ("/blend/cmd_vel", TwistStamped),
            ("/direct/ca/cmd_vel", TwistStamped),
            ("/blend/weights", BlendWeights),
            ("/ready/ca/cmd_vel", TwistStamped),
            ("/late/ca/cmd_vel", TwistStamped),
            ("/late/blend/cmd_vel", TwistStamped),
            ("/late/blend/weights", BlendWeights),
        ]:
            subs.append(rospy.Subscriber(topic, kind, cls.on_output, callback_args=topic, queue_size=50))
        subs.append(
            rospy.Subscriber("/ca/costmap", OccupancyGrid, cls.on_costmap, callback_args=cls.costmaps, queue_size=5)
        )
        cls.late_costmaps = []
        subs.append(
            rospy.Subscriber(
                "/late/ca/costmap", OccupancyGrid, cls.on_costmap, callback_args=cls.late_costmaps, queue_size=5
            )
        )
        cls.ready_costmaps = []
        subs.append(
            rospy.Subscriber("/ready/ca/costmap", OccupancyGrid, cls.cond.recorder(cls.ready_costmaps), queue_size=5)
        )
        cls.statuses = StatusRecorder(
            ["/ca/status", "/blend/status", "/ready/ca/status", "/late/ca/status", "/late/blend/status"]
        )
        cls.markers = []
        rospy.Subscriber("/direct/ca/trajectories", MarkerArray, cls.cond.recorder(cls.markers), queue_size=5)
        cls.t = 1.0
        harness.wait_connected(
            [
                (cls.pose_pub, 6),
                (cls.user_pub, 5),
                (cls.sc_pub, 3),
                (cls.clear_pub, 2),
                (cls.ready_clear_pub, 1),
                (cls.ready_goals_pub, 1),
                (cls.late_clear_pub, 1),
            ],
            40.0,
            "the CAs and blends subscribed",
        )
        harness.wait_connected(subs + cls.statuses.subs, 40.0, "this test subscribed to the CAs' and blends' outputs")
        # /ca's and /direct/ca's map, goals and both goal squares (/ready/ca takes the map alone)
        cls.goals_pub.publish(goal_array())
        cls.map_pub.publish(test_map())
        for box in GOALS.values():
            region = ClearRegion(center=Point(box[0], box[1], 0.03), side=CLEAR_SIDE)
            region.header.frame_id = "world"
            cls.clear_pub.publish(region)
        cls.cond.wait_until(lambda: goal_squares_free(cls.costmaps), 60.0, "a /ca/costmap with both goal squares free")

    @classmethod
    def on_output(cls, msg, topic):
        with cls.cond:
            value = msg if topic.endswith("/weights") else twist_to_array(msg)
            cls.out[topic].setdefault(msg.header.stamp, value)
            cls.counts[(topic, msg.header.stamp)] = cls.counts.get((topic, msg.header.stamp), 0) + 1
            cls.arrival.setdefault((topic, msg.header.stamp), time.time())
            cls.cond.notify_all()

    @classmethod
    def on_costmap(cls, msg, costmaps):
        with cls.cond:
            costmaps.append(msg)
            cls.cond.notify_all()

    def tick(self, position, v_user=V_USER, v_sc=V_USER, user=True, sc=True, sc_first=False, sc_frame="base_link"):
        """One control tick as the simulator, user and SC would publish it; returns (stamp, wall time)."""
        CaBlendTest.t += 1.0 / 60.0
        stamp = rospy.Time.from_sec(round(CaBlendTest.t, 6))
        self.clock_pub.publish(Clock(clock=stamp))
        sent = time.time()
        if sc and sc_first:  # a revived SC's message reaching the blend before the pose tick (no race)
            self.sc_pub.publish(array_to_twist(v_sc, stamp, sc_frame))
            harness.apart(0.1)
        self.pose_pub.publish(make_pose_stamped(position, (1, 0, 0, 0), stamp, "base_link"))
        if user:
            self.user_pub.publish(array_to_twist(v_user, stamp))
        if sc and not sc_first:
            self.sc_pub.publish(array_to_twist(v_sc, stamp, sc_frame))
        return stamp, sent

    def wait(self, topic, stamp, timeout=30.0):
        self.cond.wait_until(lambda: stamp in self.out[topic], timeout, "%s stamped %.3f" % (topic, stamp.to_sec()))
        return self.out[topic][stamp]

    def setUp(self):
        self.statuses.clear()  # a test sees only the statuses of what it did

    def expect_normal_blend(self, stamp, v_sc, v_user):
        """blend/cmd_vel and weights of this tick equal eq. 2.29-2.32 on what CA answered."""
        v_ca = self.wait("/ca/cmd_vel", stamp)
        weights = self.wait("/blend/weights", stamp)
        v_out = self.wait("/blend/cmd_vel", stamp)
        alpha = intervention_angle(v_user, v_ca, BLEND["stop_angle"])
        w_ca = ca_weight(alpha, BLEND["k"], BLEND["alpha_thresh"], BLEND["h"])
        self.assertAlmostEqual(weights.alpha, alpha, places=9)
        self.assertAlmostEqual(weights.w_ca, w_ca, places=9)
        self.assertAlmostEqual(weights.w_sc + weights.w_ca, 1.0, places=12)
        np.testing.assert_allclose(v_out, blend(v_sc, v_ca, w_ca), atol=1e-12)
        return v_ca, weights, v_out

    def test_1_zero_before_the_map_then_the_costmap_inflated_with_goal_squares_free(self):
        stamp, _ = self.tick(NEAR)
        np.testing.assert_array_equal(self.wait("/late/ca/cmd_vel", stamp), [0.0, 0.0, 0.0])  # z too
        np.testing.assert_allclose(self.wait("/late/blend/cmd_vel", stamp), [0.0, 0.0, 0.0], atol=1e-12)
        self.assertGreater(self.wait("/late/blend/weights", stamp).w_ca, 0.999)  # the CA stopping a moving user
        self.statuses.wait_for("/late/ca/status", CAStatus.NO_MAP, stamp=stamp, detail="waiting for the map")

        box0, box1 = GOALS["box0"], GOALS["box1"]
        self.late_clear_pub.publish(ClearRegion(center=Point(box0[0], box0[1], 0.03), side=CLEAR_SIDE))
        harness.apart(0.3)  # nothing to await: this square must reach the CA before the goals and the map
        self.late_goals_pub.publish(goal_array())
        self.late_map_pub.publish(test_map())
        harness.apart(0.3)  # likewise: the map first, then the square after it
        region = ClearRegion(center=Point(box1[0], box1[1], 0.03), side=CLEAR_SIDE)
        region.header.frame_id = "world"
        self.late_clear_pub.publish(region)  # after it
        self.late_clear_pub.publish(region)  # repeated: harmless
        self.cond.wait_until(
            lambda: goal_squares_free(self.late_costmaps), 60.0, "a /late/ca/costmap with both goal squares free"
        )
        msg = self.late_costmaps[-1]
        grid = grid_of(msg)
        self.assertEqual((msg.info.width, msg.info.height), (N, N))
        self.assertAlmostEqual(msg.info.resolution, RES, places=6)  # float32 in the message
        self.assertEqual(msg.header.frame_id, "world")
        c = cell_centers()
        for g in GOALS.values():  # the cube and its margin: free, and not inflated from the cube
            self.assertTrue(np.all(grid[np.all(np.abs(c - g) <= CLEAR_SIDE / 2 - RES, axis=-1)] == 0))
        self.assertEqual(cell(grid, OBSTACLE), 100)  # lethal -> 100
        self.assertEqual(cell(grid, (OBSTACLE[0] - OBSTACLE_R - 0.04, 0.0)), 99)  # inscribed -> 99
        graded = cell(grid, (OBSTACLE[0] - OBSTACLE_R - 0.11, 0.0))
        self.assertTrue(1 <= graded <= 98, graded)  # inflated -> 1..98
        self.assertEqual(cell(grid, FREE), 0)
        self.assertEqual(cell(grid, (0.02, 0.5)), -1)  # unknown -> -1
        stamp, _ = self.tick(FREE)  # with its map: free space is left alone
        np.testing.assert_allclose(self.wait("/late/ca/cmd_vel", stamp), V_USER, atol=1e-12)
        self.statuses.wait_for("/late/ca/status", CAStatus.OK, stamp=stamp)

    def test_2_refuses_a_square_around_no_goal_naming_the_sender(self):
        before = len(self.costmaps)
        self.clear_pub.publish(ClearRegion(center=Point(OBSTACLE[0], OBSTACLE[1], 0.03), side=0.30))  # over the prism
        self.clear_pub.publish(ClearRegion(center=Point(GOALS["box0"][0], GOALS["box0"][1], 0.03), side=0.30))
        self.statuses.wait_for("/ca/status", CAStatus.REFUSED_CLEAR, detail="from %s" % rospy.get_name())
        harness.absence(0.3)  # after the refusal: a rebuilt costmap would have come by now
        self.assertEqual(len(self.costmaps), before, "a refused square rebuilt the costmap")
        grid = grid_of(self.costmaps[-1])
        self.assertEqual(cell(grid, OBSTACLE), 100)  # the prism is still lethal

    def test_3_straight_at_the_obstacle_is_turned_aside_and_ca_dominates(self):
        stamp, _ = self.tick(NEAR)
        v_ca, weights, _ = self.expect_normal_blend(stamp, V_USER, V_USER)
        self.assertAlmostEqual(np.linalg.norm(v_ca[:2]), np.linalg.norm(V_USER[:2]), places=9)
        self.assertAlmostEqual(v_ca[2], V_USER[2], places=12)  # z passes through
        self.assertTrue(20.0 < angle_deg(v_ca[:2], V_USER[:2]) < 90.0, v_ca)
        self.assertGreater(weights.w_ca, 0.9)

    def test_4_free_space_is_left_to_the_shared_control(self):
        v_sc = np.array([0.06, 0.05, 0.0])
        stamp, _ = self.tick(FREE, v_sc=v_sc)
        v_ca, weights, v_out = self.expect_normal_blend(stamp, v_sc, V_USER)
        np.testing.assert_allclose(v_ca, V_USER, atol=1e-12)
        self.assertLess(weights.w_ca, 0.01)
        np.testing.assert_allclose(v_out, v_sc, atol=1e-3)
        # the "direct" CA (input remapped to /sc/cmd_vel) avoids on v_sc instead of v_in
        np.testing.assert_allclose(self.wait("/direct/ca/cmd_vel", stamp), v_sc, atol=1e-12)

    def test_5_nan_is_rejected_with_a_log_line_and_the_nodes_keep_running(self):
        stamp, _ = self.tick(NEAR, v_user=np.array([math.nan, 0.0, 0.0]))
        np.testing.assert_array_equal(self.wait("/ca/cmd_vel", stamp), [0.0, 0.0, 0.0])
        np.testing.assert_array_equal(self.wait("/blend/cmd_vel", stamp), [0.0, 0.0, 0.0])
        self.statuses.wait_for("/ca/status", CAStatus.INPUT_REJECTED, stamp=stamp)
        self.statuses.wait_for("/blend/status", BlendStatus.INPUT_REJECTED, stamp=stamp, detail="user/cmd_vel")
        stamp, _ = self.tick(NEAR, v_sc=np.array([0.1, math.inf, 0.0]))
        np.testing.assert_array_equal(self.wait("/blend/cmd_vel", stamp), [0.0, 0.0, 0.0])
        self.assertEqual(self.wait("/blend/weights", stamp).w_sc, 0.0)
        self.statuses.wait_for("/blend/status", BlendStatus.INPUT_REJECTED, stamp=stamp, detail="sc/cmd_vel")
        self.statuses.wait_for("/ca/status", CAStatus.OK, stamp=stamp)  # its input is fine again
        stamp, _ = self.tick(NEAR, sc_frame="tool0")
        np.testing.assert_array_equal(self.wait("/blend/cmd_vel", stamp), [0.0, 0.0, 0.0])
        self.statuses.wait_for(
            "/blend/status", BlendStatus.INPUT_FRAME_REJECTED, stamp=stamp, detail="sc/cmd_vel (frame 'tool0'"
        )
        stamp, _ = self.tick(NEAR)
        self.expect_normal_blend(stamp, V_USER, V_USER)
        self.statuses.wait_for("/blend/status", BlendStatus.OK, stamp=stamp)

    def test_6_missing_v_sc_or_v_ca_gives_zero_not_the_other(self):
        timeout = BLEND["timeout"]
        stamp, sent = self.tick(FREE, sc=False)  # SC dead: v_ca (= v_in here) must not pass through
        self.assertEqual(self.wait("/ca/cmd_vel", stamp)[0], V_USER[0])
        np.testing.assert_array_equal(self.wait("/blend/cmd_vel", stamp), [0.0, 0.0, 0.0])
        self.assertGreaterEqual(self.arrival[("/blend/cmd_vel", stamp)] - sent, timeout * 0.9)
        self.assertEqual(self.wait("/blend/weights", stamp).w_ca, 1.0)
        self.statuses.wait_for("/blend/status", BlendStatus.INPUT_LATE, stamp=stamp, detail="sc/cmd_vel")
        stamp, _ = self.tick(FREE, sc=False)  # still dead: answered at once, so the simulator steps on
        np.testing.assert_array_equal(self.wait("/blend/cmd_vel", stamp), [0.0, 0.0, 0.0])
        self.statuses.wait_for("/blend/status", BlendStatus.INPUT_DEAD, stamp=stamp, detail="sc/cmd_vel")
        stamp, _ = self.tick(FREE, sc_first=True)  # SC back
        self.expect_normal_blend(stamp, V_USER, V_USER)
        self.statuses.wait_for("/blend/status", BlendStatus.OK, stamp=stamp)
        stamp, _ = self.tick(FREE, user=False)  # no v_in: the CA has no input, v_ca never comes
        np.testing.assert_array_equal(self.wait("/blend/cmd_vel", stamp), [0.0, 0.0, 0.0])
        self.statuses.wait_for("/blend/status", BlendStatus.USER_PAUSED, stamp=stamp, detail="ca/cmd_vel")
        late = array_to_twist(V_USER, stamp)  # a late input for an answered tick changes nothing
        self.user_pub.publish(late)
        self.wait("/ca/cmd_vel", stamp)  # the late v_in did reach the CA, so its v_ca goes to the blend
        answered = stamp
        stamp, _ = self.tick(NEAR)  # ... which takes it before this tick's v_ca (one connection)
        self.expect_normal_blend(stamp, V_USER, V_USER)
        np.testing.assert_array_equal(self.out["/blend/cmd_vel"][answered], [0.0, 0.0, 0.0])
        self.assertEqual(self.counts[("/blend/cmd_vel", answered)], 1, "one output per tick")

    def test_7_closed_loop_hybrid_goes_around_with_the_weights_moving_to_ca_and_back(self):
        x, w_ca = np.array(NEAR[:2]) - (0.1, 0.0), []
        clearance = math.inf
        for _ in range(300):  # 5 s of sim time, user and SC straight at the obstacle
            stamp, _ = self.tick(
                (x[0], x[1], NEAR[2]), v_user=np.array([0.1, 0.0, 0.0]), v_sc=np.array([0.1, 0.0, 0.0])
            )
            v_out = self.wait("/blend/cmd_vel", stamp)
            w_ca.append(self.wait("/blend/weights", stamp).w_ca)
            x = x + v_out[:2] / 60.0
            clearance = min(clearance, np.linalg.norm(x - OBSTACLE) - OBSTACLE_R)
        self.assertGreater(clearance, 0.055, "the gripper (radius 0.055) touched the obstacle")
        self.assertGreater(x[0], OBSTACLE[0] + OBSTACLE_R + 0.05, "did not get past the obstacle")
        self.assertGreater(max(w_ca), 0.9)
        self.assertLess(w_ca[-1], 0.05, "the weights did not go back to SC after the obstacle")
        self.assertTrue(self.markers, "no debug MarkerArray from the CA with debug_markers")
        chosen = [m for m in self.markers[-1].markers if m.color.g > 0.8]
        self.assertEqual(len(chosen), 1)
        self.assertEqual(len(chosen[0].points), load_defaults("ca")["t_samples"])

    def test_8_a_ca_waiting_for_its_goals_has_no_map_until_every_goal_square_came(self):
        v_user = np.array([0.06, 0.05, 0.0])

        def ready_cmd():
            stamp, _ = self.tick(FREE, v_user=v_user, v_sc=v_user)
            return self.wait("/ready/ca/cmd_vel", stamp)

        # the map is in (setUpClass) but no goals: no costmap, zero (z too)
        np.testing.assert_array_equal(ready_cmd(), [0.0, 0.0, 0.0])
        self.statuses.wait_for("/ready/ca/status", CAStatus.NO_MAP, detail="waiting for the goals", current=True)
        self.ready_goals_pub.publish(goal_array())
        box0, box1 = GOALS["box0"], GOALS["box1"]
        self.ready_clear_pub.publish(ClearRegion(center=Point(box0[0], box0[1], 0.03), side=CLEAR_SIDE))
        harness.absence(0.5)  # a costmap would have come by now
        self.assertEqual(self.ready_costmaps, [], "a costmap before the square of box1")
        np.testing.assert_array_equal(ready_cmd(), [0.0, 0.0, 0.0])
        self.ready_clear_pub.publish(ClearRegion(center=Point(box1[0] + 0.01, box1[1], 0.03), side=CLEAR_SIDE))
        self.cond.wait_until(lambda: self.ready_costmaps, 60.0, "a /ready/ca/costmap once every square came")
        self.assertEqual(len(self.ready_costmaps), 1, "not one costmap once every square came")
        grid = np.array(self.ready_costmaps[0].data, np.int8).reshape(N, N)
        self.assertEqual((cell(grid, box0), cell(grid, box1)), (0, 0))  # the first costmap has both squares free
        np.testing.assert_allclose(ready_cmd(), v_user, atol=1e-12)  # free space: v_in passes
        self.statuses.wait_for("/ready/ca/status", CAStatus.OK)

    def test_9_a_paused_user_is_waited_for_and_marks_nothing_dead(self):
        def late_user(stamp, delay, then_sc=None):
            def send():
                self.user_pub.publish(array_to_twist(V_USER, stamp))
                if then_sc is not None:
                    time.sleep(then_sc)  # the behaviour: v_sc then_sc s (wall) after v_in
                    self.sc_pub.publish(array_to_twist(V_USER, stamp))

            timer = threading.Timer(delay, send)
            timer.start()
            return timer

        # v_in 0.4 s late (past timeout, within user_timeout): SC and CA answer after it, a normal mix
        stamp, sent = self.tick(FREE, user=False)
        late_user(stamp, 0.4).join()
        self.expect_normal_blend(stamp, V_USER, V_USER)
        self.assertGreater(self.arrival[("/blend/cmd_vel", stamp)] - sent, 0.4)
        # no v_in at all: zero after user_timeout, and nobody counts as dead afterwards
        stamp, sent = self.tick(FREE, user=False, sc=False)
        np.testing.assert_array_equal(self.wait("/blend/cmd_vel", stamp), [0.0, 0.0, 0.0])
        self.assertGreater(self.arrival[("/blend/cmd_vel", stamp)] - sent, BLEND["user_timeout"] * 0.9)
        self.statuses.wait_for("/blend/status", BlendStatus.USER_PAUSED, stamp=stamp)
        stamp, _ = self.tick(FREE, user=False, sc=False)  # v_in 0.1 s late, v_sc 0.1 s after it: no dead_grace
        late_user(stamp, 0.1, then_sc=0.1).join()
        self.expect_normal_blend(stamp, V_USER, V_USER)
        # a newer pose tick (the simulator moved on: a reset during its wait) ends the older one unanswered
        old, _ = self.tick(FREE, user=False, sc=False)
        harness.apart(0.1)
        stamp, _ = self.tick(FREE)
        self.expect_normal_blend(stamp, V_USER, V_USER)
        harness.absence(BLEND["user_timeout"] + 0.2)  # the old tick's user_timeout (wall) is over
        self.assertNotIn(old, self.out["/blend/cmd_vel"], "an answer for a tick the simulator has left")
        self.assertNotIn(old, self.out["/blend/weights"])


if __name__ == "__main__":
    rospy.init_node("test_ca_blend")
    rostest.rosrun("hybrid_sa", "test_ca_blend", CaBlendTest)
