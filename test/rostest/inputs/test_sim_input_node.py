#!/usr/bin/env python3
"""sim_input answers each ur/gripper_pose with exactly one user/cmd_vel stamped with that tick,
equal to eq. 3.1-3.6 for the pose; a NaN pose or one in a foreign frame gives zero and its status code,
and the node keeps going. Held, it answers nothing; started with a new goal and start stamp (~start), it
answers the tick that came meanwhile (when not older than the start) with the new goal."""

import os
import sys
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped, TwistStamped
from std_srvs.srv import SetBool

from hybrid_sa.inputs.sim_input import simulated_command
from hybrid_sa.protocol.status import SimInputStatus
from hybrid_sa.protocol.world import load_world
from hybrid_sa.ros.conversions import make_pose_stamped, twist_to_array
from hybrid_sa.srv import StartTrial

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "support"))
import harness  # noqa: E402  (test/support: the rostests' shared harness)
from statuses import StatusRecorder  # noqa: E402

GOALS = {g["id"]: g["position"] for g in load_world("sim1_central")["goals"]}
BOX1 = GOALS["box1"]


class SimInputNodeTest(unittest.TestCase):
    def setUp(self):
        self.cmds = {}
        self.cond = harness.Events()
        self.pose_pub = rospy.Publisher("/ur/gripper_pose", PoseStamped, queue_size=30)
        cmd_sub = rospy.Subscriber("/user/cmd_vel", TwistStamped, self.on_cmd)
        self.statuses = StatusRecorder(["/sim_input/status"])
        rospy.wait_for_service("/sim_input/hold", timeout=20.0)
        # both ways connected: a tick's command published before this test's subscription is up is lost
        harness.wait_connected([self.pose_pub, cmd_sub] + self.statuses.subs, 30.0, "sim_input")

    def on_cmd(self, msg):
        with self.cond:
            self.cmds.setdefault(msg.header.stamp, []).append(twist_to_array(msg))
            self.cond.notify_all()

    def tick(self, k, position, frame="base_link", answered=True):
        stamp = rospy.Time(100 + k)
        self.pose_pub.publish(make_pose_stamped(position, (1, 0, 0, 0), stamp, frame))
        if answered:
            self.cond.wait_until(lambda: stamp in self.cmds, 30.0, "the user/cmd_vel of tick %d" % k)
        else:  # an absence: an answer would have come by now (0.5 s)
            with self.cond:
                self.cond.wait_for(lambda: stamp in self.cmds, timeout=0.5)
            self.assertNotIn(stamp, self.cmds, "tick %d answered while held or before the start" % k)
        return stamp

    def test_one_command_per_tick_and_bad_poses_give_zero(self):
        positions = [np.array([0.45 + 0.01 * k, -0.02 * k, 0.2]) for k in range(10)]
        stamps = [self.tick(k, p) for k, p in enumerate(positions)]
        for stamp, p in zip(stamps, positions):
            np.testing.assert_allclose(self.cmds[stamp][0], simulated_command(p, BOX1, 2), atol=1e-12)

        bad = self.tick(20, [np.nan, 0.0, 0.2])
        np.testing.assert_array_equal(self.cmds[bad][0], np.zeros(3))
        foreign = self.tick(21, [0.5, 0.0, 0.2], frame="camera_link")
        np.testing.assert_array_equal(self.cmds[foreign][0], np.zeros(3))
        self.statuses.wait_for("/sim_input/status", SimInputStatus.BAD_POSE, stamp=bad)
        self.statuses.wait_for("/sim_input/status", SimInputStatus.POSE_REJECTED, stamp=foreign, detail="camera_link")

        hold = rospy.ServiceProxy("/sim_input/hold", SetBool)
        self.assertTrue(hold(True).success)
        p = np.array([0.6, 0.1, 0.2])
        self.tick(30, p, answered=False)
        waiting = self.tick(31, p, answered=False)
        start = rospy.ServiceProxy("/sim_input/start", StartTrial)
        self.assertFalse(start(goal="box9", error_index=-1, start=waiting).success)  # not a goal of the world
        self.assertTrue(start(goal="box0", error_index=-1, start=waiting).success)
        self.cond.wait_until(lambda: waiting in self.cmds, 30.0, "the answer of the waiting tick")
        np.testing.assert_allclose(self.cmds[waiting][0], simulated_command(p, GOALS["box0"], -1), atol=1e-12)
        self.tick(29, p, answered=False)  # older than the start: a tick of the previous trial
        later = self.tick(32, p)  # still alive, new goal
        np.testing.assert_allclose(self.cmds[later][0], simulated_command(p, GOALS["box0"], -1), atol=1e-12)
        harness.absence(0.3)  # a second command for a tick would have come by now
        self.assertTrue(all(len(v) == 1 for v in self.cmds.values()), "more than one command for a tick")


if __name__ == "__main__":
    rospy.init_node("test_sim_input_node")
    rostest.rosrun("hybrid_sa", "test_sim_input_node", SimInputNodeTest)
