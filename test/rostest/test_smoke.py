#!/usr/bin/env python3
"""Smoke graph (smoke_graph.py): a command stamped with a tick comes out of the relay stamped with that
tick; a NaN command comes out as zero and the relay keeps running."""
import math
import threading
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseStamped, TwistStamped
from rosgraph_msgs.msg import Log

from hybrid_sa.ros.conversions import array_to_twist, twist_to_array


class SmokeRelayTest(unittest.TestCase):
    def setUp(self):
        self.outputs = {}
        self.logs = []
        self.cond = threading.Condition()
        self.cmd_pub = rospy.Publisher("/user/cmd_vel", TwistStamped, queue_size=10)
        rospy.Subscriber("/ur/cmd_vel", TwistStamped, self.on_output)
        rospy.Subscriber("/rosout_agg", Log, self.on_log)

    def on_log(self, msg):
        with self.cond:
            self.logs.append(msg)
            self.cond.notify_all()

    def on_output(self, msg):
        with self.cond:
            self.outputs[msg.header.stamp] = twist_to_array(msg)
            self.cond.notify_all()

    def send_and_wait(self, v, deadline=5.0):
        tick = rospy.wait_for_message("/ur/gripper_pose", PoseStamped, timeout=10.0)
        stamp = tick.header.stamp
        self.cmd_pub.publish(array_to_twist(v, stamp))
        with self.cond:
            self.cond.wait_for(lambda: stamp in self.outputs, timeout=deadline)
        self.assertIn(stamp, self.outputs, "no /ur/cmd_vel stamped %s within %.0f s" % (stamp, deadline))
        return self.outputs[stamp]

    def test_relay_keeps_stamp_and_value_and_rejects_nan(self):
        deadline = rospy.get_time() + 20.0
        while self.cmd_pub.get_num_connections() == 0 and rospy.get_time() < deadline:
            rospy.sleep(0.1)  # the relay starts alongside this test
        self.assertGreater(self.cmd_pub.get_num_connections(), 0, "relay never subscribed to /user/cmd_vel")
        rospy.sleep(0.5)
        out = self.send_and_wait((0.1, -0.05, 0.02))
        self.assertAlmostEqual(out[0], 0.1)
        self.assertAlmostEqual(out[1], -0.05)
        self.assertAlmostEqual(out[2], 0.02)

        out = self.send_and_wait((math.nan, 0.0, 0.0))
        self.assertEqual(list(out), [0.0, 0.0, 0.0])
        def warned():
            return any("rejected" in m.msg and m.level == Log.WARN for m in self.logs)
        with self.cond:
            self.cond.wait_for(warned, timeout=5.0)
        self.assertTrue(warned(), "no warning logged for the NaN command")

        out = self.send_and_wait((0.0, 0.2, 0.0))  # still alive
        self.assertAlmostEqual(out[1], 0.2)


if __name__ == "__main__":
    rospy.init_node("test_smoke")
    rostest.rosrun("hybrid_sa", "test_smoke", SmokeRelayTest)
