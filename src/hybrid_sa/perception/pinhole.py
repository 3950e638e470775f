"""The pinhole camera model shared by the simulated camera and the synthetic views (ROS optical frame:
z forward, x right, y down; pixel (u, v) centres at integers)."""

import numpy as np


def intrinsics(width=640, height=480, vertical_fov_deg=58.0):
    """Pinhole K (square pixels, principal point at the image centre) from the vertical FOV."""
    f = (height / 2.0) / np.tan(np.radians(vertical_fov_deg) / 2.0)
    return np.array([[f, 0.0, (width - 1) / 2.0], [0.0, f, (height - 1) / 2.0], [0.0, 0.0, 1.0]])


def depth_to_points(depth, K):
    """Organized optical-frame cloud (H, W, 3) of a depth image: X = (u − cx)·z/fx, Y = (v − cy)·z/fy (NaN stays NaN)."""
    height, width = depth.shape
    z = np.asarray(depth, dtype=float)
    x = (np.arange(width) - K[0, 2]) / K[0, 0]
    y = (np.arange(height) - K[1, 2]) / K[1, 1]
    return np.stack([x[None, :] * z, y[:, None] * z, z], axis=-1)
