#!/usr/bin/env python3
"""Faults of the live map (issue 33, item 5) on the real graph (launch/sim.launch map:=live, arch:=hybrid,
sim3, lockstep): clouds that are empty, all NaN, in a frame no transform reaches, or older than the map's
view are dropped by the octomap node, each with its status code, and the trial goes on with the map it has;
when the maps stop (the octomap node killed: the camera's clouds reach no map) the CA's map grows older
than max_map_age and the CA commands zero, STALE_MAP, and the gripper stops.

Each case's outcome is printed and, when $HYBRID_SA_FAULTS_OUT names a file, appended to it as one JSON
line (make reliability turns them into docs/reliability.md); its message is the node's log line."""

import os
import signal
import sys
import time
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PoseStamped, TwistStamped
from nav_msgs.msg import OccupancyGrid
from sensor_msgs.msg import PointCloud2

from hybrid_sa.protocol.status import CAStatus, OctomapStatus
from hybrid_sa.ros.conversions import pose_to_position
from hybrid_sa.ros.sensors import xyz_to_cloud
from hybrid_sa.srv import ResetWorld

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "support"))
import harness  # noqa: E402  (test/support: the rostests' shared harness)
from harness import node_pid  # noqa: E402
from statuses import StatusRecorder  # noqa: E402

MOVING = 0.02  # m from the start before the maps stop: the gripper is moving
LOG_PERIOD = 2.0  # s wall: hybrid_sa.ros.log's throttle per cause
OPTICAL = "camera_color_optical_frame"  # the frame of the simulated camera's clouds


def record(row):
    harness.record(row, echo=True)


class LiveMapFaultsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.lock = harness.Events()  # the recorded messages' lock; waits wake on each of them
        cls.poses, cls.ca = [], []
        rospy.Subscriber("/ur/gripper_pose", PoseStamped, cls.on_pose, queue_size=2000)
        cls.rosout = harness.Rosout(cls.lock)
        cls.logs = cls.rosout.lines
        rospy.Subscriber("/ca/cmd_vel", TwistStamped, cls.lock.recorder(cls.ca), queue_size=2000)
        cls.cloud_pub = rospy.Publisher("/camera/depth/points", PointCloud2, queue_size=10)
        cls.maps = []
        rospy.Subscriber("/octomap/projected_map", OccupancyGrid, cls.lock.recorder(cls.maps), queue_size=10)
        cls.statuses = StatusRecorder(["/octomap/status", "/ca/status"])
        cls.statuses.wait_connected(60.0)

    @classmethod
    def on_pose(cls, msg):
        with cls.lock:
            cls.poses.append((msg.header.stamp.to_sec(), pose_to_position(msg)))
            cls.lock.notify_all()

    def wait_for(self, condition, timeout, what):
        """Waits on the recorded messages until condition() holds; fails naming what after timeout s wall."""
        return self.lock.wait_until(condition, timeout, what)

    def said(self, node, words, since, timeout=60.0):
        """The first /rosout line of `node` after index `since` that contains `words`, or '' (after timeout s wall:
        the row's message; the status is what the case asserts)."""
        line = self.rosout.wait(words, node=node, since=since, timeout=timeout, quiet=True)
        return line.msg if line else ""

    def ticking(self):
        with self.lock:
            n = len(self.poses)
        self.wait_for(lambda: len(self.poses) > n + 12, 60.0, "ticks after the fault")  # two frames on
        return True

    def send(self, points, frame=OPTICAL, stamp=None):
        """A cloud on camera/depth/points stamped with a tick after a map's frame (its links' tf is out): the
        octomap node is idle then (the next frame is ticks away), so this cloud is the one it takes next, not one
        a newer frame replaces."""
        self.wait_for(lambda: self.cloud_pub.get_num_connections() > 0, 20.0, "the octomap node's subscription")
        n = len(self.maps)
        self.wait_for(lambda: len(self.maps) > n, 60.0, "the next live map")
        captured = self.maps[n].header.stamp.to_sec()
        self.wait_for(lambda: self.poses[-1][0] > captured + 1e-6, 60.0, "a tick after the map's frame")
        with self.lock:
            now = self.poses[-1][0]
        msg = xyz_to_cloud(
            np.asarray(points, float).reshape(-1, 3), rospy.Time.from_sec(stamp if stamp is not None else now), frame
        )
        self.statuses.clear()
        self.cloud_pub.publish(msg)
        return msg

    def case(self, name, points, words, code, stamped=True, detail=None, **kw):
        """The cloud's status `code` (stamped with the cloud when `stamped`); the row's message is the log line."""
        self.wait_for(lambda: len(self.poses) > 30, 120.0, "the trial ticking")
        # the cases share a cause's throttled log line (an empty and a NaN cloud): its throttle (wall time) waited
        # out, not an event (a loaded machine only lengthens it)
        time.sleep(LOG_PERIOD)
        since = len(self.logs)
        msg = self.send(points, **kw)
        try:
            status = self.statuses.wait_for(
                "/octomap/status", code, detail=detail, stamp=msg.header.stamp if stamped else None
            )
        except AssertionError as e:
            status, missing = None, e
        message = self.said("/octomap", words, since) or ("%s: %s" % (status.name, status.detail) if status else "")
        safe = status is not None and self.ticking()
        record(
            {"kind": "message", "case": "map:=live, %s on camera/depth/points" % name, "safe": safe, "message": message}
        )
        if status is None:
            raise missing

    def test_a_an_empty_cloud_is_dropped_named(self):
        self.case("an empty cloud", np.zeros((0, 3)), "no valid point", OctomapStatus.EMPTY_CLOUD)

    def test_b_a_cloud_of_nan_is_dropped_named(self):
        self.case("a cloud of 500 NaN points", np.full((500, 3), np.nan), "no valid point", OctomapStatus.EMPTY_CLOUD)

    def test_c_a_cloud_no_transform_reaches_is_not_inserted_named(self):
        self.case(
            "a cloud in frame 'nowhere' (no transform)",
            np.array([[0.0, 0.0, 1.0]] * 100),
            "waiting for the transform",
            OctomapStatus.WAITING_FOR_TRANSFORM,
            stamped=False,
            detail="'nowhere'",
            frame="nowhere",
        )

    def test_d_a_cloud_older_than_the_maps_view_is_dropped_named(self):
        self.wait_for(lambda: len(self.poses) > 60, 120.0, "a live map after the first")
        self.case(
            "a cloud stamped 0.5 s before the map's view",
            np.array([[0.0, 0.0, 1.0]] * 100),
            "out of order",
            OctomapStatus.OUT_OF_ORDER_CLOUD,
            stamped=False,
            stamp=self.poses[-1][0] - 0.5,
        )

    def test_z_no_more_maps_stops_the_gripper_stale_map_named(self):
        rospy.wait_for_service("/ur_control/reset", 30.0)  # the gripper back at its start, moving again
        reply = rospy.ServiceProxy("/ur_control/reset", ResetWorld)(world="")
        self.assertTrue(reply.success, reply.message)
        with self.lock:
            n = len(self.poses)
        self.wait_for(lambda: len(self.poses) > n + 2, 60.0, "ticks after the reset")
        start = self.poses[n + 1][1]
        self.wait_for(lambda: np.linalg.norm(self.poses[-1][1] - start) > MOVING, 120.0, "the gripper moving")
        since = len(self.logs)
        self.statuses.clear()
        os.kill(node_pid("/octomap"), signal.SIGKILL)
        try:
            status = self.statuses.wait_for("/ca/status", CAStatus.STALE_MAP, timeout=60.0)
        except AssertionError as e:
            status, missing = None, e
        message = self.said("/ca", "stale map", since, timeout=10.0) or (
            "%s: %s" % (status.name, status.detail) if status else ""
        )
        with self.lock:
            n = len(self.poses)
        self.wait_for(lambda: len(self.poses) > n + 5, 60.0, "ticks after the stale map")
        with self.lock:
            after = [p for _, p in self.poses[n:]]
        moved = float(np.linalg.norm(after[-1] - after[0]))
        record(
            {
                "kind": "message",
                "case": "map:=live, the octomap node killed (no more maps)",
                "safe": status is not None and moved < 3e-3,
                "message": message,
            }
        )
        if status is None:
            raise missing
        self.assertLess(moved, 3e-3, "the gripper moved %.4f m on a stale map" % moved)


if __name__ == "__main__":
    rospy.init_node("test_faults_live")
    rostest.rosrun("hybrid_sa", "test_faults_live", LiveMapFaultsTest)
