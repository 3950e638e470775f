"""OctoMap insertion and octomap_server's projection rule (hybrid_sa.perception.occupancy)."""

import numpy as np
import octomap
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hybrid_sa.perception.occupancy import (
    FREE,
    OCCUPIED,
    UNKNOWN,
    OccupancyMap,
    ProjectedMap,
    cell_centres,
    filter_cloud,
    inside_footprint,
    leaf_counts,
    project_leaves,
)

R = 0.01


def cell(pm, x, y):
    """Value of the projected map's cell containing (x, y)."""
    i, j = np.floor((np.array([x, y]) - pm.origin) / pm.resolution + 1e-9).astype(int)
    return pm.grid[j, i]


def test_leaf_overlapping_the_z_range_counts_and_one_outside_does_not():
    # range (0.02, 0.5): voxels [0.015, 0.025) and [0.495, 0.505) overlap, [0.005, 0.015) does not;
    # a leaf touching the range only at its boundary does not count (strict, as octomap_server)
    z = np.array([0.02, 0.50, 0.01, 0.005, 0.52, 0.25])
    size = np.array([R, R, R, 0.03, 0.04, R])
    assert list(leaf_counts(z, size, 0.02, 0.5)) == [True, True, False, False, False, True]
    assert list(leaf_counts([0.4], [0.8], 0.02, 0.5)) == [True]  # a big leaf spanning the range


def test_projection_rule_on_hand_made_leaves():
    centres = np.array(
        [
            [0.005, 0.005, 0.1],  # free, counts
            [0.005, 0.005, 0.3],  # occupied in the same column, counts -> 100
            [0.015, 0.005, 0.1],  # free, counts
            [0.015, 0.005, 0.9],  # occupied above the range -> ignored
            [0.025, 0.005, 0.005],  # occupied table voxel below the range -> ignored
            [0.02, 0.02, 0.2],
        ]
    )  # free 2x2 leaf, counts over its footprint
    sizes = np.array([R, R, R, R, R, 0.02])
    occupied = np.array([False, True, False, True, True, False])
    pm = project_leaves(centres, sizes, occupied, R, 0.02, 0.5)
    assert pm.grid.dtype == np.int8
    np.testing.assert_allclose(pm.origin, [0.0, 0.0])
    assert pm.grid.shape == (3, 3)  # rows y, cols x
    expected = np.array([[OCCUPIED, FREE, UNKNOWN], [UNKNOWN, FREE, FREE], [UNKNOWN, FREE, FREE]], dtype=np.int8)
    np.testing.assert_array_equal(pm.grid, expected)
    # order does not matter: occupied wins, free never overwrites
    order = np.arange(len(sizes))[::-1]
    np.testing.assert_array_equal(
        project_leaves(centres[order], sizes[order], occupied[order], R, 0.02, 0.5).grid, expected
    )


leaf_strategy = st.lists(
    st.tuples(st.integers(0, 7), st.integers(0, 7), st.integers(-3, 12), st.sampled_from([1, 2, 4]), st.booleans()),
    min_size=1,
    max_size=25,
)


@settings(max_examples=200, deadline=None)
@given(leaf_strategy)
def test_projection_matches_a_per_cell_brute_force(leaves):
    """Any leaves (cell-aligned, sizes 1/2/4 voxels): each cell is 100 if a counting occupied leaf
    covers it, else 0 if a counting free one does, else -1."""
    rows = [((i * n + n / 2) * R, (j * n + n / 2) * R, (k * n + n / 2) * R, n * R, occ) for i, j, k, n, occ in leaves]
    table = np.array(rows, dtype=float)
    min_z, max_z = 0.02, 0.07
    bounds = (0.0, 0.0, 0.32, 0.32)
    pm = project_leaves(table[:, :3], table[:, 3], table[:, 4].astype(bool), R, min_z, max_z, bounds)
    assert pm.grid.shape == (32, 32)
    for row in range(32):
        for col in range(32):
            x, y = (col + 0.5) * R, (row + 0.5) * R
            covering = [
                (occ, z, s)
                for cx, cy, z, s, occ in rows
                if abs(x - cx) < s / 2 and abs(y - cy) < s / 2 and z + s / 2 > min_z and z - s / 2 < max_z
            ]
            want = OCCUPIED if any(o for o, _, _ in covering) else FREE if covering else UNKNOWN
            assert pm.grid[row, col] == want, (row, col)


def test_filter_cloud_drops_invalid_points_transforms_and_passes_z():
    points = np.array([[0.0, 0.0, 1.0], [np.nan, 0.0, 1.0], [0.0, np.inf, 1.0], [0.1, 0.2, 2.0], [0.0, 0.0, 0.2]])
    # camera 1 m above the origin looking down: optical z -> world -z, optical x -> world -y ...
    rotation = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    world = filter_cloud(points, rotation, [0.0, 0.0, 1.0], min_z=-0.5, max_z=0.5)
    np.testing.assert_allclose(world, [[0.0, 0.0, 0.0]])  # z = -1 and z = 0.8 cut
    world = filter_cloud(points, rotation, [0.0, 0.0, 1.0])
    np.testing.assert_allclose(world, [[0.0, 0.0, 0.0], [-0.2, -0.1, -1.0], [0.0, 0.0, 0.8]])
    assert filter_cloud(np.zeros((0, 3)), np.eye(3), np.zeros(3)).shape == (0, 3)
    assert filter_cloud(np.full((5, 3), np.nan), np.eye(3), np.zeros(3)).shape == (0, 3)


def table_scene(box=((0.60, 0.80), (-0.05, 0.05), 0.30), step=0.004):
    """Points a camera at (1.5, 0, 1) sees: the table top z = 0 and a box's top and its camera-side face."""
    (x0, x1), (y0, y1), h = box
    xs, ys = np.arange(0.2, 1.2, step), np.arange(-0.4, 0.4, step)
    X, Y = np.meshgrid(xs, ys)
    table = np.stack([X, Y, np.zeros_like(X)], -1).reshape(-1, 3)
    hidden = (table[:, 0] < x1) & (table[:, 0] > x0 - 0.5) & (table[:, 1] > y0) & (table[:, 1] < y1)
    table = table[~hidden]  # roughly the shadow the box casts from the camera
    bx, by = np.meshgrid(np.arange(x0, x1, step), np.arange(y0, y1, step))
    top = np.stack([bx, by, np.full_like(bx, h)], -1).reshape(-1, 3)
    fy, fz = np.meshgrid(np.arange(y0, y1, step), np.arange(0.0, h, step))
    face = np.stack([np.full_like(fy, x1), fy, fz], -1).reshape(-1, 3)
    return np.concatenate([table, top, face]), np.array([1.5, 0.0, 1.0])


def test_octree_uses_octomap_servers_sensor_model():
    om = OccupancyMap(resolution=0.02)
    assert om.tree.getResolution() == pytest.approx(0.02)
    assert om.tree.getProbHit() == pytest.approx(0.7)
    assert om.tree.getProbMiss() == pytest.approx(0.4)
    assert om.tree.getClampingThresMin() == pytest.approx(0.12)
    assert om.tree.getClampingThresMax() == pytest.approx(0.97)


def test_inserted_scene_projects_box_occupied_table_free_and_ignores_what_is_outside_the_range():
    points, origin = table_scene()
    parked_gripper = np.array([[0.45 + dx, dy, 0.85] for dx in (0, 0.01) for dy in (0, 0.01)])
    om = OccupancyMap(resolution=R)
    om.insert(np.concatenate([points, parked_gripper]), origin)
    pm = om.project(0.02, 0.5)
    assert cell(pm, 0.70, 0.0) == OCCUPIED and cell(pm, 0.795, 0.045) == OCCUPIED  # box footprint
    assert cell(pm, 0.305, 0.3) == FREE and cell(pm, 1.0, -0.2) == FREE  # ray-cast table
    assert cell(pm, 0.455, 0.005) != OCCUPIED  # the gripper above max_z is not in the map
    assert cell(pm, 0.25, 0.3) == FREE  # ... and table cells are free, not occupied
    occupied = np.argwhere(pm.grid == OCCUPIED)
    xs = pm.origin[0] + (occupied[:, 1] + 0.5) * R
    ys = pm.origin[1] + (occupied[:, 0] + 0.5) * R
    assert xs.min() > 0.59 and xs.max() < 0.81 and ys.min() > -0.06 and ys.max() < 0.06
    assert len(occupied) >= 0.9 * 20 * 10  # nearly the whole 20 x 10 cm footprint
    # the tree's whole x-y extent, on voxel boundaries
    lo = om.tree.getMetricMin()
    np.testing.assert_allclose(pm.origin, lo[:2], atol=1e-9)


def test_projection_of_a_real_tree_matches_per_voxel_search():
    """Against the tree itself: every voxel column's value from tree.search over the z-range voxels."""
    points, origin = table_scene(step=0.02)
    om = OccupancyMap(resolution=0.02)
    om.insert(points, origin)
    min_z, max_z = 0.03, 0.33
    pm = om.project(min_z, max_z)
    k0, k1 = int(np.floor(min_z / 0.02)), int(np.ceil(max_z / 0.02))
    zs = (np.arange(k0, k1) + 0.5) * 0.02
    zs = zs[(zs + 0.01 > min_z) & (zs - 0.01 < max_z)]
    rows, cols = pm.grid.shape
    for row in range(0, rows, 3):
        for col in range(0, cols, 3):
            x, y = pm.origin + (np.array([col, row]) + 0.5) * 0.02
            values = []
            for z in zs:
                node = om.tree.search(np.array([x, y, z]))
                try:
                    values.append(om.tree.isNodeOccupied(node))
                except octomap.NullPointerException:
                    pass  # unknown voxel
            want = OCCUPIED if any(values) else FREE if values else UNKNOWN
            assert pm.grid[row, col] == want, (x, y)


def test_max_range_keeps_far_beams_free_and_empty_clouds_change_nothing():
    om = OccupancyMap(resolution=R, max_range=1.0)
    om.insert(np.zeros((0, 3)), [0, 0, 1])
    assert om.tree.size() == 0
    assert om.project(0.0, 1.0).grid.size == 0
    om.insert(np.array([[0.0, 0.0, 0.5], [2.0, 0.0, 1.0]]), [0.0, 0.0, 1.0])
    centres, sizes = om.occupied_voxels()
    assert len(centres) == 1 and np.allclose(centres[0], [0.005, 0.005, 0.505])
    node = om.tree.search(np.array([0.95, 0.0, 1.0]))
    assert not om.tree.isNodeOccupied(node)  # the far beam is free up to 1 m


def test_save_writes_a_bt_file_octomap_reads_back(tmp_path):
    points, origin = table_scene(step=0.02)
    om = OccupancyMap(resolution=0.02)
    om.insert(points, origin)
    path = str(tmp_path / "map.bt")
    assert om.save(path)
    back = octomap.OcTree(0.1)
    assert back.readBinary(path.encode())
    assert back.getResolution() == pytest.approx(0.02)
    assert back.getNumLeafNodes() == om.tree.getNumLeafNodes()
    np.testing.assert_array_equal(_wrap(back).project(0.03, 0.33).grid, om.project(0.03, 0.33).grid)


def _wrap(tree):
    om = OccupancyMap(resolution=tree.getResolution())
    om.tree = tree
    return om


def test_true_footprints_of_the_world_shapes():
    hexagon = {"shape": "hexagonal_prism", "position": [1.0, 0.0, 0.15], "radius": 0.1}
    inside = inside_footprint(hexagon, [[1.095, 0.0], [1.0, 0.085], [1.0, 0.09], [1.06, 0.075], [0.9, 0.0]])
    assert list(inside) == [True, True, False, False, True]  # vertices on x, flats (apothem 0.0866) on y
    box = {"shape": "box", "position": [0.0, 0.5, 0.1], "size": [0.2, 0.1, 0.2], "yaw": np.pi / 2}
    assert list(inside_footprint(box, [[0.0, 0.59], [0.0, 0.61], [0.04, 0.5], [0.06, 0.5]])) == [
        True,
        False,
        True,
        False,
    ]
    cylinder = {"shape": "cylinder", "position": [0.0, 0.0, 0.1], "radius": 0.05}
    assert list(inside_footprint(cylinder, [[0.03, 0.03], [0.04, 0.04]])) == [True, False]
    pm = ProjectedMap(np.zeros((2, 3), np.int8), 0.1, np.array([1.0, 2.0]))
    np.testing.assert_allclose(cell_centres(pm)[1, 2], [1.25, 2.15])
