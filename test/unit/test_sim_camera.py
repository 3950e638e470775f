"""The simulated RGB-D camera in real PyBullet: metric depth, the cloud in world coordinates, and
tag36h11 stickers that Debian's apriltag detector reads where the cubes are."""

import apriltag
import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from test_sim_world import CHAPTER3

from hybrid_sa.perception.pinhole import depth_to_points
from hybrid_sa.protocol.params import node_defaults
from hybrid_sa.sim.camera import metric_depth
from hybrid_sa.sim.simulation import Simulation


@pytest.fixture(scope="module")
def sim():
    s = Simulation("sim1_central", node_defaults("ur_control"))
    yield s
    s.close()


def frame(sim, name):
    sim.load(name)
    sim.place(sim.world["robot"]["park"])
    rgb, depth, points = sim.render()
    return rgb, depth, sim.camera.optical_to_world(points)


def test_metric_depth_inverts_the_opengl_buffer():
    near, far = 0.3, 4.0
    z = np.array([0.3, 0.5, 1.0, 2.5, 4.0])
    buffer = (far - far * near / z) / (far - near)  # OpenGL's perspective depth in [0, 1]
    np.testing.assert_allclose(metric_depth(buffer, near, far), z, rtol=1e-12)


def test_points_follow_the_pinhole_model():
    depth = np.full((5, 7), 2.0, np.float32)
    pts = depth_to_points(depth, np.array([[100.0, 0.0, 3.0], [0.0, 100.0, 2.0], [0.0, 0.0, 1.0]]))
    np.testing.assert_allclose(pts[2, 3], [0.0, 0.0, 2.0])
    np.testing.assert_allclose(pts[0, 6], [3 * 2.0 / 100, -2 * 2.0 / 100, 2.0], rtol=1e-6)


def test_optical_frame_looks_at_the_target(sim):
    cam = sim.camera
    pos, quat = cam.optical_pose()
    z_axis = Rotation.from_quat(quat).apply([0.0, 0.0, 1.0])
    to_target = (cam.target - pos) / np.linalg.norm(cam.target - pos)
    np.testing.assert_allclose(z_axis, to_target, atol=1e-9)
    assert Rotation.from_quat(quat).apply([0.0, 1.0, 0.0])[2] < 0  # image y points down


@pytest.mark.parametrize("name", ["sim1_central", "sim4"])
def test_cloud_puts_table_and_cube_tops_at_their_heights(sim, name):
    _, depth, world = frame(sim, name)
    finite = depth[np.isfinite(depth)]
    assert finite.size > 0.9 * depth.size
    assert finite.min() >= sim.camera.near and finite.max() <= sim.camera.far
    pts = world.reshape(-1, 3)
    pts = pts[np.all(np.isfinite(pts), axis=1)]

    def median_z(center, half):
        inside = np.all(np.abs(pts[:, :2] - center) < half, axis=1)
        assert inside.sum() > 20
        return np.median(pts[inside, 2])

    assert median_z((1.10, 0.0), 0.04) == pytest.approx(0.0, abs=0.01)
    for goal in sim.world["goals"]:
        top = goal["position"][2] + goal["size"] / 2.0
        assert median_z(goal["position"][:2], goal["size"] / 4.0) == pytest.approx(top, abs=0.01)
    for o in sim.world["obstacles"]:
        height = o["size"][2] if o["shape"] == "box" else o["height"]
        seen = median_z(o["position"][:2], 0.02)
        assert seen == pytest.approx(height, abs=0.01), o["name"]


@pytest.mark.parametrize("name", CHAPTER3)
def test_tags_are_detected_on_the_cubes(sim, name):
    rgb, _, _ = frame(sim, name)
    grey = (rgb.astype(float) @ [0.299, 0.587, 0.114]).astype(np.uint8)
    detections = {d["id"]: d["center"] for d in apriltag.apriltag("tag36h11").detect(grey)}
    cam = sim.camera
    view = np.linalg.inv(Rotation.from_quat(cam.optical_pose()[1]).as_matrix())
    for goal in sim.world["goals"]:
        assert goal["tag_id"] in detections, "%s: tag of %s not detected" % (name, goal["id"])
        top = goal["position"] + [0.0, 0.0, goal["size"] / 2.0]
        x, y, z = view @ (top - cam.position)
        expected = [cam.fx * x / z + cam.cx, cam.fy * y / z + cam.cy]
        np.testing.assert_allclose(detections[goal["tag_id"]], expected, atol=2.0)
