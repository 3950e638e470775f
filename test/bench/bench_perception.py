"""Perception: one 640x480 cloud into a fresh 1 cm OctoMap + projection, and tag detection per frame.

Input: synthetic ray-cast views of a sim1-like scene (table, hexagon-sized box, two tagged cubes)
from sim1's camera pose, so the figures do not depend on the simulator.
"""
import numpy as np

from hybrid_sa.occupancy import OccupancyMap, filter_cloud
from hybrid_sa.params import load_defaults
from hybrid_sa.sim.tags import render_tag36h11
from hybrid_sa.synthetic import depth_to_points, intrinsics, look_at, render_depth, render_tags
from hybrid_sa.tag_pose import TagDetector, tag_pose

CAMERA = np.array([1.75, 0.0, 1.0])
R_CAM = look_at(CAMERA, [0.75, 0.0, 0.0])
K = intrinsics(640, 480, 58.0)
CUBES = (np.array([0.95, 0.25, 0.03]), np.array([0.95, -0.25, 0.03]))


def benchmarks():
    cfg = load_defaults("octomap")
    model = cfg["sensor_model"]
    boxes = [((0.1, -0.7, -0.05), (1.4, 0.7, 0.0)), ((0.66, -0.06, 0.0), (0.78, 0.06, 0.3))]
    boxes += [(tuple(c - 0.03), tuple(c + 0.03)) for c in CUBES]
    cloud = depth_to_points(render_depth(K, 640, 480, CAMERA, R_CAM, boxes), K).reshape(-1, 3)
    points = filter_cloud(cloud, R_CAM, CAMERA, cfg["pointcloud_min_z"], cfg["pointcloud_max_z"])

    def fresh():
        return OccupancyMap(cfg["resolution"], model["hit"], model["miss"], model["min"], model["max"],
                            model["max_range"])

    def insert():
        fresh().insert(points, CAMERA)

    def insert_and_project():
        om = fresh()
        om.insert(filter_cloud(cloud, R_CAM, CAMERA, cfg["pointcloud_min_z"], cfg["pointcloud_max_z"]), CAMERA)
        om.project(cfg["occupancy_min_z"], cfg["occupancy_max_z"])

    built = fresh()
    built.insert(points, CAMERA)

    def project():
        built.project(cfg["occupancy_min_z"], cfg["occupancy_max_z"])

    stickers = [(render_tag36h11(i), c + [0, 0, 0.0305], np.column_stack([[1, 0, 0], [0, -1, 0], [0, 0, -1]]), 0.06)
                for i, c in enumerate(CUBES)]
    grey, _ = render_tags(K, 640, 480, CAMERA, R_CAM, stickers)
    detector = TagDetector(**load_defaults("tags")["detector"])
    detections = detector.detect(grey)
    assert sorted(d.tag_id for d in detections) == [0, 1], "bench scene: tags not detected"

    def detect():
        detector.detect(grey)

    def pose():
        tag_pose(detections[0].corners, K, 0.048)

    yield "octomap insert 640x480 cloud @1 cm (%dk pts)" % (len(points) // 1000), "< 1 s with projection", insert, 3
    yield "octomap projected_map of that tree", "< 1 s with insert", project, 5
    yield "octomap filter + insert + project (one cloud)", "<= 1 s (issue 5)", insert_and_project, 3
    yield "apriltag detect tag36h11, 640x480 frame", "<= 30 ms (issue 5)", detect, 20
    yield "tag pose from 4 corners (homography + LM)", "< 5 ms", pose, 50
