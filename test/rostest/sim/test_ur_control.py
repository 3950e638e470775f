#!/usr/bin/env python3
"""The simulated UR10 node with this test as its lockstep command source: ticks, lockstep waiting,
velocity tracking with the gripper pointing down, workspace clipping, NaN rejection, the camera,
contacts, reset (also while a tick waits for its command), determinism, a pick that really lifts the cube
and ur/tick_timing; each zero and refusal by its status code on /ur_control/status."""

import math
import os
import sys
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import Pose, PoseStamped, TwistStamped
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import CameraInfo, Image, JointState, PointCloud2
from std_srvs.srv import Trigger

from hybrid_sa.msg import Contact, PickRequest, PickResult, TickTiming
from hybrid_sa.protocol.status import URControlStatus
from hybrid_sa.protocol.world import goal_target, load_world
from hybrid_sa.ros.conversions import array_to_twist, pose_to_position, quaternion_to_array
from hybrid_sa.sim.robot import DOWN
from hybrid_sa.srv import ResetWorld

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "support"))
import harness  # noqa: E402  (test/support: the rostests' shared harness)
from statuses import StatusRecorder  # noqa: E402

WORLD = load_world("sim1_central")
TICK = 1.0 / 60.0


class Driver:
    """Answers every ur/gripper_pose tick with ur/cmd_vel stamped t = the current velocity; records poses."""

    def __init__(self):
        self.v = np.zeros(3)
        self.paused = False
        self.held = None  # the stamp of the first tick left unanswered by hold()
        self.plan = None  # (first stamp, velocities by tick index from it)
        self.frame = "base_link"
        self.poses = []  # (stamp, position, quaternion)
        self.arrived = {}  # stamp -> time.monotonic() when its pose came
        self.cond = harness.Events()
        self.pub = rospy.Publisher("/ur/cmd_vel", TwistStamped, queue_size=10, tcp_nodelay=True)
        rospy.Subscriber("/ur/gripper_pose", PoseStamped, self.on_pose, queue_size=10, tcp_nodelay=True)

    def on_pose(self, msg):
        with self.cond:
            self.poses.append((msg.header.stamp, pose_to_position(msg), quaternion_to_array(msg.pose.orientation)))
            self.arrived.setdefault(msg.header.stamp, time.monotonic())
            if self.paused and self.held is None:
                self.held = msg.header.stamp
            self.cond.notify_all()
            if self.paused or rospy.is_shutdown():
                return
            v = self.planned(msg.header.stamp)
        self.pub.publish(array_to_twist(v, msg.header.stamp, self.frame))

    def planned(self, stamp):
        if self.plan is None:
            return self.v
        index = int(round((stamp - self.plan[0]).to_sec() / TICK))
        return self.plan[1][index] if 0 <= index < len(self.plan[1]) else np.zeros(3)

    def follow(self, first, plan, timeout=30.0):
        """Commands plan[k] at the tick stamped first + k ticks (also answering that tick if it came
        while paused); returns the poses of the ticks first .. first + len(plan)."""
        with self.cond:
            self.plan, self.paused = (first, plan), False
            waiting = [s for s, _, _ in self.poses if s >= first]
            for stamp in waiting:
                self.pub.publish(array_to_twist(self.planned(stamp), stamp))
            try:
                self.cond.wait_until(
                    lambda: sum(s >= first for s, _, _ in self.poses) > len(plan),
                    timeout,
                    "the %d planned ticks" % len(plan),
                )
            finally:
                self.plan = None
            poses = [pose for pose in self.poses if pose[0] >= first][: len(plan) + 1]
        return poses

    def run(self, v, ticks, timeout=30.0):
        """Commands v for `ticks` ticks; returns the poses of those ticks and the one after them."""
        with self.cond:
            self.v = np.asarray(v, dtype=float)
            start = len(self.poses)
            try:
                self.cond.wait_until(
                    lambda: len(self.poses) >= start + ticks + 1,
                    timeout,
                    lambda: "%d ticks (%d came)" % (ticks, len(self.poses) - start),
                )
            finally:
                self.v = np.zeros(3)
            return self.poses[start : start + ticks + 1]

    def hold(self, timeout=30.0):
        """Stops answering; returns the stamp of the first tick left unanswered, once its pose has come
        (the node then waits for its command)."""
        with self.cond:
            self.paused, self.held = True, None
            self.cond.wait_until(lambda: self.held is not None, timeout, "a tick to leave unanswered")
            return self.held

    def wait_ticks_after(self, stamp, timeout=30.0):
        """Waits for the pose of a tick after stamp."""
        self.cond.wait_until(lambda: self.poses[-1][0] > stamp, timeout, "a tick after %.4f" % stamp.to_sec())

    def last(self):
        with self.cond:
            return self.poses[-1]


def tilt_deg(quaternion):
    """Angle between the gripper's orientation and pointing down."""
    return math.degrees((Rotation.from_quat(quaternion) * Rotation.from_matrix(DOWN).inv()).magnitude())


class URControlTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.contacts = []
        cls.picks = []
        cls.statuses = StatusRecorder(["/ur_control/status"])
        cls.driver = Driver()
        rospy.Subscriber("/ur/contacts", Contact, cls.driver.cond.recorder(cls.contacts))
        rospy.Subscriber("/ur/pick_result", PickResult, cls.driver.cond.recorder(cls.picks))
        cls.pick_pub = rospy.Publisher("/sc/pick", PickRequest, queue_size=1)
        rospy.wait_for_service("/ur_control/reset", timeout=60.0)
        cls.reset = rospy.ServiceProxy("/ur_control/reset", ResetWorld)
        harness.wait_connected(cls.statuses.subs, 60.0, "the status topic connected")
        cls.driver.run(np.zeros(3), 5, timeout=60.0)

    def setUp(self):
        self.driver.paused = False
        self.assertTrue(self.reset("sim1_central").success)
        del self.contacts[:], self.picks[:]  # each test checks only what it caused
        self.statuses.clear()

    def wait_status(self, code, **kw):
        return self.statuses.wait_for("/ur_control/status", code, **kw)

    def test_1_ticks_are_stamped_and_lockstep_waits(self):
        joints = rospy.wait_for_message("/joint_states", JointState, timeout=30.0)
        self.assertEqual(
            joints.name[:6],
            [
                "shoulder_pan_joint",
                "shoulder_lift_joint",
                "elbow_joint",
                "wrist_1_joint",
                "wrist_2_joint",
                "wrist_3_joint",
            ],
        )
        self.assertTrue(np.all(np.isfinite(joints.position)))
        poses = self.driver.run(np.zeros(3), 30)
        stamps = np.array([s.to_sec() for s, _, _ in poses])
        np.testing.assert_allclose(np.diff(stamps), TICK, atol=1e-6)
        held = self.driver.hold()  # the node waits for the command of this tick
        self.driver.wait_ticks_after(held)  # past lockstep_timeout: zero command, next tick
        with self.driver.cond:  # no tick within 0.5 s of it (lockstep_timeout 1.0 s),
            after = min(s for s, _, _ in self.driver.poses if s > held)  # measured between the two poses' arrivals
            waited = self.driver.arrived[after] - self.driver.arrived[held]
        self.assertGreater(waited, 0.5, "the node ticked without the command (%.3f s after the held tick)" % waited)
        self.wait_status(URControlStatus.COMMAND_TIMEOUT, stamp=held)
        self.driver.paused = False
        self.driver.run(np.zeros(3), 5)

    def test_2_velocity_is_tracked_pointing_down(self):
        for axis in range(3):
            v = np.zeros(3)
            v[axis] = 0.1
            poses = self.driver.run(v, 60)  # 1 s of sim time
            moved = poses[-1][1] - poses[0][1]
            self.assertAlmostEqual(moved[axis], 0.10, delta=0.005, msg="axis %d moved %s" % (axis, moved))
            self.assertLess(np.linalg.norm(np.delete(moved, axis)), 0.003)
            self.assertLess(max(tilt_deg(q) for _, _, q in poses), 2.0)
            self.driver.run(np.zeros(3), 10)

    def test_3_workspace_clips_the_command(self):
        floor = WORLD["robot"]["workspace"]["min"][2]
        poses = self.driver.run((0.0, 0.0, -0.3), 60)
        z = poses[-1][1][2]
        self.assertGreater(z, floor - 0.003)
        self.assertLess(z, floor + 0.01, "the gripper should have gone down to the workspace floor")

    def test_4_nan_command_is_rejected_and_the_node_keeps_running(self):
        poses = self.driver.run((math.nan, 0.0, 0.0), 30)
        self.assertLess(np.linalg.norm(poses[-1][1] - poses[0][1]), 1e-3)
        self.wait_status(URControlStatus.COMMAND_REJECTED, stamp=poses[0][0], detail="non-finite")
        # a good tick between: the same code again is a change. The first zero may answer a tick before
        # run() counts its own (the pose that came between the two runs): OK at any tick after the rejected.
        self.driver.run(np.zeros(3), 2)
        self.wait_status(URControlStatus.OK, after=poses[-1][0])
        poses = self.driver.run((0.0, 5.0, 0.0), 10)  # absurd speed: zero as well
        self.assertLess(np.linalg.norm(poses[-1][1] - poses[0][1]), 1e-3)
        self.wait_status(URControlStatus.COMMAND_REJECTED, stamp=poses[0][0], detail="above the limit")
        self.driver.run(np.zeros(3), 2)
        self.driver.frame = "tool0"  # a command in another frame: zero too
        rejected = self.driver.run((0.0, 0.1, 0.0), 10)
        self.driver.frame = "base_link"
        self.assertLess(np.linalg.norm(rejected[-1][1] - rejected[0][1]), 1e-3)
        self.wait_status(URControlStatus.COMMAND_REJECTED, stamp=rejected[0][0], detail="frame 'tool0'")
        poses = self.driver.run((0.0, 0.1, 0.0), 30)
        self.assertGreater(poses[-1][1][1] - poses[0][1][1], 0.04)
        self.wait_status(URControlStatus.OK, after=rejected[0][0])  # (as above: from the first good tick on)

    def test_5_camera_sees_the_table_and_the_cube_tops(self):
        image = rospy.wait_for_message("/camera/color/image_raw", Image, timeout=30.0)
        depth_msg = rospy.wait_for_message("/camera/depth/image_raw", Image, timeout=30.0)
        info = rospy.wait_for_message("/camera/color/camera_info", CameraInfo, timeout=30.0)
        cloud = rospy.wait_for_message("/camera/depth/points", PointCloud2, timeout=30.0)
        self.assertEqual((image.encoding, image.width, image.height), ("rgb8", 640, 480))
        rgb = np.frombuffer(image.data, np.uint8).reshape(480, 640, 3)
        self.assertGreater(rgb.std(), 10.0)
        depth = np.frombuffer(depth_msg.data, np.float32).reshape(480, 640)
        finite = depth[np.isfinite(depth)]
        self.assertGreater(finite.size, 0.9 * depth.size)
        self.assertTrue(np.all((finite >= WORLD["camera"]["near"]) & (finite <= WORLD["camera"]["far"])))
        self.assertEqual(info.K[0], info.K[4])
        self.assertEqual(cloud.header.frame_id, "camera_color_optical_frame")
        points = np.frombuffer(cloud.data, np.float32).reshape(-1, 3)
        points = points[np.all(np.isfinite(points), axis=1)]
        self.assertGreater(len(points), 100000)
        buf = tf2_ros.Buffer()
        tf2_ros.TransformListener(buf)
        tf = buf.lookup_transform("world", cloud.header.frame_id, rospy.Time(0), rospy.Duration(5.0)).transform
        r = Rotation.from_quat([tf.rotation.x, tf.rotation.y, tf.rotation.z, tf.rotation.w]).as_matrix()
        world = points @ r.T + [tf.translation.x, tf.translation.y, tf.translation.z]

        # every frame of the package is on tf; the gripper frame is where ur/gripper_pose says
        for frame in (
            "base_link",
            "shoulder_link",
            "upper_arm_link",
            "forearm_link",
            "wrist_1_link",
            "wrist_2_link",
            "wrist_3_link",
            "tool0",
            "gripper",
            "camera_link",
        ):
            buf.lookup_transform("world", frame, rospy.Time(0), rospy.Duration(5.0))
        stamp, position, _ = self.driver.last()
        grip = buf.lookup_transform("base_link", "gripper", stamp, rospy.Duration(5.0)).transform.translation
        np.testing.assert_allclose([grip.x, grip.y, grip.z], position, atol=1e-6)

        def heights(center, half):
            inside = np.all(np.abs(world[:, :2] - center) < half, axis=1)
            self.assertGreater(inside.sum(), 20)
            return world[inside, 2]

        self.assertAlmostEqual(np.median(heights([0.55, 0.45], 0.05)), 0.0, delta=0.01)
        for goal in WORLD["goals"]:
            top = goal["position"][2] + goal["size"] / 2.0
            self.assertAlmostEqual(np.median(heights(goal["position"][:2], goal["size"] / 4.0)), top, delta=0.01)
        # a frame on request, stamped with the current tick
        render = rospy.ServiceProxy("/ur_control/render", Trigger)
        self.assertTrue(render().success)
        deadline = time.time() + 30.0
        while time.time() < deadline:
            fresh = rospy.wait_for_message("/camera/color/image_raw", Image, timeout=30.0)
            if fresh.header.stamp > image.header.stamp:
                break
            time.sleep(0.1)
        self.assertGreater(fresh.header.stamp, image.header.stamp)

    def test_6_driving_into_the_obstacle_is_reported(self):
        del self.contacts[:]
        self.driver.run((0.15, 0.0, 0.0), 150)
        self.driver.cond.wait_until(
            lambda: "prism0" in {c.body_b for c in self.contacts},
            30.0,
            lambda: "a contact with prism0 (contacts: %s)" % {c.body_b for c in self.contacts},
        )

    def test_7_reset_restores_the_start_and_switches_worlds(self):
        self.driver.run((0.0, -0.2, 0.0), 30)
        self.assertTrue(self.reset("").success)
        poses = self.driver.run(np.zeros(3), 3)
        np.testing.assert_allclose(poses[0][1], WORLD["robot"]["gripper_start"], atol=1e-3)
        bad = self.reset("no_such_world")
        self.assertFalse(bad.success)
        self.assertIn("no_such_world", bad.message)
        self.assertTrue(self.reset("sim3").success)  # the wall of sim3 is now in the way
        del self.contacts[:]
        self.driver.run((0.15, 0.06, 0.0), 150)
        self.driver.cond.wait_until(
            lambda: {c.body_b for c in self.contacts} & {"wall_left", "wall_right"},
            30.0,
            lambda: "a contact with a wall (contacts: %s)" % {c.body_b for c in self.contacts},
        )

    def test_8_same_commands_same_trajectory(self):
        plan = [
            np.array(v, float) for v in ((0.1, 0.05, 0.0), (0.0, -0.1, 0.02), (0.15, 0.0, -0.05)) for _ in range(40)
        ]

        def trajectory():
            self.driver.paused = True  # no tick is answered until the plan's first tick is known
            reply = self.reset("")
            self.assertTrue(reply.success)
            return np.array([p for _, p, _ in self.driver.follow(reply.resume, plan)])

        a, b = trajectory(), trajectory()
        self.assertEqual(a.shape, (len(plan) + 1, 3))
        np.testing.assert_array_equal(a, b)
        np.testing.assert_allclose(a[0], WORLD["robot"]["gripper_start"], atol=1e-6)

    def test_9_pick_lifts_the_cube(self):
        goal = WORLD["goals"][1]
        request = PickRequest(goal_id=goal["id"], target=Pose())
        request.target.position.x, request.target.position.y, request.target.position.z = goal_target(goal, 0.05)
        request.target.orientation.w = 1.0
        del self.picks[:]
        self.pick_pub.publish(request)
        deadline = time.time() + 40.0
        while not self.picks and time.time() < deadline:
            self.driver.run(np.zeros(3), 30)
        self.assertTrue(self.picks, "no ur/pick_result")
        self.assertTrue(self.picks[0].success, self.picks[0].message)
        z = self.driver.last()[1][2]
        self.assertGreater(z, goal["position"][2] + 0.08)
        del self.picks[:]
        request.goal_id = "box9"
        self.pick_pub.publish(request)
        self.driver.run(np.zeros(3), 10)
        self.driver.cond.wait_until(lambda: self.picks, 30.0, "the ur/pick_result of the unknown goal")
        self.assertTrue(self.picks and not self.picks[0].success and "unknown goal" in self.picks[0].message)
        self.wait_status(URControlStatus.PICK_REFUSED, detail="'box9'")

    def test_10_reset_is_served_while_a_tick_waits_for_its_command(self):
        start = time.monotonic()
        self.assertTrue(self.reset("").success)  # between ticks: the time the reset itself takes
        between = time.monotonic() - start
        self.driver.run((0.0, 0.1, 0.0), 20)
        waiting = self.driver.hold()  # a held user: the node waits for this tick's command
        #                                           (lockstep_timeout 1.0 s)
        start = time.monotonic()
        reply = self.reset("")
        took = time.monotonic() - start
        self.assertTrue(reply.success, reply.message)
        self.assertLess(
            took,
            between + 0.5,
            "~reset waited for the lockstep timeout (%.2f s, %.2f s between ticks)" % (took, between),
        )
        resume = reply.resume
        self.assertEqual(resume, waiting + rospy.Duration.from_sec(TICK))  # the waiting tick is abandoned
        poses = self.driver.follow(resume, [np.zeros(3)] * 3)
        self.assertEqual(poses[0][0], resume)
        np.testing.assert_allclose(poses[0][1], WORLD["robot"]["gripper_start"], atol=1e-6)
        self.assertIsNone(
            self.statuses.matching("/ur_control/status", URControlStatus.COMMAND_TIMEOUT, stamp=waiting),
            "the abandoned tick timed out",
        )

    def test_11_tick_timing_reports_each_answered_tick(self):
        timings = {}
        sub = rospy.Subscriber("/ur/tick_timing", TickTiming, lambda m: timings.setdefault(m.header.stamp, m))
        try:
            harness.wait_connected([sub], 30.0, "ur/tick_timing")
            poses = self.driver.run(np.zeros(3), 30)
            unanswered = self.driver.hold()  # one tick without a command: it times out (1 s)
            self.driver.wait_ticks_after(unanswered)
            self.driver.paused = False
            after = self.driver.run(np.zeros(3), 3)
            # the timings of the ticks up to these (the node reports them in tick order)
            harness.wait_until(
                lambda: all(s in timings for s, _, _ in poses[:-1]) and after[1][0] in timings, 30.0, quiet=True
            )
        finally:
            sub.unregister()
        answered = [s for s, _, _ in poses[:-1]]  # the last pose's command may still be on its way
        self.assertTrue(
            all(s in timings for s in answered),
            "ticks without a timing: %s" % [s.to_sec() for s in answered if s not in timings],
        )
        latencies = [timings[s].command_latency for s in answered]
        self.assertTrue(all(0.0 < latency < 0.5 for latency in latencies), latencies)
        self.assertNotIn(unanswered, timings, "a timed-out tick has no command, so no timing")


if __name__ == "__main__":
    rospy.init_node("test_ur_control")
    rostest.rosrun("hybrid_sa", "test_ur_control", URControlTest)
