"""Perception: one 640x480 cloud into a fresh 1 cm OctoMap + its projection, and tag detection per frame.

Two inputs: the PyBullet camera's frame of sim1_central (gripper parked, as the nodes get it) and a
synthetic ray-cast view of a similar scene (table, box, two tagged cubes; no simulator involved).
"""
import os
import sys

import numpy as np

from hybrid_sa.occupancy import OccupancyMap, filter_cloud
from hybrid_sa.params import load_defaults
from hybrid_sa.sim.camera import LINK_TO_OPTICAL
from hybrid_sa.sim.simulation import Simulation
from hybrid_sa.sim.tags import render_tag36h11
from hybrid_sa.pinhole import depth_to_points, intrinsics
from hybrid_sa.tag_pose import TagDetector, rgb_to_grey, tag_pose

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from synthetic_views import look_at, render_depth, render_tags  # noqa: E402  (test/support: test-only)

OCTOMAP = load_defaults("octomap")
TAGS = load_defaults("tags")


def sim_frame():
    """(grey, cloud (N, 3) optical, camera rotation, position, K) of sim1_central's first frame."""
    sim = Simulation("sim1_central", load_defaults("sim"))
    try:
        sim.place(sim.world["robot"]["park"])
        rgb, _, points = sim.render()
        cam = sim.camera
        return rgb_to_grey(rgb), points.reshape(-1, 3), cam.link_rotation @ LINK_TO_OPTICAL, cam.position, cam.K
    finally:
        sim.close()


def synthetic_frame():
    """The same for a ray-cast view of a sim1-like scene from a camera at (1.75, 0, 1)."""
    position = np.array([1.75, 0.0, 1.0])
    rotation = look_at(position, [0.75, 0.0, 0.0])
    K = intrinsics(640, 480, 58.0)
    side = TAGS["cube_size"]
    cubes = [np.array([0.95, 0.25, side / 2]), np.array([0.95, -0.25, side / 2])]
    boxes = [((0.1, -0.7, -0.05), (1.4, 0.7, 0.0)), ((0.62, -0.06, 0.0), (0.74, 0.06, 0.25))]
    boxes += [(tuple(c - side / 2), tuple(c + side / 2)) for c in cubes]
    cloud = depth_to_points(render_depth(K, 640, 480, position, rotation, boxes), K).reshape(-1, 3)
    stickers = [(render_tag36h11(i), c + [0, 0, side / 2], np.column_stack([[1, 0, 0], [0, -1, 0], [0, 0, -1]]), side)
                for i, c in enumerate(cubes)]
    grey, _ = render_tags(K, 640, 480, position, rotation, stickers)
    return grey, cloud, rotation, position, K


def scene_benchmarks(label, grey, cloud, rotation, position, K):
    model = OCTOMAP["sensor_model"]
    z_pass = OCTOMAP["pointcloud_min_z"], OCTOMAP["pointcloud_max_z"]
    z_range = OCTOMAP["occupancy_min_z"], OCTOMAP["occupancy_max_z"]
    points = filter_cloud(cloud, rotation, position, *z_pass)

    def fresh():
        return OccupancyMap(OCTOMAP["resolution"], model["hit"], model["miss"], model["min"], model["max"],
                            model["max_range"])

    def insert():
        fresh().insert(points, position)

    built = fresh()
    built.insert(points, position)

    def project():
        built.project(*z_range)

    def filter_insert_project():
        om = fresh()
        om.insert(filter_cloud(cloud, rotation, position, *z_pass), position)
        om.project(*z_range)

    detector = TagDetector(TAGS["tag_family"], **TAGS["detector"])
    detections = detector.detect(grey)
    assert sorted(d.tag_id for d in detections) == [0, 1], "%s: tags not detected" % label

    yield ("[%s] octomap insert, %dk points @1 cm" % (label, len(points) // 1000), "< 1 s with projection",
           insert, 3)
    yield "[%s] octomap projected_map of that tree" % label, "< 1 s with insert", project, 5
    yield "[%s] filter + insert + project, one cloud" % label, "<= 1 s (issue 5)", filter_insert_project, 3
    yield "[%s] apriltag tag36h11 detect, 640x480" % label, "<= 30 ms (issue 5)", lambda: detector.detect(grey), 20
    yield ("[%s] tag pose from 4 corners (homography + LM)" % label, "< 5 ms",
           lambda: tag_pose(detections[0].corners, K, TAGS["standalone_tags"][0]["size"]), 50)


def benchmarks():
    yield from scene_benchmarks("pybullet sim1", *sim_frame())
    yield from scene_benchmarks("synthetic", *synthetic_frame())
