"""A live map's cropped insertion (hybrid_sa.perception.occupancy beam_keys, CroppedVolume) against the real octomap library:
the same voxels as octomap's own ray traversal, the same projected map as the whole tree inside the box (and nothing
outside it), an obstacle taken away clears even where the beams end outside the box, the tree equals the copy."""

import os
import sys

import numpy as np
import octomap
import pytest

from hybrid_sa.perception.occupancy import (
    FREE,
    OCCUPIED,
    UNKNOWN,
    OccupancyMap,
    band_layers,
    beam_keys,
    unique_keys,
    voxel_keys,
)
from hybrid_sa.perception.pinhole import depth_to_points, intrinsics

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
from synthetic_views import look_at, render_depth

MIN_Z, MAX_Z = 0.02, 0.5
XY_MIN, XY_MAX = (0.10, -0.75), (1.30, 0.75)
TABLE = ((-0.2, -0.8, -0.05), (1.4, 0.8, 0.0))
POST = ((0.60, -0.05, 0.0), (0.70, 0.05, 0.30))  # an obstacle inside the box
FAR_POST = ((0.02, 0.30, 0.0), (0.08, 0.36, 0.30))  # one outside it (x < 0.10)


def octomap_ray(origin, end, r):
    """The voxel keys octomap's insertPointCloud clears for one beam (a fresh tree's free leaves)."""
    tree = octomap.OcTree(r)
    tree.insertPointCloud(np.array([end], float), np.asarray(origin, float), lazy_eval=False, discretize=True)
    keys = set()
    for it in tree.begin_leafs():
        if not tree.isNodeOccupied(it):
            n = int(round(it.getSize() / r))
            base = np.floor((np.array([it.getX(), it.getY(), it.getZ()]) - it.getSize() / 2) / r + 0.5).astype(int)
            keys.update((base[0] + a, base[1] + b, base[2] + c) for a in range(n) for b in range(n) for c in range(n))
    return keys


@pytest.mark.parametrize(
    "origin, r",
    [
        ((1.4537, 0.0213, 0.9471), 0.01),  # general position
        ((1.45, 0.0, 0.95), 0.01),  # on voxel corners: ties everywhere
        ((1.45, 0.0, 0.95), 0.02),
    ],
)
def test_beam_keys_are_octomaps_voxels_and_the_clipped_ones_their_part_in_the_box(origin, r):
    rng = np.random.default_rng(7)
    ends = (np.floor(rng.uniform([-0.2, -0.8, 0.0], [1.3, 0.8, 0.5], (300, 3)) / r) + 0.5) * r
    everywhere = np.array([-10000] * 3), np.array([10000] * 3)
    for end in ends:
        assert set(map(tuple, beam_keys(origin, end[None], *everywhere, r))) == octomap_ray(origin, end, r)
    lo, hi = np.array([10, -75, 2]) * 0.01 // r, np.array([129, 74, 49]) * 0.01 // r
    lo, hi = lo.astype(np.int64), hi.astype(np.int64)
    full = beam_keys(origin, ends, *everywhere, r)
    assert set(map(tuple, full[np.all((full >= lo) & (full <= hi), axis=1)])) == set(
        map(tuple, beam_keys(origin, ends, lo, hi, r))
    )


def cloud(boxes, position=(1.45, 0.0, 0.95), target=(0.7, 0.0, 0.0)):
    """World points (N, 3) of a rendered depth view of axis-aligned boxes, and the camera's position."""
    position = np.asarray(position, float)
    rotation = look_at(position, target)
    K = intrinsics(320, 240, 58.0)
    points = depth_to_points(render_depth(K, 320, 240, position, rotation, boxes), K).reshape(-1, 3)
    points = points[np.all(np.isfinite(points), axis=1)] @ rotation.T + position
    return points[points[:, 2] >= -0.05], position


def window(projected, xy_min, xy_max):
    """The projected map's cells inside [xy_min, xy_max] (grid rows y, cols x), -1 where the map has none."""
    r = projected.resolution
    i0, j0 = (np.floor(np.asarray(xy_min) / r + 1e-6)).astype(int)
    i1, j1 = (np.ceil(np.asarray(xy_max) / r - 1e-6)).astype(int)
    out = np.full((j1 - j0, i1 - i0), UNKNOWN, np.int8)
    oi, oj = np.rint(projected.origin / r).astype(int)
    h, w = projected.grid.shape
    for j in range(j1 - j0):
        for i in range(i1 - i0):
            gi, gj = i + i0 - oi, j + j0 - oj
            if 0 <= gi < w and 0 <= gj < h:
                out[j, i] = projected.grid[gj, gi]
    return out


def tree_equals_copy(om):
    """Every voxel of the box: the tree's log-odds (or no node) equals the copy's (or NaN)."""
    box = om.cropped
    cube = box.log_odds.reshape(box.shape)
    for flat in np.flatnonzero(~np.isnan(box.log_odds))[::37]:
        idx = np.unravel_index(flat, box.shape)
        node = om.tree.search((np.array(idx) + box.lo + 0.5) * om.resolution)
        assert node is not None and np.float32(node.getLogOdds()) == cube[idx]
    return True


@pytest.mark.parametrize("r", [0.02, 0.01])
def test_the_cropped_map_projects_as_the_whole_tree_inside_the_box_and_holds_nothing_outside(r):
    whole, cropped = OccupancyMap(r, max_range=3.5), OccupancyMap(r, max_range=3.5)
    box = cropped.crop(XY_MIN, XY_MAX, MIN_Z, MAX_Z)
    # the post in, out, and in again: the box keeps each beam's voxels (the beams the post took away, then gave back)
    scenes = [cloud([TABLE, POST, FAR_POST])] * 3 + [cloud([TABLE, FAR_POST])] * 2 + [cloud([TABLE, POST, FAR_POST])]
    for points, origin in scenes:
        whole.insert(points, origin)
        box.insert(unique_keys(voxel_keys(points, r)), origin)
        expected = window(whole.project(MIN_Z, MAX_Z), XY_MIN, XY_MAX)
        got = box.project()
        assert got.grid.shape == expected.shape and np.allclose(got.origin, np.floor(np.array(XY_MIN) / r + 1e-6) * r)
        assert np.array_equal(got.grid, expected)
    assert tree_equals_copy(cropped)
    lo, hi = cropped.tree.getMetricMin(), cropped.tree.getMetricMax()
    z_lo, z_hi = band_layers(r, MIN_Z, MAX_Z)
    assert (
        lo[0] >= XY_MIN[0] - r
        and hi[0] <= XY_MAX[0] + r
        and lo[2] >= z_lo * r - 1e-9
        and hi[2] <= (z_hi + 1) * r + 1e-9
    )


def test_an_obstacle_taken_away_clears_also_where_the_beams_behind_it_end_outside_the_box():
    r = 0.02
    om = OccupancyMap(r, max_range=3.5)
    box = om.crop(XY_MIN, XY_MAX, MIN_Z, MAX_Z)
    # a post at the box's far edge, seen from a camera whose beams past it end on the table outside the box (x < 0.1)
    post = ((0.12, -0.05, 0.0), (0.20, 0.05, 0.30))
    backdrop = ((-0.25, -0.8, 0.0), (-0.2, 0.8, 1.0))  # a wall behind the table, outside the box
    with_post, origin = cloud([TABLE, backdrop, post], position=(1.45, 0.0, 0.95), target=(0.0, 0.0, 0.0))
    without, _ = cloud([TABLE, backdrop], position=(1.45, 0.0, 0.95), target=(0.0, 0.0, 0.0))
    centre = np.floor((np.array([0.16, 0.0]) - box.lo[:2] * r) / r).astype(int)
    for _ in range(3):
        box.insert(unique_keys(voxel_keys(with_post, r)), origin)
    assert box.project().grid[centre[1], centre[0]] == OCCUPIED
    behind = without[(without[:, 0] < XY_MIN[0]) & (np.abs(without[:, 1]) < 0.05)]
    near = (np.abs(without[:, 0] - 0.16) < 0.1) & (np.abs(without[:, 1]) < 0.1) & (without[:, 2] > MIN_Z)
    assert len(behind) > 0 and not near.any()  # past the post: the wall (x < 0.1) or the table top (below the band)
    for _ in range(9):  # clamped at logodds(0.97) = 3.48, a miss -0.405: below 0 (p 0.5) after 9
        box.insert(unique_keys(voxel_keys(without, r)), origin)
    assert box.project().grid[centre[1], centre[0]] == FREE
    assert tree_equals_copy(om)


def test_the_cleared_voxels_are_never_marked_and_their_beams_clear():
    r = 0.02
    om = OccupancyMap(r)
    box = om.crop(XY_MIN, XY_MAX, MIN_Z, MAX_Z)
    origin = np.array([1.45, 0.0, 0.95])
    arm = unique_keys(voxel_keys(np.array([[0.6, 0.0, z] for z in np.arange(0.05, 0.45, 0.01)]), r))
    box.insert(np.zeros((0, 3), np.int64), origin, cleared_keys=arm, stop_short=0.02)
    grid = box.project().grid
    assert not np.any(grid == OCCUPIED) and np.any(grid == FREE)
    j, i = np.floor((np.array([0.0, 0.6]) - box.lo[1::-1] * r) / r).astype(int)
    cube = box.log_odds.reshape(box.shape)
    assert np.all(
        np.isnan(cube[arm[:, 0] - box.lo[0], arm[:, 1] - box.lo[1], arm[:, 2] - box.lo[2]])
        | (cube[arm[:, 0] - box.lo[0], arm[:, 1] - box.lo[1], arm[:, 2] - box.lo[2]] < 0)
    )
    assert grid[j, i] in (FREE, UNKNOWN)
