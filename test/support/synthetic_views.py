"""Synthetic pinhole views (ray-cast with numpy) of boxes and tagged cubes on a table.

For tests and benchmarks of the perception that must run without the simulator (test-only code: the
unit tests get test/support/ on sys.path from conftest.py, rostests and benchmarks add it themselves). The camera model
(frames, K, back-projection) is hybrid_sa.perception.pinhole's.
"""

import numpy as np


def look_at(position, target, up=(0.0, 0.0, 1.0)):
    """Rotation world <- optical frame of a camera at position looking at target (image up ~ up)."""
    z = np.asarray(target, float) - np.asarray(position, float)
    z /= np.linalg.norm(z)
    x = np.cross(z, up)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def pixel_rays(K, width, height, rotation, supersample=1):
    """World-frame ray directions (optical z = 1 scaled) of every (sub)pixel: (height·s, width·s, 3)."""
    s = supersample
    u = (np.arange(width * s) + 0.5) / s - 0.5
    v = (np.arange(height * s) + 0.5) / s - 0.5
    U, V = np.meshgrid(u, v)
    rays = np.stack([(U - K[0, 2]) / K[0, 0], (V - K[1, 2]) / K[1, 1], np.ones_like(U)], axis=-1)
    return rays @ np.asarray(rotation, float).T


def box_hits(origin, rays, boxes):
    """Optical depth (ray parameter) of the first hit of each ray on axis-aligned boxes (lo, hi), inf if none."""
    best = np.full(rays.shape[:-1], np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / rays
        for lo, hi in boxes:
            t0 = (np.asarray(lo, float) - origin) * inv
            t1 = (np.asarray(hi, float) - origin) * inv
            near = np.nanmax(np.minimum(t0, t1), axis=-1)
            far = np.nanmin(np.maximum(t0, t1), axis=-1)
            hit = (near <= far) & (near > 0)
            best = np.where(hit & (near < best), near, best)
    return best


def render_depth(K, width, height, position, rotation, boxes, max_depth=4.0):
    """Depth image (metres along optical z, NaN where nothing within max_depth) of boxes [(lo, hi)]."""
    rays = pixel_rays(K, width, height, rotation)
    depth = box_hits(np.asarray(position, float), rays, boxes)
    return np.where(depth <= max_depth, depth, np.nan).astype(np.float32)


def render_tags(K, width, height, position, rotation, tags, background=170, supersample=3):
    """Grey image (uint8) and depth of tag images on planes, over a table (z = 0, grey background).

    tags: [(bitmap (n, n) uint8, centre (3,), axes (3, 3) columns = tag x (bitmap right), y (bitmap
    down), z (into the tag), side of the bitmap in metres)]; each pixel averages supersample² rays.
    """
    origin = np.asarray(position, float)
    rays = pixel_rays(K, width, height, rotation, supersample)
    grey = np.full(rays.shape[:-1], float(background))
    with np.errstate(divide="ignore", invalid="ignore"):
        depth = np.where(rays[..., 2] < 0, -origin[2] / rays[..., 2], np.inf)  # the table z = 0
        for bitmap, centre, axes, side in tags:
            axes = np.asarray(axes, float)
            normal = axes[:, 2]
            t = ((np.asarray(centre, float) - origin) @ normal) / (rays @ normal)
            p = origin + t[..., None] * rays - centre
            a, b = p @ axes[:, 0], p @ axes[:, 1]
            n = bitmap.shape[0]
            inside = (np.abs(a) < side / 2) & (np.abs(b) < side / 2) & (t > 0) & (t < depth)
            col = np.clip(((a / side + 0.5) * n).astype(int), 0, n - 1)
            row = np.clip(((b / side + 0.5) * n).astype(int), 0, n - 1)
            grey = np.where(inside, bitmap[row, col], grey)
            depth = np.where(inside, t, depth)
    s = supersample
    image = grey.reshape(height, s, width, s).mean(axis=(1, 3))
    return np.rint(image).astype(np.uint8), depth[s // 2 :: s, s // 2 :: s].astype(np.float32)
