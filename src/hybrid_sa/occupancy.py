"""The camera's clouds as an OctoMap and its 2D projection (thesis 2.3.1), as octomap_server does it.

Insertion: each cloud in `world` with its sensor origin, ray casting (free cells along each beam,
the end cell occupied), octomap_server's sensor model (hit 0.7, miss 0.4, clamp 0.12/0.97).
Projection (octomap_server's `projected_map`): a leaf counts when its extent overlaps the open
interval (occupancy_min_z, occupancy_max_z); an occupied leaf marks its footprint 100, a free one
marks 0 where the cell is still unknown, unseen cells stay -1. Grid cells coincide with the
finest voxels' columns (cell i spans [i·r, (i+1)·r)), over the tree's x-y extent.
"""
import collections

import numpy as np
import octomap

UNKNOWN, FREE, OCCUPIED = -1, 0, 100

ProjectedMap = collections.namedtuple("ProjectedMap", "grid resolution origin")
ProjectedMap.__doc__ = """grid int8 [row = y, col = x] (-1/0/100); origin (x, y) of cell [0, 0]'s corner."""


def filter_cloud(points, rotation, translation, min_z=-np.inf, max_z=np.inf):
    """Sensor-frame points (N, 3) -> finite world points p_w = R·p + t with min_z ≤ z ≤ max_z."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    points = points[np.all(np.isfinite(points), axis=1)]
    world = points @ np.asarray(rotation, dtype=float).T + np.asarray(translation, dtype=float)
    return world[(world[:, 2] >= min_z) & (world[:, 2] <= max_z)]


def leaf_counts(centre_z, size, min_z, max_z):
    """octomap_server's rule: a leaf counts when z + size/2 > min_z and z − size/2 < max_z."""
    half = np.asarray(size) / 2.0
    return (np.asarray(centre_z) + half > min_z) & (np.asarray(centre_z) - half < max_z)


def project_leaves(centres, sizes, occupied, resolution, min_z, max_z, bounds=None):
    """Leaves (centres (N, 3), sizes (N,), occupied (N,) bool) -> ProjectedMap by the projection rule.

    bounds (x_min, y_min, x_max, y_max) in metres, on cell boundaries; default: the leaves' extent.
    """
    centres = np.asarray(centres, dtype=float).reshape(-1, 3)
    sizes = np.asarray(sizes, dtype=float).reshape(-1)
    occupied = np.asarray(occupied, dtype=bool).reshape(-1)
    cells = np.rint(sizes / resolution).astype(np.int64)               # footprint side in cells
    corner = np.rint((centres[:, :2] - sizes[:, None] / 2.0) / resolution).astype(np.int64)
    if bounds is None:
        if len(centres) == 0:
            return ProjectedMap(np.full((0, 0), UNKNOWN, np.int8), resolution, np.zeros(2))
        lo = corner.min(axis=0)
        hi = (corner + cells[:, None]).max(axis=0)
    else:
        lo = np.rint(np.asarray(bounds[:2], dtype=float) / resolution).astype(np.int64)
        hi = np.rint(np.asarray(bounds[2:], dtype=float) / resolution).astype(np.int64)
    grid = np.full((hi[1] - lo[1], hi[0] - lo[0]), UNKNOWN, dtype=np.int8)
    counts = leaf_counts(centres[:, 2], sizes, min_z, max_z)
    # occupied after free: a cell is 100 if any counting occupied leaf covers it, whatever the order
    for value, which in ((FREE, counts & ~occupied), (OCCUPIED, counts & occupied)):
        _fill_footprints(grid, corner[which] - lo, cells[which], value)
    return ProjectedMap(grid, resolution, lo * resolution)


def _fill_footprints(grid, corner, cells, value):
    """grid[j0:j0+n, i0:i0+n] = value for each footprint (corner (i0, j0), side n), clipped to grid."""
    height, width = grid.shape
    for n in np.unique(cells):
        c = corner[cells == n]
        offsets = np.arange(n)
        ii = (c[:, 0, None, None] + offsets[None, None, :]).repeat(n, axis=1)
        jj = (c[:, 1, None, None] + offsets[None, :, None]).repeat(n, axis=2)
        inside = (ii >= 0) & (ii < width) & (jj >= 0) & (jj < height)
        grid[jj[inside], ii[inside]] = value


class OccupancyMap:
    """An octomap.OcTree with octomap_server's sensor model, ray-cast insertion and projection."""

    def __init__(self, resolution=0.01, prob_hit=0.7, prob_miss=0.4, clamp_min=0.12, clamp_max=0.97,
                 max_range=-1.0):
        self.resolution = float(resolution)
        self.max_range = float(max_range)
        self.tree = octomap.OcTree(self.resolution)
        self.tree.setProbHit(prob_hit)
        self.tree.setProbMiss(prob_miss)
        self.tree.setClampingThresMin(clamp_min)
        self.tree.setClampingThresMax(clamp_max)

    def insert(self, points_world, origin):
        """Ray-casts each beam origin -> point (world frame); beams beyond max_range (> 0) stay free."""
        points = np.ascontiguousarray(points_world, dtype=np.float64).reshape(-1, 3)
        if len(points) == 0:
            return
        self.tree.insertPointCloud(points, np.asarray(origin, dtype=np.float64), maxrange=self.max_range,
                                   lazy_eval=False, discretize=True)

    def clear_rays(self, ends, origin, stop_short):
        """Free-space updates along each beam origin -> end, stopping `stop_short` [m] before the end, whose cell
        is not marked: the rays of points the self-filter removed still clear what lies in front of the robot.
        Cells are sampled a resolution apart along each beam (octomap's own traversal visits each crossed
        cell; this may skip a corner it grazes) and each updated once per call."""
        ends = np.asarray(ends, dtype=float).reshape(-1, 3)
        origin = np.asarray(origin, dtype=float)
        if len(ends) == 0:
            return
        rays = ends - origin
        length = np.linalg.norm(rays, axis=1)
        keep = np.maximum(length - stop_short, 0.0)
        if self.max_range > 0:
            keep = np.minimum(keep, self.max_range)
        steps = np.arange(0.0, float(keep.max()) + 1e-9, self.resolution)
        frac = steps[None, :] / np.maximum(length, 1e-12)[:, None]
        along = (steps[None, :] <= keep[:, None])
        samples = (origin + frac[..., None] * rays[:, None, :])[along]
        cells = np.unique(np.floor(samples / self.resolution).astype(np.int64), axis=0)
        self.tree.updateNodes((cells + 0.5) * self.resolution, False, lazy_eval=False)

    def leaves(self, min_z=None, max_z=None):
        """All leaves (or those whose keys meet [min_z, max_z]): centres (N, 3), sizes (N,), occupied (N,)."""
        if self.tree.size() == 0:
            return np.zeros((0, 3)), np.zeros(0), np.zeros(0, dtype=bool)
        if min_z is None:
            iterator = self.tree.begin_leafs()
        else:
            lo, hi = self.tree.getMetricMin(), self.tree.getMetricMax()
            # one voxel of slack: the bbx iterator works on keys; the exact test is leaf_counts
            lo[2], hi[2] = max(lo[2], min_z - self.resolution), min(hi[2], max_z + self.resolution)
            if lo[2] > hi[2]:
                return np.zeros((0, 3)), np.zeros(0), np.zeros(0, dtype=bool)
            iterator = self.tree.begin_leafs_bbx(lo, hi)
        rows = [(it.getX(), it.getY(), it.getZ(), it.getSize(), self.tree.isNodeOccupied(it))
                for it in iterator]
        table = np.array(rows, dtype=float).reshape(-1, 5)
        return table[:, :3], table[:, 3], table[:, 4].astype(bool)

    def project(self, min_z, max_z):
        """The projected map over the tree's x-y extent (ProjectedMap)."""
        if self.tree.size() == 0:
            return ProjectedMap(np.full((0, 0), UNKNOWN, np.int8), self.resolution, np.zeros(2))
        lo, hi = self.tree.getMetricMin(), self.tree.getMetricMax()
        centres, sizes, occupied = self.leaves(min_z, max_z)
        return project_leaves(centres, sizes, occupied, self.resolution, min_z, max_z,
                              bounds=(lo[0], lo[1], hi[0], hi[1]))

    def occupied_voxels(self):
        """Occupied leaves: centres (N, 3) and sizes (N,)."""
        centres, sizes, occupied = self.leaves()
        return centres[occupied], sizes[occupied]

    def save(self, path):
        """Writes the tree as a binary .bt file (octomap's maximum-likelihood format); True on success."""
        return bool(self.tree.writeBinary(path.encode() if isinstance(path, str) else path))

    def clear(self):
        """Forgets every measurement."""
        self.tree.clear()


def cell_centres(projected):
    """World (x, y) of every cell centre of a ProjectedMap: (rows, cols, 2)."""
    rows, cols = projected.grid.shape
    i, j = np.meshgrid(np.arange(cols), np.arange(rows))
    return projected.origin + (np.stack([i, j], axis=-1) + 0.5) * projected.resolution


def inside_footprint(obstacle, xy):
    """Which points (..., 2) lie in a world obstacle's footprint (world.py shapes: box, cylinder, hexagonal_prism)."""
    xy = np.asarray(xy, dtype=float)
    yaw = float(obstacle.get("yaw", 0.0))
    c, s = np.cos(yaw), np.sin(yaw)
    d = xy - np.asarray(obstacle["position"], dtype=float)[:2]
    local = np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], axis=-1)
    if obstacle["shape"] == "box":
        half = np.asarray(obstacle["size"], dtype=float)[:2] / 2.0
        return np.all(np.abs(local) <= half, axis=-1)
    if obstacle["shape"] == "cylinder":
        return np.hypot(local[..., 0], local[..., 1]) <= obstacle["radius"]
    # hexagon with circumradius r and a vertex on local x: the apothem r·cos 30° along its 6 normals
    normals = np.stack([np.cos(np.arange(6) * np.pi / 3 + np.pi / 6), np.sin(np.arange(6) * np.pi / 3 + np.pi / 6)], -1)
    return np.all(local @ normals.T <= obstacle["radius"] * np.cos(np.pi / 6), axis=-1)
