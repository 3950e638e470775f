#!/usr/bin/env python3
"""MYO control through the real graph: the shipped recording (config/recordings/myo_demo.csv, see its
header) replayed by imu_replay drives myo_control; user/cmd_vel follows the commanded
directions (in lockstep one per tick, stamped with it), a fist gives one user/pick, a stale IMU
stops, and, with ~simulator, the simulated gripper moves in each commanded direction. Then bad IMU input never moves, and a double
tap restarts control with the orientation of that moment as the neutral pose; another IMU (a frame
outside imu_frames) is ignored. Each refusal and the stale IMU by myo_control's status code."""

import os
import sys
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped, TwistStamped
from sensor_msgs.msg import Imu
from std_msgs.msg import Empty, String

from hybrid_sa.inputs.myo_control import quaternion_from_euler
from hybrid_sa.protocol.params import load_defaults
from hybrid_sa.protocol.status import MyoStatus
from hybrid_sa.ros.conversions import pose_to_position, twist_to_array

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "support"))
import harness  # noqa: E402  (test/support: the rostests' shared harness)
from statuses import StatusRecorder  # noqa: E402

V = load_defaults("myo_control")["speed"]
# (start, end) s after the recording's first sample -> v_in; margins of 0.15 s after each change
# for delivery, the header of config/recordings/myo_demo.csv for the values.
WINDOWS = [
    ((0.15, 0.95), (0, 0, 0)),
    ((1.15, 1.95), (0, V, 0)),
    ((2.15, 2.95), (V, 0, 0)),
    ((3.15, 3.95), (0, 0, V)),
    ((4.15, 4.95), (0, 0, 0)),
    ((5.15, 6.4), (0, -V, 0)),
    ((6.65, 6.95), (0, 0, 0)),
    ((7.15, 7.95), (-V, 0, -V)),
    ((8.15, 8.9), (0, 0, 0)),
]


class MyoReplayTest(unittest.TestCase):
    def setUp(self):
        self.lock = harness.Events()  # the recorded messages' lock; waits wake on each of them
        self.cmds, self.poses, self.picks, self.imu_stamps = [], [], [], []
        rospy.Subscriber("/user/cmd_vel", TwistStamped, self.add, callback_args=self.cmds, queue_size=500)
        rospy.Subscriber("/ur/gripper_pose", PoseStamped, self.add, callback_args=self.poses, queue_size=500)
        rospy.Subscriber("/user/pick", Empty, lambda m: self.add(rospy.Time.now().to_sec(), self.picks))
        rospy.Subscriber("/myo/imu", Imu, lambda m: self.add(m.header.stamp.to_sec(), self.imu_stamps), queue_size=500)
        self.statuses = StatusRecorder(["/myo_control/status"])
        self.imu_pub = rospy.Publisher("/myo/imu", Imu, queue_size=10)
        self.gesture_pub = rospy.Publisher("/myo/gesture", String, queue_size=10)

    def add(self, msg, store):
        with self.lock:
            store.append(msg)
            self.lock.notify_all()

    def wait_sim_until(self, t, wall_timeout):
        harness.wait_sim_time(t, wall_timeout)

    def commands(self, t0, start, end):
        with self.lock:
            rows = [(m.header.stamp.to_sec() - t0, twist_to_array(m)) for m in self.cmds]
        return [v for t, v in rows if start <= t <= end]

    def position_at(self, t):
        with self.lock:
            rows = [(m.header.stamp.to_sec(), pose_to_position(m)) for m in self.poses]
        return min(rows, key=lambda r: abs(r[0] - t))[1]

    def imu(self, q, covariance=0.0, frame_id=load_defaults("imu_replay")["frame_id"]):
        msg = Imu()
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = frame_id
        msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w = q
        msg.orientation_covariance[0] = covariance
        self.imu_pub.publish(msg)

    def test_replayed_session_then_bad_input_then_restart(self):
        rospy.wait_for_message("/myo/imu", Imu, timeout=60.0)
        with self.lock:
            t0 = self.imu_stamps[0]
        self.wait_sim_until(t0 + 9.2, wall_timeout=180.0)

        for (start, end), expected in WINDOWS:
            got = self.commands(t0, start, end)
            self.assertGreater(len(got), 0.8 * 60 * (end - start), "too few commands in %.2f-%.2f s" % (start, end))
            for v in got:
                np.testing.assert_allclose(v, expected, atol=1e-9, err_msg="v_in in %.2f-%.2f s" % (start, end))
            if rospy.get_param("~simulator", False) and any(expected):
                moved = self.position_at(t0 + end) - self.position_at(t0 + start)
                direction = np.asarray(expected) / np.linalg.norm(expected)
                along = moved @ direction
                self.assertGreater(
                    along,
                    0.5 * np.linalg.norm(expected) * (end - start),
                    "gripper moved %s in %.2f-%.2f s, commanded %s" % (moved, start, end, expected),
                )
                self.assertLess(np.linalg.norm(moved - along * direction), 0.3 * along, "off direction")

        # In lockstep one command per tick, stamped with it; exactly one pick, at the fist (4.0 s).
        if rospy.get_param("/lockstep"):
            with self.lock:
                tick_stamps = {m.header.stamp for m in self.poses}
                cmd_stamps = [m.header.stamp for m in self.cmds]
            self.assertEqual(len(cmd_stamps), len(set(cmd_stamps)))
            # Over the ticks this test saw: its subscriptions may connect after the node's, or the
            # last tick's pose may still be in flight.
            seen = {s for s in cmd_stamps if min(tick_stamps) <= s <= max(tick_stamps)}
            self.assertGreater(len(seen), 0.9 * len(cmd_stamps))
            self.assertTrue(seen <= tick_stamps, "user/cmd_vel stamped off the ticks")
        self.assertEqual(len(self.picks), 1, self.picks)
        self.assertAlmostEqual(self.picks[0] - t0, 4.0, delta=0.3)
        self.statuses.wait_for("/myo_control/status", MyoStatus.STALE_IMU)

        # Control is off (double tap at 8 s): orientations do nothing. A bad quaternion and a
        # "no orientation" message are refused, each with its code.
        now = rospy.get_time()
        self.imu((0.0, 0.0, 0.0, 0.0))
        self.imu((0.0, 0.0, 0.0, 1.0), covariance=-1.0)
        for _ in range(10):
            self.imu(quaternion_from_euler(0.0, -0.6, 0.0))
            rospy.sleep(0.05)
        for v in self.commands(0.0, now, rospy.get_time()):
            np.testing.assert_allclose(v, 0.0)
        self.statuses.wait_for("/myo_control/status", MyoStatus.BAD_QUATERNION)
        self.statuses.wait_for("/myo_control/status", MyoStatus.NO_ORIENTATION)

        # Double tap with the arm raised: that is the new neutral pose; lowering it from there is -x.
        # (IMU orientations and gestures are paced in sim time: the user's input, not waits)
        self.gesture_pub.publish(String(data="REST"))
        rospy.sleep(0.1)
        self.gesture_pub.publish(String(data="DOUBLE_TAP"))
        rospy.sleep(0.1)
        raised = rospy.get_time()
        for _ in range(12):
            self.imu(quaternion_from_euler(0.0, -0.6, 0.0))
            rospy.sleep(0.05)
        lowered = rospy.get_time()
        for _ in range(12):
            self.imu(quaternion_from_euler(0.0, -0.6 + 0.5, 0.0))
            rospy.sleep(0.05)
        for v in self.commands(0.0, raised, lowered - 0.05):
            np.testing.assert_allclose(v, 0.0)
        late = self.commands(0.0, lowered + 0.2, rospy.get_time())
        self.assertGreater(len(late), 5)
        for v in late:
            np.testing.assert_allclose(v, (-V, 0.0, 0.0))

        # Another IMU: an orientation in frame imu_link that would command +x is ignored: v_in stays that
        # of the armband's last orientation (-x), then zero once that is stale; its status names the frame.
        foreign = rospy.get_time()
        for _ in range(12):
            self.imu(quaternion_from_euler(0.0, -0.6 - 0.5, 0.0), frame_id="imu_link")
            rospy.sleep(0.05)
        seen = self.commands(0.0, foreign, rospy.get_time())
        self.assertGreater(len(seen), 5)
        for v in seen:
            self.assertTrue(np.allclose(v, (-V, 0.0, 0.0)) or np.allclose(v, 0.0), "v_in %s from another IMU" % v)
        self.statuses.wait_for("/myo_control/status", MyoStatus.IMU_FRAME_REJECTED, detail="frame 'imu_link'")


if __name__ == "__main__":
    rospy.init_node("test_myo")
    rostest.rosrun("hybrid_sa", "test_myo", MyoReplayTest)
