"""Tag pose from corners, tag -> cube -> pick target, and the averaging over the first frames."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation
from synthetic_views import look_at, render_tags  # test/support (conftest.py)

from hybrid_sa.perception.pinhole import intrinsics
from hybrid_sa.perception.tag_pose import (
    GoalAverager,
    TagDetector,
    centre_at_depth,
    circular_mean,
    cube_from_tag,
    depth_at,
    homography,
    pose_from_homography,
    project,
    rgb_to_grey,
    tag_object_points,
    tag_pose,
)
from hybrid_sa.protocol.world import goal_target
from hybrid_sa.sim.tags import render_tag36h11, tag_black_side

K = intrinsics(640, 480, 58.0)
CAMERA = np.array([1.75, 0.0, 1.0])  # sim1's camera: opposite the robot, above the table
CAMERA_R = look_at(CAMERA, [0.75, 0.0, 0.0])
CUBE = 0.06


def tag_axes(yaw):
    """World axes of a tag lying face up on a cube of that yaw: x = cube x, y = −cube y, z down."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.column_stack([[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]])


@pytest.fixture(scope="module")
def scene():
    """Two tagged cubes (ids 0 and 1) as sim1's camera sees them, plus a stray id 5."""
    cubes = {
        0: (np.array([0.95, 0.25, 0.03]), 0.3),
        1: (np.array([0.95, -0.25, 0.03]), -2.0),
        5: (np.array([0.55, 0.1, 0.03]), 0.0),
    }
    tags = [(render_tag36h11(i), c + [0, 0, CUBE / 2], tag_axes(yaw), CUBE) for i, (c, yaw) in cubes.items()]
    grey, depth = render_tags(K, 640, 480, CAMERA, CAMERA_R, tags)
    return cubes, grey, depth


def test_corner_order_and_tag_frame_match_the_detector():
    """A tag upright in front of the camera: pose ≈ identity rotation, so lb, rb, rt, lt line up with the frame."""
    grey, _ = render_tags(
        K, 640, 480, [0, 0, 0], np.eye(3), [(render_tag36h11(0), [0.02, -0.01, 0.5], np.eye(3), 0.1)], background=255
    )
    (det,) = TagDetector().detect(grey)
    assert det.tag_id == 0
    lb, rb, rt, lt = det.corners
    assert lb[0] < rb[0] and lb[1] > lt[1] and rt[0] > lt[0] and rt[1] < rb[1]
    R, t = tag_pose(det.corners, K, tag_black_side(0.1))
    assert Rotation.from_matrix(R).magnitude() < np.radians(3.0)  # not a flipped frame
    np.testing.assert_allclose(t, [0.02, -0.01, 0.5], atol=2e-3)
    # and the reported corners sit on the true ones (pixel convention): within 0.35 px
    truth = project(K, tag_object_points(tag_black_side(0.1)) + [0.02, -0.01, 0.5])
    assert np.abs(det.corners - truth).max() < 0.35


@settings(max_examples=100, deadline=None)
@given(
    st.floats(-0.8, 0.8),
    st.floats(-0.8, 0.8),
    st.floats(-np.pi, np.pi),
    st.floats(-0.2, 0.2),
    st.floats(-0.15, 0.15),
    st.floats(0.4, 2.0),
)
def test_pose_from_exact_corners_is_recovered(roll, pitch, yaw, x, y, z):
    R_true = Rotation.from_euler("xyz", [roll, pitch, yaw]).as_matrix()
    t_true = np.array([x, y, z])
    obj = tag_object_points(0.05)
    corners = project(K, obj @ R_true.T + t_true)
    normalized = (np.column_stack([corners, np.ones(4)]) @ np.linalg.inv(K).T)[:, :2]
    R0, t0 = pose_from_homography(homography(obj[:, :2], normalized))
    np.testing.assert_allclose(R0, R_true, atol=1e-6)
    np.testing.assert_allclose(t0, t_true, atol=1e-6)
    R, t = tag_pose(corners, K, 0.05)
    np.testing.assert_allclose(R, R_true, atol=1e-6)
    np.testing.assert_allclose(t, t_true, atol=1e-6)


def test_pose_with_noisy_corners_stays_close():
    rng = np.random.default_rng(0)
    R_true = Rotation.from_euler("xyz", [2.4, 0.1, 0.5]).as_matrix()
    t_true = np.array([0.1, 0.05, 0.8])
    corners = project(K, tag_object_points(0.1) @ R_true.T + t_true) + rng.normal(0, 0.2, (4, 2))
    R, t = tag_pose(corners, K, 0.1)
    assert np.linalg.norm(t - t_true) < 0.01
    assert Rotation.from_matrix(R @ R_true.T).magnitude() < np.radians(3.0)


def world_cubes(grey, depth, use_depth):
    out = {}
    for det in TagDetector().detect(grey):
        R, t = tag_pose(det.corners, K, tag_black_side(CUBE))
        if use_depth:
            t = centre_at_depth(K, det.center, depth_at(depth, det.corners))
        out[det.tag_id] = cube_from_tag(CAMERA_R @ R, CAMERA_R @ t + CAMERA, CUBE)
    return out


def test_cubes_seen_by_sim1s_camera_are_located(scene):
    cubes, grey, depth = scene
    with_depth = world_cubes(grey, depth, use_depth=True)
    corners_only = world_cubes(grey, depth, use_depth=False)
    assert sorted(with_depth) == [0, 1, 5]
    for tag_id, (centre, yaw) in cubes.items():
        found, found_yaw = with_depth[tag_id]
        assert np.linalg.norm(found - centre) < 0.003, tag_id  # depth fixes the range
        assert np.linalg.norm(corners_only[tag_id][0] - centre) < 0.015, tag_id
        assert abs(np.angle(np.exp(1j * (found_yaw - yaw)))) < np.radians(5.0), tag_id


def test_depth_at_reads_the_tag_surface_and_none_without_data():
    depth = np.full((20, 20), 2.0, np.float32)
    depth[5:15, 5:15] = 1.0
    depth[9, 9] = np.nan
    corners = np.array([[5, 14], [14, 14], [14, 5], [5, 5]], float)
    assert depth_at(depth, corners) == pytest.approx(1.0)
    assert depth_at(np.full((20, 20), np.nan), corners) is None
    assert depth_at(depth, corners + 100) is None  # off the image
    np.testing.assert_allclose(centre_at_depth(K, K[:2, 2] + [K[0, 0], 0], 2.0), [2.0, 0.0, 2.0])


def test_cube_and_its_pick_target_from_a_face_up_tag():
    yaw = 0.7
    top = np.array([0.9, 0.2, 0.06])
    centre, found_yaw = cube_from_tag(tag_axes(yaw), top, CUBE)
    np.testing.assert_allclose(centre, [0.9, 0.2, 0.03])
    assert found_yaw == pytest.approx(yaw)
    np.testing.assert_allclose(
        goal_target({"position": centre, "size": CUBE}, 0.05), [0.9, 0.2, 0.03 + CUBE / 2 + 0.05]
    )
    centre, _ = cube_from_tag(tag_axes(yaw), top + [0, 0, 5e-4], CUBE, sticker_height=5e-4)
    np.testing.assert_allclose(centre, [0.9, 0.2, 0.03])


def test_averager_ignores_unknown_ids_averages_and_names_the_missing():
    tags = [(0, "box0"), (1, "box1")]
    avg = GoalAverager(tags, frames=3)
    avg.add_frame({0: (np.array([1.0, 0.0, 0.0]), np.pi - 0.1), 7: (np.zeros(3), 0.0)})
    avg.add_frame({})
    assert not avg.done and avg.missing() == ["box1"]
    avg.add_frame({0: (np.array([1.2, 0.0, 0.0]), -np.pi + 0.1)})
    assert avg.done
    avg.add_frame({1: (np.zeros(3), 0.0)})  # after N frames: ignored
    assert avg.missing() == ["box1"]
    ((name, tag_id, centre, yaw),) = avg.goals()
    assert (name, tag_id) == ("box0", 0)
    np.testing.assert_allclose(centre, [1.1, 0.0, 0.0])
    assert abs(abs(yaw) - np.pi) < 1e-9  # mean across ±π
    avg.reset()
    assert avg.missing() == ["box0", "box1"] and not avg.done
    avg.add_frame({1: (np.ones(3), 0.0), 0: (np.zeros(3), 0.0)})
    assert [g[0] for g in avg.goals()] == ["box0", "box1"]  # tags order


def test_circular_mean_and_grey():
    assert circular_mean([0.1, -0.1]) == pytest.approx(0.0)
    assert circular_mean([np.pi / 2]) == pytest.approx(np.pi / 2)
    rgb = np.array([[[255, 255, 255], [0, 0, 0], [255, 0, 0]]], np.uint8)
    np.testing.assert_array_equal(rgb_to_grey(rgb), [[255, 0, 76]])
