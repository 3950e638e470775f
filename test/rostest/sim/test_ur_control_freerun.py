#!/usr/bin/env python3
"""Free-run UR10 node: no tick before the wait_for topics, first frames with the gripper parked,
ticks at wall-clock rate with the latest command, a stale command stops the gripper (STALE_COMMAND), the
camera publishes during the trial at its configured rate.

Wall-clock rate: never faster than real time (ticks paced by the wall clock), slower only when the machine
cannot run the tick rate (a late tick is not caught up): the ratio sim/wall is bounded above as it is on an
idle machine and only loosely below (a simulator waiting for something, e.g. a lockstep timeout of 1 s a
tick, is at 1/60). The stale command and the camera rate are measured in sim time."""

import os
import sys
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import PoseStamped, TwistStamped
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import Image, PointCloud2
from std_msgs.msg import Empty

from hybrid_sa.protocol.params import load_defaults
from hybrid_sa.protocol.status import URControlStatus
from hybrid_sa.protocol.world import load_world
from hybrid_sa.ros.conversions import array_to_twist, pose_to_position

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "support"))
import harness  # noqa: E402  (test/support: the rostests' shared harness)
from statuses import StatusRecorder  # noqa: E402

WORLD = load_world("sim1_central")
SIM = load_defaults("ur_control")


class FreeRunTest(unittest.TestCase):
    def setUp(self):
        self.poses, self.images = [], []
        self.lock = harness.Events()  # the recorded messages' lock; waits wake on each of them
        rospy.Subscriber("/ur/gripper_pose", PoseStamped, self.on_pose)
        self.statuses = StatusRecorder(["/ur_control/status"])
        rospy.Subscriber("/camera/color/image_raw", Image, self.lock.recorder(self.images, lambda m: m.header.stamp))
        self.cmd_pub = rospy.Publisher("/ur/cmd_vel", TwistStamped, queue_size=1)
        self.ready_pub = rospy.Publisher("/test_ready", Empty, queue_size=1, latch=True)
        self.tf_buffer = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)

    def on_pose(self, msg):
        with self.lock:
            self.poses.append((time.time(), msg.header.stamp.to_sec(), pose_to_position(msg)))
            self.lock.notify_all()

    def cloud_in_world(self, cloud, points):
        # poll in wall time: sim time stands still until the first tick, so a sim-time timeout would hang
        harness.wait_until(
            lambda: self.tf_buffer.can_transform("world", cloud.header.frame_id, rospy.Time(0)),
            10.0,
            "the transform world <- %s" % cloud.header.frame_id,
        )
        tf = self.tf_buffer.lookup_transform("world", cloud.header.frame_id, rospy.Time(0)).transform
        r = Rotation.from_quat([tf.rotation.x, tf.rotation.y, tf.rotation.z, tf.rotation.w]).as_matrix()
        points = points[np.all(np.isfinite(points), axis=1)]
        return points @ r.T + [tf.translation.x, tf.translation.y, tf.translation.z]

    def wait_poses(self, n, timeout=20.0):
        self.lock.wait_until(lambda: len(self.poses) >= n, timeout, lambda: "%d ticks (%d came)" % (n, len(self.poses)))

    def test_start_gate_then_wall_clock_ticks_with_the_latest_command(self):
        cloud = rospy.wait_for_message("/camera/depth/points", PointCloud2, timeout=30.0)
        points = np.frombuffer(cloud.data, np.float32).reshape(-1, 3)
        self.assertGreater(np.isfinite(points[:, 2]).sum(), 100000)
        harness.absence(1.0)  # the start gate: no tick would come without /test_ready
        self.assertEqual(self.poses, [], "ticks before /test_ready")
        # the first frame was taken with the gripper parked: nothing seen near the gripper's start
        pos = self.cloud_in_world(cloud, points)
        near = np.linalg.norm(pos[:, :2] - WORLD["robot"]["gripper_start"][:2], axis=1) < 0.05
        self.assertFalse(np.any(near & (pos[:, 2] > 0.03) & (pos[:, 2] < 0.5)), "gripper seen at its start")

        self.ready_pub.publish(Empty())
        self.wait_poses(30)
        np.testing.assert_allclose(self.poses[0][2], WORLD["robot"]["gripper_start"], atol=2e-3)
        wall = self.poses[-1][0] - self.poses[0][0]
        sim = self.poses[-1][1] - self.poses[0][1]
        print(
            "free-run: %.3f s sim in %.3f s wall (ratio %.2f, load %.1f)" % (sim, wall, sim / wall, os.getloadavg()[0])
        )
        self.assertLess(sim / wall, 1.3, "free-run faster than real time")  # paced by the wall clock
        self.assertGreater(sim / wall, 0.1, "free-run ticks waiting for something")  # (1/60 for lockstep's wait)

        # a fresh command moves the gripper at its speed in sim time; once stale, the gripper stops
        _, t0, start = self.poses[-1]
        deadline = time.time() + 60.0
        while self.poses[-1][1] < t0 + 0.5 and time.time() < deadline:  # 0.5 s of sim time (a command every 20 ms)
            last_stamp = rospy.Time.now()
            self.cmd_pub.publish(array_to_twist((0.0, 0.1, 0.0), last_stamp))
            time.sleep(0.02)
        _, t1, end = self.poses[-1]
        self.assertGreater(t1 - t0, 0.5, "sim time stalled at %.3f" % t1)
        self.assertAlmostEqual((end[1] - start[1]) / (t1 - t0), 0.1, delta=0.025)

        def sim_after(t):  # the first tick at or after sim time t
            return self.lock.wait_until(
                lambda: next(((s, x) for _, s, x in self.poses if s >= t), None), 60.0, "a tick at %.3f s sim" % t
            )

        sim_stop, a = sim_after(last_stamp.to_sec() + 0.6)  # > stale_command (sim)
        _, b = sim_after(sim_stop + 0.5)
        self.assertLess(np.linalg.norm(b - a), 2e-3)
        # it stopped within stale_command + one tick of the last command (at 0.1 m/s, plus the arm's lag)
        with self.lock:
            at_last = next(x for _, stamp, x in self.poses if stamp >= last_stamp.to_sec())
        limit = 0.1 * (SIM["stale_command"] + 1.0 / SIM["tick_rate"])
        stop_distance = np.linalg.norm(self.poses[-1][2] - at_last)
        print(
            "free-run stop distance after the last command: %.1f mm (limit %.1f mm + 5 mm)"
            % (stop_distance * 1e3, limit * 1e3)
        )
        self.assertLess(stop_distance, limit + 0.005)
        stale = self.statuses.wait_for("/ur_control/status", URControlStatus.STALE_COMMAND)
        self.assertGreater(stale.header.stamp, last_stamp, "STALE_COMMAND before the last command")
        # the camera renders during the trial (2 Hz sim time), besides the start frame
        first_tick = self.poses[0][1]
        self.lock.wait_until(
            lambda: sum(s.to_sec() > first_tick for s in self.images) >= 2, 30.0, "two camera frames during the trial"
        )


if __name__ == "__main__":
    rospy.init_node("test_ur_control_freerun")
    rostest.rosrun("hybrid_sa", "test_ur_control_freerun", FreeRunTest)
