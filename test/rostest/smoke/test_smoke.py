#!/usr/bin/env python3
"""Smoke graph (smoke_graph.py): a command stamped with a tick comes out of the relay stamped with that
tick; a NaN command comes out as zero and the relay keeps running."""

import math
import os
import sys
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseStamped, TwistStamped
from rosgraph_msgs.msg import Log

from hybrid_sa.ros.conversions import array_to_twist, twist_to_array

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "support"))
import harness  # noqa: E402  (test/support: the rostests' shared harness)


class SmokeRelayTest(unittest.TestCase):
    def setUp(self):
        self.outputs = {}
        self.cond = harness.Events()
        self.cmd_pub = rospy.Publisher("/user/cmd_vel", TwistStamped, queue_size=10)
        self.out_sub = rospy.Subscriber("/ur/cmd_vel", TwistStamped, self.on_output)
        self.rosout = harness.Rosout(self.cond)
        self.logs = self.rosout.lines

    def on_output(self, msg):
        with self.cond:
            self.outputs[msg.header.stamp] = twist_to_array(msg)
            self.cond.notify_all()

    def send_and_wait(self, v, deadline=30.0):
        tick = rospy.wait_for_message("/ur/gripper_pose", PoseStamped, timeout=30.0)
        stamp = tick.header.stamp
        self.cmd_pub.publish(array_to_twist(v, stamp))
        self.cond.wait_until(lambda: stamp in self.outputs, deadline, "/ur/cmd_vel stamped %s" % stamp)
        return self.outputs[stamp]

    def test_relay_keeps_stamp_and_value_and_rejects_nan(self):
        harness.wait_connected([self.cmd_pub], 60.0, "the relay subscribed to /user/cmd_vel")  # it starts alongside
        harness.wait_connected([self.out_sub], 60.0, "this test subscribed to the relay's /ur/cmd_vel")
        self.rosout.wait_connected(["/smoke_relay"])
        out = self.send_and_wait((0.1, -0.05, 0.02))
        self.assertAlmostEqual(out[0], 0.1)
        self.assertAlmostEqual(out[1], -0.05)
        self.assertAlmostEqual(out[2], 0.02)

        out = self.send_and_wait((math.nan, 0.0, 0.0))
        self.assertEqual(list(out), [0.0, 0.0, 0.0])
        self.rosout.wait("rejected", level=Log.WARN)  # the warning of the NaN command

        out = self.send_and_wait((0.0, 0.2, 0.0))  # still alive
        self.assertAlmostEqual(out[1], 0.2)


if __name__ == "__main__":
    rospy.init_node("test_smoke")
    rostest.rosrun("hybrid_sa", "test_smoke", SmokeRelayTest)
