#!/usr/bin/env python3
"""sim_input_node answers each ur/gripper_pose with exactly one user/cmd_vel stamped with that tick,
equal to eq. 3.1-3.6 for the pose; a NaN pose or one in a foreign frame gives zero and a warning,
and the node keeps going."""
import threading
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped, TwistStamped
from rosgraph_msgs.msg import Log
from std_srvs.srv import Empty

from hybrid_sa.ros.conversions import make_pose_stamped, twist_to_array
from hybrid_sa.sim_input import simulated_command
from hybrid_sa.world import load_world

BOX1 = next(g for g in load_world("sim1_central")["goals"] if g["id"] == "box1")["position"]


class SimInputNodeTest(unittest.TestCase):
    def setUp(self):
        self.cmds = {}
        self.logs = []
        self.cond = threading.Condition()
        self.pose_pub = rospy.Publisher("/ur/gripper_pose", PoseStamped, queue_size=30)
        rospy.Subscriber("/user/cmd_vel", TwistStamped, self.on_cmd)
        log_sub = rospy.Subscriber("/rosout", Log, lambda m: self.logs.append(m))
        rospy.wait_for_service("/sim_input/reset", timeout=20.0)
        while self.pose_pub.get_num_connections() < 1 or log_sub.get_num_connections() < 1:
            rospy.sleep(0.05)

    def on_cmd(self, msg):
        with self.cond:
            self.cmds.setdefault(msg.header.stamp, []).append(twist_to_array(msg))
            self.cond.notify_all()

    def tick(self, k, position, frame="base_link"):
        stamp = rospy.Time(100 + k)
        self.pose_pub.publish(make_pose_stamped(position, (1, 0, 0, 0), stamp, frame))
        with self.cond:
            self.cond.wait_for(lambda: stamp in self.cmds, timeout=5.0)
        self.assertIn(stamp, self.cmds, "no user/cmd_vel for tick %d" % k)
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
        rospy.sleep(0.5)
        warnings = [m.msg for m in self.logs if m.level == Log.WARN and m.name == "/sim_input"]
        self.assertTrue(any("non-finite" in w for w in warnings), warnings)
        self.assertTrue(any("camera_link" in w for w in warnings), warnings)

        rospy.ServiceProxy("/sim_input/reset", Empty)()
        p = np.array([0.6, 0.1, 0.2])
        again = self.tick(30, p)  # still alive, still right
        np.testing.assert_allclose(self.cmds[again][0], simulated_command(p, BOX1, 2), atol=1e-12)
        rospy.sleep(0.3)
        self.assertTrue(all(len(v) == 1 for v in self.cmds.values()), "more than one command for a tick")


if __name__ == "__main__":
    rospy.init_node("test_sim_input_node")
    rostest.rosrun("hybrid_sa", "test_sim_input_node", SimInputNodeTest)
