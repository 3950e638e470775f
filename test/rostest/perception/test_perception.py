#!/usr/bin/env python3
"""Perception nodes on synthetic camera data (ray-cast clouds and tag images of a sim1-like scene).

OctoMap: a cloud waits for the missing transform; NaN-only and malformed clouds are dropped, each with
its status code; the static map keeps the first cloud, the continuous one follows; obstacle footprint
occupied (IoU), table free; ~save writes a .bt octomap reads; ~reset takes the next cloud.
Goals: positions from the tags within 3 mm, targets above the cubes, stray id ignored, clear squares
also for a late subscriber; a configured id never shown -> GOALS_MISSING naming it and no goals.
"""

import os
import sys
import unittest

import numpy as np
import octomap
import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import OccupancyGrid
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import CameraInfo, Image, PointCloud2, PointField
from std_srvs.srv import Empty, Trigger
from visualization_msgs.msg import Marker, MarkerArray

from hybrid_sa.msg import ClearRegion, GoalArray
from hybrid_sa.perception.occupancy import ProjectedMap, cell_centres
from hybrid_sa.perception.pinhole import depth_to_points, intrinsics
from hybrid_sa.protocol.params import load_defaults
from hybrid_sa.protocol.status import GoalDetectorStatus, OctomapStatus
from hybrid_sa.ros.sensors import array_to_image, occupancy_grid_to_array, xyz_to_cloud
from hybrid_sa.sim.tags import render_tag36h11

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "support"))
import harness  # noqa: E402  (test/support: the rostests' shared harness)
from statuses import StatusRecorder  # noqa: E402
from synthetic_views import look_at, render_depth, render_tags  # noqa: E402  (test/support: test-only)

TEST_TMP = os.environ.get("HYBRID_SA_TEST_TMP", "/tmp")  # run_rostests.sh sets a fresh directory per run

FRAME = "camera_color_optical_frame"
CAMERA = np.array([1.75, 0.0, 1.0])
R_CAM = look_at(CAMERA, [0.75, 0.0, 0.0])
K = intrinsics(640, 480, 58.0)
TABLE = ((0.1, -0.7, -0.05), (1.4, 0.7, 0.0))
TAGS = load_defaults("goal_detector")
SIDE = TAGS["cube_size"]
CUBES = {0: np.array([0.95, 0.25, SIDE / 2]), 1: np.array([0.95, -0.25, SIDE / 2]), 5: np.array([0.6, 0.35, SIDE / 2])}
OBSTACLE_A = ((0.62, -0.06, 0.0), (0.82, 0.06, 0.3))
OBSTACLE_B = ((0.40, -0.45, 0.0), (0.50, -0.35, 0.2))
SAVE_PATH = os.path.join(TEST_TMP, "hybrid_sa_rostest_perception.bt")


def cube_box(centre):
    return tuple(centre - SIDE / 2), tuple(centre + SIDE / 2)


def cloud(obstacle, stamp):
    boxes = [TABLE, obstacle] + [cube_box(c) for c in CUBES.values()]
    return xyz_to_cloud(depth_to_points(render_depth(K, 640, 480, CAMERA, R_CAM, boxes), K), stamp, FRAME)


def footprint_iou(pm, box, exclude):
    """IoU of the occupied cells (cubes' squares excluded) with an axis-aligned box's footprint."""
    xy = cell_centres(pm)
    (x0, y0, _), (x1, y1, _) = box
    truth = (xy[..., 0] > x0) & (xy[..., 0] < x1) & (xy[..., 1] > y0) & (xy[..., 1] < y1)
    occupied = pm.grid == 100
    for c in exclude:
        occupied &= ~((np.abs(xy[..., 0] - c[0]) < 0.04) & (np.abs(xy[..., 1] - c[1]) < 0.04))
    return np.count_nonzero(occupied & truth) / np.count_nonzero(occupied | truth)


def value_at(pm, x, y):
    i, j = np.floor((np.array([x, y]) - pm.origin) / pm.resolution).astype(int)
    return pm.grid[j, i]


class PerceptionTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        stickers = [
            (
                render_tag36h11(i),
                c + [0, 0, SIDE / 2 + TAGS["sticker_height"]],
                np.column_stack([[1, 0, 0], [0, -1, 0], [0, 0, -1]]),
                SIDE,
            )
            for i, c in CUBES.items()
        ]
        grey, cls.tag_depth = render_tags(K, 640, 480, CAMERA, R_CAM, stickers)
        cls.rgb = np.repeat(grey[:, :, None], 3, axis=2)

    def setUp(self):
        self.cond = harness.Events()
        self.maps = {"/octomap/projected_map": [], "/continuous/octomap/projected_map": []}
        self.goals = {"/goals": [], "/missing/goals": []}
        self.markers = []
        subs = [rospy.Subscriber("/octomap/occupied_cells_vis_array", MarkerArray, self.cond.recorder(self.markers))]
        self.statuses = StatusRecorder(["/octomap/status", "/goal_detector/status", "/missing/goal_detector/status"])
        for topic in self.maps:
            subs.append(rospy.Subscriber(topic, OccupancyGrid, self.on_message, (self.maps, topic)))
        for topic in self.goals:
            subs.append(rospy.Subscriber(topic, GoalArray, self.on_message, (self.goals, topic)))
        self.cloud_pub = rospy.Publisher("/camera/depth/points", PointCloud2, queue_size=2)
        self.image_pub = rospy.Publisher("/camera/color/image_raw", Image, queue_size=2)
        self.info_pub = rospy.Publisher("/camera/color/camera_info", CameraInfo, queue_size=2)
        self.depth_pub = rospy.Publisher("/camera/depth/image_raw", Image, queue_size=2)
        self.tf = tf2_ros.StaticTransformBroadcaster()
        pubs = (self.cloud_pub, self.image_pub, self.info_pub, self.depth_pub)
        harness.wait_connected([(p, 2) for p in pubs], 60.0, "both octomap nodes and both detectors subscribed")
        harness.wait_connected(
            subs + self.statuses.subs, 60.0, "this test subscribed to the maps, markers, goals and statuses"
        )

    def on_message(self, msg, args):
        store, topic = args
        with self.cond:
            store[topic].append(msg)
            self.cond.notify_all()

    def wait_for(self, predicate, timeout, what):
        self.cond.wait_until(predicate, timeout, what)

    def publish_tf(self):
        t = TransformStamped()
        t.header.stamp = rospy.Time.now()
        t.header.frame_id, t.child_frame_id = "world", FRAME
        t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = CAMERA
        q = Rotation.from_matrix(R_CAM).as_quat()
        t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z, t.transform.rotation.w = q
        self.tf.sendTransform(t)

    def latest_map(self, topic):
        with self.cond:
            grid, resolution, origin = occupancy_grid_to_array(self.maps[topic][-1])
        return ProjectedMap(grid, resolution, origin)

    def test_1_octomap_node(self):
        nan_cloud = xyz_to_cloud(np.full((48, 64, 3), np.nan), rospy.Time.now(), FRAME)
        self.cloud_pub.publish(nan_cloud)
        self.statuses.wait_for("/octomap/status", OctomapStatus.WAITING_FOR_TRANSFORM, detail=repr(FRAME))
        self.assertEqual(self.maps["/octomap/projected_map"], [])
        self.publish_tf()
        self.statuses.wait_for("/octomap/status", OctomapStatus.EMPTY_CLOUD, stamp=nan_cloud.header.stamp)
        malformed = xyz_to_cloud(np.zeros((10, 3)), rospy.Time.now(), FRAME)
        malformed.fields = [PointField(name="x", offset=0, datatype=PointField.FLOAT32, count=1)]
        self.cloud_pub.publish(malformed)
        self.statuses.wait_for("/octomap/status", OctomapStatus.MALFORMED_CLOUD, stamp=malformed.header.stamp)
        self.assertEqual(self.maps["/octomap/projected_map"], [])

        good = cloud(OBSTACLE_A, rospy.Time.now())
        self.cloud_pub.publish(good)
        self.wait_for(lambda: all(self.maps.values()), 60.0, "both projected maps")
        self.statuses.wait_for("/octomap/status", OctomapStatus.OK, stamp=good.header.stamp)
        for topic in self.maps:
            pm = self.latest_map(topic)
            msg = self.maps[topic][-1]
            self.assertEqual(msg.header.frame_id, "world")
            self.assertAlmostEqual(msg.info.resolution, 0.01)
            iou = footprint_iou(pm, OBSTACLE_A, CUBES.values())
            self.assertGreaterEqual(iou, 0.8, "%s: obstacle footprint IoU %.2f" % (topic, iou))
            for x, y in ((0.3, 0.5), (1.2, -0.5), (1.0, 0.0), (0.5, -0.3)):
                self.assertEqual(value_at(pm, x, y), 0, "%s: table cell (%.2f, %.2f) not free" % (topic, x, y))
            for c in CUBES.values():
                self.assertEqual(value_at(pm, c[0], c[1]), 100, "%s: cube at %s not occupied" % (topic, c))

        # occupied voxels for rviz: cube lists in world, the obstacle's top among them
        self.wait_for(lambda: self.markers, 30.0, "the occupied-voxel markers")
        cubes = [m for m in self.markers[-1].markers if m.type == Marker.CUBE_LIST]
        self.assertTrue(cubes and all(m.header.frame_id == "world" for m in cubes))
        tops = [p for m in cubes for p in m.points if 0.62 < p.x < 0.82 and abs(p.y) < 0.06 and abs(p.z - 0.3) < 0.02]
        self.assertGreater(len(tops), 100)

        # a second cloud: the static map ignores it, the continuous map takes it in
        self.cloud_pub.publish(cloud(OBSTACLE_B, rospy.Time.now()))
        self.wait_for(lambda: len(self.maps["/continuous/octomap/projected_map"]) >= 2, 60.0, "the continuous update")
        self.assertEqual(value_at(self.latest_map("/continuous/octomap/projected_map"), 0.45, -0.4), 100)
        harness.absence(2.0)  # the static map would have changed by now
        self.assertEqual(len(self.maps["/octomap/projected_map"]), 1, "the static map changed")

        if os.path.exists(SAVE_PATH):
            os.remove(SAVE_PATH)
        saved = rospy.ServiceProxy("/octomap/save", Trigger)()
        self.assertTrue(saved.success, saved.message)
        self.assertEqual(saved.message, SAVE_PATH)
        tree = octomap.OcTree(0.1)
        self.assertTrue(tree.readBinary(SAVE_PATH.encode()))
        self.assertAlmostEqual(tree.getResolution(), 0.01)
        self.assertGreater(tree.getNumLeafNodes(), 1000)

        rospy.ServiceProxy("/octomap/reset", Empty)()
        self.cloud_pub.publish(cloud(OBSTACLE_B, rospy.Time.now()))
        self.wait_for(lambda: len(self.maps["/octomap/projected_map"]) >= 2, 60.0, "the map after ~reset")
        pm = self.latest_map("/octomap/projected_map")
        self.assertGreaterEqual(footprint_iou(pm, OBSTACLE_B, CUBES.values()), 0.8)
        self.assertNotEqual(value_at(pm, 0.72, 0.0), 100, "the old world's obstacle survived ~reset")

    def publish_frame(self, encoding="rgb8"):
        stamp = rospy.Time.now()
        info = CameraInfo(width=640, height=480, distortion_model="plumb_bob", D=[0.0] * 5)
        info.K = K.ravel().tolist()
        info.P = np.column_stack([K, np.zeros(3)]).ravel().tolist()
        info.header.stamp, info.header.frame_id = stamp, FRAME
        image = array_to_image(self.rgb, "rgb8", stamp, FRAME)
        image.encoding = encoding
        self.info_pub.publish(info)
        self.depth_pub.publish(array_to_image(self.tag_depth, "32FC1", stamp, FRAME))
        self.image_pub.publish(image)

    def test_2_goal_detector(self):
        self.publish_tf()
        self.publish_frame(encoding="yuv422")
        self.statuses.wait_for("/goal_detector/status", GoalDetectorStatus.BAD_FRAME)
        self.statuses.clear()
        self.publish_frame()  # a frame every 0.2 s until the detector has its goals
        self.cond.wait_until(lambda: self.goals["/goals"], 60.0, "/goals", repeat=self.publish_frame, every=0.2)
        self.statuses.wait_for("/goal_detector/status", GoalDetectorStatus.OK)  # frames taken again
        msg = self.goals["/goals"][0]
        self.assertEqual(msg.header.frame_id, "world")
        self.assertEqual([g.id for g in msg.goals], ["box0", "box1"])  # stray tag 5 ignored
        for goal, tag_id in zip(msg.goals, (0, 1)):
            p = np.array([goal.pose.position.x, goal.pose.position.y, goal.pose.position.z])
            self.assertLess(np.linalg.norm(p - CUBES[tag_id]), 0.003, "%s at %s" % (goal.id, p))
            self.assertAlmostEqual(goal.size, SIDE)
            (target,) = goal.targets
            t = np.array([target.position.x, target.position.y, target.position.z])
            np.testing.assert_allclose(t, p + [0, 0, SIDE / 2 + TAGS["pick_offset"]], atol=1e-9)
            q = [target.orientation.x, target.orientation.y, target.orientation.z, target.orientation.w]
            np.testing.assert_allclose(Rotation.from_quat(q).as_matrix()[:, 2], [0, 0, -1], atol=1e-6)
        # a late subscriber still gets one clear square per goal
        clears = []
        rospy.Subscriber("/ca/clear", ClearRegion, self.cond.recorder(clears))
        self.cond.wait_until(lambda: len(clears) >= 2, 30.0, "two ca/clear squares for a late subscriber")
        self.assertEqual(len(clears), 2)
        for clear, goal in zip(clears, msg.goals):
            self.assertAlmostEqual(clear.center.x, goal.pose.position.x)
            self.assertAlmostEqual(clear.center.y, goal.pose.position.y)
            self.assertAlmostEqual(clear.side, SIDE + 2 * TAGS["clear_margin"])
        # the detector that also expects tag 2 names it and publishes nothing
        self.statuses.wait_for(
            "/missing/goal_detector/status", GoalDetectorStatus.GOALS_MISSING, detail="no tag of box2"
        )
        self.assertEqual(self.goals["/missing/goals"], [])


if __name__ == "__main__":
    rospy.init_node("test_perception")
    rostest.rosrun("hybrid_sa", "test_perception", PerceptionTest)
