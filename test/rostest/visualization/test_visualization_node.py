#!/usr/bin/env python3
"""rviz shows the nodes' status codes: the visualization node draws each code that is not OK as text above
the gripper (namespace `status` of viz/markers), keeps one that ended for 2 s, marked, and deletes the text
once every node is OK again."""

import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from visualization_msgs.msg import Marker, MarkerArray

from hybrid_sa.msg import NodeStatus
from hybrid_sa.protocol.status import BlendStatus, CAStatus
from hybrid_sa.ros.conversions import make_pose_stamped

GRIPPER = (0.5, 0.1, 0.2)


class VisualizationStatusTest(unittest.TestCase):
    def setUp(self):
        self.cond = threading.Condition()
        self.markers = []
        rospy.Subscriber("/viz/markers", MarkerArray, self.on_markers, queue_size=50)
        self.pose_pub = rospy.Publisher("/ur/gripper_pose", PoseStamped, queue_size=10)
        self.status_pubs = {
            node: rospy.Publisher("/%s/status" % node, NodeStatus, queue_size=10, latch=True)
            for node in ("ca", "blend")
        }
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline and (
            self.pose_pub.get_num_connections() == 0
            or any(p.get_num_connections() == 0 for p in self.status_pubs.values())
        ):
            time.sleep(0.05)
        self.t = 10.0

    def on_markers(self, msg):
        with self.cond:
            self.markers.append(msg)
            self.cond.notify_all()

    def status(self, node, code, t):
        msg = NodeStatus(node=node, code=int(code), name=code.name, detail="")
        msg.header.stamp = rospy.Time.from_sec(t)
        self.status_pubs[node].publish(msg)
        time.sleep(0.2)  # on another connection than the poses

    def status_marker(self, t):
        """The status marker drawn with the pose tick at t."""
        stamp = rospy.Time.from_sec(t)
        with self.cond:
            n = len(self.markers)
        self.pose_pub.publish(make_pose_stamped(GRIPPER, (1, 0, 0, 0), stamp, "base_link"))
        with self.cond:
            self.cond.wait_for(
                lambda: any(m.markers and m.markers[0].header.stamp == stamp for m in self.markers[n:]), timeout=5.0
            )
            drawn = [m for m in self.markers[n:] if m.markers and m.markers[0].header.stamp == stamp]
        self.assertTrue(drawn, "no viz/markers for the pose at %.2f" % t)
        found = [m for m in drawn[0].markers if m.ns == "status"]
        self.assertEqual(len(found), 1)
        return found[0]

    def test_codes_not_ok_are_drawn_above_the_gripper(self):
        self.status("ca", CAStatus.OK, 10.0)
        self.status("blend", BlendStatus.OK, 10.0)
        self.assertEqual(self.status_marker(10.0).action, Marker.DELETE)
        self.status("ca", CAStatus.NO_SAFE_TRAJECTORY, 10.5)
        self.status("blend", BlendStatus.INPUT_LATE, 10.5)
        marker = self.status_marker(11.0)
        self.assertEqual(marker.action, Marker.ADD)
        self.assertEqual(marker.type, Marker.TEXT_VIEW_FACING)
        self.assertEqual(marker.text, "ca: NO_SAFE_TRAJECTORY\nblend: INPUT_LATE")
        self.assertGreater(marker.pose.position.z, GRIPPER[2])
        self.assertAlmostEqual(marker.pose.position.x, GRIPPER[0])
        self.status("ca", CAStatus.OK, 11.5)
        self.assertEqual(self.status_marker(12.0).text, "ca: NO_SAFE_TRAJECTORY (ended)\nblend: INPUT_LATE")
        self.status("blend", BlendStatus.OK, 12.5)
        self.assertEqual(self.status_marker(14.0).text, "blend: INPUT_LATE (ended)")
        self.assertEqual(self.status_marker(15.0).action, Marker.DELETE)  # every node OK for 2 s and more


if __name__ == "__main__":
    rospy.init_node("test_visualization_node")
    rostest.rosrun("hybrid_sa", "test_visualization_node", VisualizationStatusTest)
