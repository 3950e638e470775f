"""Simulated Kinect-like RGB-D camera (thesis 3.1): PyBullet's tiny renderer, metric depth and the
organized point cloud in camera_color_optical_frame (z forward, x right, y down; REP 103/118)."""

import numpy as np
import pybullet as p
from scipy.spatial.transform import Rotation

from hybrid_sa.perception.pinhole import depth_to_points, intrinsics

# camera_link (x forward, y left, z up) -> camera_color_optical_frame (z forward, x right, y down)
LINK_TO_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


def metric_depth(buffer, near, far):
    """Depth (m along the optical axis) from the OpenGL depth buffer d: z = far·near / (far − (far − near)·d)."""
    return far * near / (far - (far - near) * buffer)


class Camera:
    """A fixed pinhole camera at `position` looking at `target` (world YAML `camera`)."""

    def __init__(self, config):
        self.position = np.asarray(config["position"], dtype=float)
        self.target = np.asarray(config["target"], dtype=float)
        self.width, self.height = int(config["width"]), int(config["height"])
        self.near, self.far = float(config["near"]), float(config["far"])
        fov = float(config["vertical_fov_deg"])
        # square pixels: PyBullet's projection keeps the vertical FOV and scales x by the aspect
        self.K = intrinsics(self.width, self.height, fov)
        (self.fx, _, self.cx), (_, self.fy, self.cy) = self.K[:2]
        self.view = p.computeViewMatrix(self.position.tolist(), self.target.tolist(), [0.0, 0.0, 1.0])
        self.projection = p.computeProjectionMatrixFOV(fov, self.width / self.height, self.near, self.far)
        forward = self.target - self.position
        forward /= np.linalg.norm(forward)
        left = np.cross([0.0, 0.0, 1.0], forward)
        left /= np.linalg.norm(left)
        self.link_rotation = np.column_stack([forward, left, np.cross(forward, left)])

    def link_pose(self):
        """(position, quaternion xyzw) of camera_link in world."""
        return self.position, Rotation.from_matrix(self.link_rotation).as_quat()

    def optical_pose(self):
        """(position, quaternion xyzw) of camera_color_optical_frame in world."""
        return self.position, Rotation.from_matrix(self.link_rotation @ LINK_TO_OPTICAL).as_quat()

    def render(self, client):
        """(rgb (H, W, 3) uint8, depth (H, W) float32 metres, NaN where nothing is within `far`)."""
        _, _, rgba, buffer, _ = p.getCameraImage(
            self.width,
            self.height,
            self.view,
            self.projection,
            shadow=0,
            renderer=p.ER_TINY_RENDERER,
            flags=p.ER_NO_SEGMENTATION_MASK,
            physicsClientId=client,
        )
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(self.height, self.width, 4)[:, :, :3]
        buffer = np.asarray(buffer, dtype=np.float32).reshape(self.height, self.width)
        depth = metric_depth(buffer, self.near, self.far).astype(np.float32)
        depth[buffer >= 1.0 - 1e-7] = np.nan
        return np.ascontiguousarray(rgb), depth

    def points(self, depth):
        """The organized cloud (H, W, 3) float32 of a depth image, in camera_color_optical_frame."""
        return depth_to_points(depth, self.K).astype(np.float32)

    def optical_to_world(self, points):
        """Points (..., 3) from camera_color_optical_frame to world."""
        return points @ (self.link_rotation @ LINK_TO_OPTICAL).T + self.position
