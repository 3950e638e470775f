"""The OctoMap stage's live pipeline with the real OctoMap library and a rendered PyBullet frame: the
gripper held in the camera's view marks the map unless the self-filter removes it; a cloud without the
links' poses is dropped, not inserted."""

import numpy as np
import pytest
import rospy

from hybrid_sa.protocol.params import node_defaults
from hybrid_sa.ros.octomap import OctomapStage
from hybrid_sa.ros.sensors import xyz_to_cloud
from hybrid_sa.ros.ur_control import NOT_TF_LINKS, robot_description
from hybrid_sa.sim.simulation import Simulation

GRIP_XY = (0.60, 0.0)


@pytest.fixture(scope="module")
def frame():
    sim = Simulation("sim3", node_defaults("ur_control", obstacles="ghost", start_z=0.0))
    try:
        sim.place([GRIP_XY[0], GRIP_XY[1], 0.25])  # in view, above the table, clear of the walls
        _rgb, depth, points = sim.render()
        robot = sim.robot
        links = [i for i, name in robot.link_names.items() if name not in NOT_TF_LINKS]
        poses = {}
        for i, (pos, quat) in zip(links, robot.link_poses(links)):
            m = np.eye(4)
            m[:3, :3] = np.array(__import__("pybullet").getMatrixFromQuaternion(quat)).reshape(3, 3)
            m[:3, 3] = pos
            poses[robot.link_names[i]] = m
        for name in NOT_TF_LINKS:
            poses[name] = np.eye(4)  # base_link coincides with world
        position, quat = sim.camera.optical_pose()
        rotation = np.array(__import__("pybullet").getMatrixFromQuaternion(quat)).reshape(3, 3)
        cloud = xyz_to_cloud(points.reshape(-1, 3).astype(np.float32), rospy.Time(1), "camera_color_optical_frame")
        return cloud, rotation, np.asarray(position), poses
    finally:
        sim.close()


def occupied_near_gripper(grid_msg, radius=0.03):
    res, ox, oy = grid_msg.info.resolution, grid_msg.info.origin.position.x, grid_msg.info.origin.position.y
    grid = np.array(grid_msg.data, np.int8).reshape(grid_msg.info.height, grid_msg.info.width)
    j, i = np.nonzero(grid == 100)
    x, y = ox + (i + 0.5) * res, oy + (j + 0.5) * res
    return int(np.count_nonzero(np.hypot(x - GRIP_XY[0], y - GRIP_XY[1]) < radius))


def stage(**changes):
    return OctomapStage(node_defaults("octomap", **changes), robot_description)


def test_the_gripper_in_view_is_marked_without_the_self_filter_and_not_with_it(frame):
    cloud, rotation, origin, poses = frame
    raw = stage(first_map_only=False).process(cloud, rotation, origin)[0]
    on = {"enabled": True}
    s = stage(first_map_only=False, self_filter=on, downsample=True)
    live = s.process(cloud, rotation, origin, poses)[0]
    assert occupied_near_gripper(raw) > 0 and occupied_near_gripper(live) == 0
    walls = lambda g: np.count_nonzero(np.array(g.data) == 100)  # noqa: E731
    assert walls(live) > 0.8 * walls(raw) - occupied_near_gripper(raw)  # the walls are still there
    assert set(s.timing) == {"self_filter", "downsample", "insert", "project"}


def test_a_cloud_without_the_links_poses_is_dropped(frame):
    cloud, rotation, origin, poses = frame
    on = {"enabled": True}
    s = stage(self_filter=on)
    assert s.process(cloud, rotation, origin) is None and not s.have_map
    some = {k: v for k, v in poses.items() if k != "forearm_link"}
    assert s.process(cloud, rotation, origin, some) is None and not s.have_map
    early = OctomapStage(node_defaults("octomap", self_filter=on))  # robot_description not set yet
    assert early.process(cloud, rotation, origin, poses) is None and not early.have_map
    with pytest.raises(ValueError, match="no robot_description yet"):
        early.robot_filter()


@pytest.mark.parametrize("resolution", [0.02, 0.01])
def test_the_cropped_live_map_does_not_mark_the_gripper_and_matches_the_whole_tree_elsewhere(frame, resolution):
    cloud, rotation, origin, poses = frame
    on = {"enabled": True}
    crop = {"enabled": True}
    whole = stage(first_map_only=False, self_filter=on, downsample=True, resolution=resolution)
    cropped = stage(first_map_only=False, self_filter=on, downsample=True, resolution=resolution, crop=crop)
    assert whole.map.cropped is None and stage().map.cropped is None  # the static map's path: no box
    a, b = whole.process(cloud, rotation, origin, poses)[0], cropped.process(cloud, rotation, origin, poses)[0]
    assert occupied_near_gripper(b) == 0
    assert set(cropped.timing) == {"self_filter", "downsample", "insert", "project"}
    # inside the box, the same occupied cells as the whole tree's; free/unknown may differ only along the robot's own
    # beams (the whole path clears them by sampling, in a second update; the box once with the cloud, by traversal)
    grid = lambda g: np.array(g.data, np.int8).reshape(g.info.height, g.info.width)  # noqa: E731
    ga, gb = grid(a), grid(b)
    r = resolution
    off = np.rint(
        (
            np.array([b.info.origin.position.x, b.info.origin.position.y])
            - [a.info.origin.position.x, a.info.origin.position.y]
        )
        / r
    ).astype(int)
    h, w = gb.shape
    window = ga[off[1] : off[1] + h, off[0] : off[0] + w]
    assert window.shape == gb.shape
    assert np.array_equal(window == 100, gb == 100)
    assert np.count_nonzero(window != gb) <= 0.01 * gb.size  # measured: 6 cells of 4560 (2 cm), of 18000 (1 cm)
