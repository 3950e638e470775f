"""Perception: one 640x480 cloud into a fresh 1 cm OctoMap + its projection, and tag detection per frame.

Two inputs: the PyBullet camera's frame of sim1_central (gripper parked, as the nodes get it) and a
synthetic ray-cast view of a similar scene (table, box, two tagged cubes; no simulator involved).

The live map (issue 33, map:=live): the octomap stage's pipeline per cloud (self-filter, downsample, insert,
project) on sim3's frames with the gripper held in view, at 1 and 2 cm, with config/maps/live.yaml's octomap
settings (crop on) and, for comparison, the whole tree (crop off). "still": the same view's 6th cloud on (every
voxel it sees settled); "moving": the map settled on one view, then the gripper 2 cm further each cloud (0.2 m/s
at 10 Hz: the voxels it leaves and enters change, as in a trial); "first cloud": into an empty map. Run it on one
core: taskset -c 0 python3 test/bench/run.py "[live".
"""

import functools
import os
import sys

import numpy as np
import pybullet
import rospy
import yaml

from hybrid_sa.perception.occupancy import OccupancyMap, filter_cloud
from hybrid_sa.perception.pinhole import depth_to_points, intrinsics
from hybrid_sa.perception.tag_pose import TagDetector, rgb_to_grey, tag_pose
from hybrid_sa.protocol.params import CONFIG_DIR, load_defaults, merge, node_defaults
from hybrid_sa.ros.octomap import OctomapStage
from hybrid_sa.ros.sensors import xyz_to_cloud
from hybrid_sa.ros.ur_control import NOT_TF_LINKS, robot_description
from hybrid_sa.sim.camera import LINK_TO_OPTICAL
from hybrid_sa.sim.simulation import Simulation
from hybrid_sa.sim.tags import render_tag36h11

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from synthetic_views import look_at, render_depth, render_tags  # noqa: E402  (test/support: test-only)

OCTOMAP = load_defaults("octomap")
TAGS = load_defaults("goal_detector")


def sim_frame():
    """(grey, cloud (N, 3) optical, camera rotation, position, K) of sim1_central's first frame."""
    sim = Simulation("sim1_central", node_defaults("ur_control"))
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
    stickers = [
        (render_tag36h11(i), c + [0, 0, side / 2], np.column_stack([[1, 0, 0], [0, -1, 0], [0, 0, -1]]), side)
        for i, c in enumerate(cubes)
    ]
    grey, _ = render_tags(K, 640, 480, position, rotation, stickers)
    return grey, cloud, rotation, position, K


def scene_benchmarks(label, grey, cloud, rotation, position, K):
    model = OCTOMAP["sensor_model"]
    z_pass = OCTOMAP["pointcloud_min_z"], OCTOMAP["pointcloud_max_z"]
    z_range = OCTOMAP["occupancy_min_z"], OCTOMAP["occupancy_max_z"]
    points = filter_cloud(cloud, rotation, position, *z_pass)

    def fresh():
        return OccupancyMap(
            OCTOMAP["resolution"], model["hit"], model["miss"], model["min"], model["max"], model["max_range"]
        )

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

    yield ("[%s] octomap insert, %dk points @1 cm" % (label, len(points) // 1000), "< 1 s with projection", insert, 3)
    yield "[%s] octomap projected_map of that tree" % label, "< 1 s with insert", project, 5
    yield "[%s] filter + insert + project, one cloud" % label, "<= 1 s (issue 5)", filter_insert_project, 3
    yield "[%s] apriltag tag36h11 detect, 640x480" % label, "<= 30 ms (issue 5)", lambda: detector.detect(grey), 20
    yield (
        "[%s] tag pose from 4 corners (homography + LM)" % label,
        "< 5 ms",
        lambda: tag_pose(detections[0].corners, K, TAGS["standalone_tags"][0]["size"]),
        50,
    )


MOVING = [0.50 + 0.02 * i for i in range(11)]  # gripper x [m]: 2 cm a frame, 0.2 m/s at the live 10 Hz


@functools.lru_cache(maxsize=1)
def live_frames():
    """[(PointCloud2, camera rotation, position, {link: 4x4})] of sim3 with the gripper in view at (x, 0, 0.25) for x
    in MOVING (test/unit/test_octomap_live.py's frame at x 0.6): the self-filter removes the gripper and forearm."""
    sim = Simulation("sim3", node_defaults("ur_control", obstacles="ghost", start_z=0.0))
    frames = []
    try:
        for x in MOVING:
            sim.place([x, 0.0, 0.25])
            _rgb, _depth, points = sim.render()
            robot = sim.robot
            links = [i for i, name in robot.link_names.items() if name not in NOT_TF_LINKS]
            poses = {name: np.eye(4) for name in NOT_TF_LINKS}  # base_link coincides with world
            for i, (pos, quat) in zip(links, robot.link_poses(links)):
                m = np.eye(4)
                m[:3, :3], m[:3, 3] = np.array(pybullet.getMatrixFromQuaternion(quat)).reshape(3, 3), pos
                poses[robot.link_names[i]] = m
            position, quat = sim.camera.optical_pose()
            rotation = np.array(pybullet.getMatrixFromQuaternion(quat)).reshape(3, 3)
            cloud = xyz_to_cloud(points.reshape(-1, 3).astype(np.float32), rospy.Time(1), "camera_color_optical_frame")
            frames.append((cloud, rotation, np.asarray(position), poses))
        return frames
    finally:
        sim.close()


def live_params(resolution, crop):
    """The octomap stage's parameters under map:=live (config/maps/live.yaml), at this resolution, crop on/off."""
    with open(os.path.join(CONFIG_DIR, "maps", "live.yaml")) as f:
        live = yaml.safe_load(f)["octomap"]
    return node_defaults(
        "octomap",
        **merge(
            live,
            {"resolution": resolution, "publish_leaves": False, "publish_markers": False, "crop": {"enabled": crop}},
        ),
    )


STEPS = ("self_filter", "downsample", "insert", "project")


@functools.lru_cache(maxsize=None)
def live_samples(resolution, crop, mode, clouds):
    """{step or "total": [s]} of `clouds` clouds: "first", each into a fresh map; "still", the same view after 5 of
    it (every voxel it sees settled); "moving", after 5 of the first view, the gripper 2 cm further each cloud."""
    frames = live_frames()
    out = {k: [] for k in STEPS + ("total",)}
    stage = None
    for i in range(clouds):
        if stage is None or mode == "first":
            stage = OctomapStage(live_params(resolution, crop), robot_description)
            for _ in range(0 if mode == "first" else 5):
                stage.process(*frames[0])
        stage.process(*frames[1 + i % (len(frames) - 1)] if mode == "moving" else frames[0])
        for k in STEPS:
            out[k].append(stage.timing[k])
        out["total"].append(sum(stage.timing[k] for k in STEPS))
    return out


def live_benchmarks():
    target = "<= 100 ms (issue 33)"
    for r in (0.02, 0.01):
        cm = "%d cm" % round(r * 100)
        for mode in ("still", "moving"):
            for step in STEPS + ("total",):
                yield (
                    "[live sim3, %s] %s, %s" % (cm, step.replace("_", "-"), mode),
                    target,
                    functools.partial(lambda r, mode, step: live_samples(r, True, mode, 10)[step], r, mode, step),
                    0,
                )
        yield (
            "[live sim3, %s] total, first cloud" % cm,
            target,
            functools.partial(lambda r: live_samples(r, True, "first", 3)["total"], r),
            0,
        )
        yield (
            "[live sim3, %s] total, whole tree (crop off), still" % cm,
            "the path before the crop",
            functools.partial(lambda r: live_samples(r, False, "still", 3)["total"], r),
            0,
        )


def benchmarks():
    yield from scene_benchmarks("pybullet sim1", *sim_frame())
    yield from scene_benchmarks("synthetic", *synthetic_frame())
    yield from live_benchmarks()
