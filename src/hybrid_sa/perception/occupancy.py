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
    cells = np.rint(sizes / resolution).astype(np.int64)  # footprint side in cells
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

    def __init__(self, resolution=0.01, prob_hit=0.7, prob_miss=0.4, clamp_min=0.12, clamp_max=0.97, max_range=-1.0):
        self.resolution = float(resolution)
        self.max_range = float(max_range)
        self.tree = octomap.OcTree(self.resolution)
        self.tree.setProbHit(prob_hit)
        self.tree.setProbMiss(prob_miss)
        self.tree.setClampingThresMin(clamp_min)
        self.tree.setClampingThresMax(clamp_max)
        self.cropped = None  # a live map's box (crop()); insert() and project() never read it

    def insert(self, points_world, origin):
        """Ray-casts each beam origin -> point (world frame); beams beyond max_range (> 0) stay free."""
        points = np.ascontiguousarray(points_world, dtype=np.float64).reshape(-1, 3)
        if len(points) == 0:
            return
        self.tree.insertPointCloud(
            points, np.asarray(origin, dtype=np.float64), maxrange=self.max_range, lazy_eval=False, discretize=True
        )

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
        along = steps[None, :] <= keep[:, None]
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
        rows = [(it.getX(), it.getY(), it.getZ(), it.getSize(), self.tree.isNodeOccupied(it)) for it in iterator]
        table = np.array(rows, dtype=float).reshape(-1, 5)
        return table[:, :3], table[:, 3], table[:, 4].astype(bool)

    def project(self, min_z, max_z):
        """The projected map over the tree's x-y extent (ProjectedMap)."""
        if self.tree.size() == 0:
            return ProjectedMap(np.full((0, 0), UNKNOWN, np.int8), self.resolution, np.zeros(2))
        lo, hi = self.tree.getMetricMin(), self.tree.getMetricMax()
        centres, sizes, occupied = self.leaves(min_z, max_z)
        return project_leaves(
            centres, sizes, occupied, self.resolution, min_z, max_z, bounds=(lo[0], lo[1], hi[0], hi[1])
        )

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
        if self.cropped is not None:
            self.cropped.clear()

    def crop(self, xy_min, xy_max, min_z, max_z):
        """From now on a live map: insert_cropped() / project_cropped() on that box only (CroppedVolume)."""
        self.cropped = CroppedVolume(self, xy_min, xy_max, min_z, max_z)
        return self.cropped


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


# --- live map, cropped insertion (issue 33, the 100 ms budget) --------------------------------------------------
# The projected map reads only the voxels overlapping the occupancy z-band, and the CA only the cells its gripper
# can reach plus the inflation radius. A live map may therefore limit each cloud's updates to that box: every beam
# is clipped to it (the part of a beam inside the box clears there, wherever the beam ends), hits count inside it.


def voxel_keys(points, resolution):
    """Integer voxel keys (N, 3) of world points, floor(p / r) with p rounded to float32 as octomap's point3d is."""
    p = np.asarray(points, float).reshape(-1, 3).astype(np.float32)
    return np.floor(np.multiply(p, 1.0 / resolution, dtype=np.float64)).astype(np.int64)


def unique_keys(keys):
    """The distinct rows of integer keys (N, 3), in no set order (a dense mark when their box is small, else a sort).
    Column by column: numpy's reductions and broadcasts along axis 0 of an (N, 3) array are 10x slower."""
    keys = np.asarray(keys, np.int64).reshape(-1, 3)
    if len(keys) == 0:
        return keys
    cols = [keys[:, a] for a in range(3)]
    lo = [int(c.min()) for c in cols]
    span = [int(c.max()) - m + 1 for c, m in zip(cols, lo)]
    if span[0] * span[1] * span[2] > 1 << 25:
        return np.unique(keys, axis=0)
    mark = np.zeros(span[0] * span[1] * span[2], bool)
    mark[((cols[0] - lo[0]) * span[1] + (cols[1] - lo[1])) * span[2] + (cols[2] - lo[2])] = True
    flat = np.flatnonzero(mark)
    return np.column_stack(
        [flat // (span[1] * span[2]) + lo[0], (flat // span[2]) % span[1] + lo[1], flat % span[2] + lo[2]]
    )


def band_layers(resolution, min_z, max_z):
    """(k_lo, k_hi): the z keys of the finest voxels that count in the projection (leaf_counts), inclusive."""
    k = np.arange(int(np.floor(min_z / resolution)) - 1, int(np.ceil(max_z / resolution)) + 1)
    k = k[leaf_counts((k + 0.5) * resolution, resolution, min_z, max_z)]
    return int(k[0]), int(k[-1])


def _f32(x):
    """x rounded to float32 (as octomap's point3d holds it), as float64."""
    return np.asarray(x, np.float64).astype(np.float32).astype(np.float64)


def _crossing(beams, axis, ray, entered):
    """octomap's DDA parameter (distance along its float direction) at which each beam enters voxel `entered` along
    `axis`: tMax starts at the origin voxel's border and grows by tDelta a voxel (computeRayKeys' arithmetic)."""
    k0, tmax0, tdelta = beams
    return tmax0[ray, axis] + (np.abs(entered - k0[axis]) - 1) * tdelta[ray, axis]


def _voxel_at(beams, t, axis, other, ray, first, last, step, x):
    """The beams' key along `other` at their crossings t along `axis`: from the position x there, then checked
    against the crossings along `other` (on a tie the higher axis steps first, as octomap's DDA), so that the cells
    follow one another as octomap's traversal visits them."""
    s, f, g = step[ray, other], first[ray, other], last[ray, other]
    k = np.clip(np.where(s < 0, np.ceil(x) - 1, np.floor(x)).astype(np.int64), np.minimum(f, g), np.maximum(f, g))
    moving = s != 0
    with np.errstate(invalid="ignore"):
        t_in = _crossing(beams, other, ray, k)
        late = moving & (k != f) & ((t_in > t) | ((t_in == t) & (other < axis)))
        k = np.where(late, k - s, k)
        t_next = _crossing(beams, other, ray, k + s)
        early = moving & (k != g) & ((t_next < t) | ((t_next == t) & (other > axis)))
    return np.where(early, k + s, k)


def beam_voxels(origin, ends, lo, hi, resolution, drop_end=True, owners=False):
    """Flat indices (M,) into the key box lo..hi (x-major, z fastest) of the voxels each beam origin -> end (N, 3) crosses inside the key box lo..hi (inclusive), as
    octomap's computeRayKeys visits them (the end's voxel excluded, unless drop_end is False: the caller marks it
    occupied anyway); a voxel may repeat across beams. owners: also each voxel's beam (index into ends).

    Vectorised: each beam is clipped to the box (slabs), and each crossing of a voxel plane inside it enters one
    voxel, ordered by octomap's own DDA parameters (float direction, tMax/tDelta). A beam whose voxels are all
    outside the box costs nothing beyond its clipping."""
    r = float(resolution)
    o = _f32(np.asarray(origin, float).reshape(3))
    e = _f32(np.asarray(ends, float).reshape(-1, 3))
    if len(e) == 0:
        return (np.zeros(0, np.int64),) * 2 if owners else np.zeros(0, np.int64)
    lo, hi = np.asarray(lo, np.int64), np.asarray(hi, np.int64)
    d = e - o
    # clipped to the box grown by a voxel: a beam's entry voxel, found from its position on a face, may be off by one
    # where a voxel plane meets that face; the grown layer takes that, and is dropped at the end
    box_lo, box_hi = (lo - 1) * r, (hi + 2) * r
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (box_lo - o) / d, (box_hi - o) / d
    parallel = d == 0
    inside_slab = (o >= box_lo) & (o < box_hi)
    t_in = np.where(parallel, np.where(inside_slab, -np.inf, np.inf), np.minimum(t1, t2)).max(axis=1)
    t_out = np.where(parallel, np.where(inside_slab, np.inf, -np.inf), np.maximum(t1, t2)).min(axis=1)
    t_in, t_out = np.maximum(t_in, 0.0), np.minimum(t_out, 1.0)
    k0 = np.floor(o * (1.0 / r)).astype(np.int64)
    end_key = np.floor(e * (1.0 / r)).astype(np.int64)
    keep = (t_in < t_out) & np.any(end_key != k0, axis=1)
    d, t_in, t_out, end_key = d[keep], t_in[keep], t_out[keep], end_key[keep]
    step = np.sign(d).astype(np.int64)
    # octomap: direction = (end - origin) in float, normalised by its float length; tMax from the origin voxel's
    # border (its centre plus a float half voxel), tDelta = r / |direction|
    dv = d.astype(np.float32)
    length = np.sqrt((dv * dv).sum(axis=1, dtype=np.float32).astype(np.float64)).astype(np.float32)
    unit = _f32(dv.astype(np.float64) / length[:, None].astype(np.float64))
    border = (k0 + 0.5) * r + _f32(step * r * 0.5)
    with np.errstate(divide="ignore", invalid="ignore"):
        beams = (k0, (border - o) / unit, r / np.abs(unit))
    x_in, x_out = (o + t_in[:, None] * d) / r, (o + t_out[:, None] * d) / r
    # the voxel a coordinate lies in just after t_in / just before t_out, seen along the beam's direction
    first = np.where(step < 0, np.ceil(x_in) - 1, np.floor(x_in)).astype(np.int64)
    first = np.where((t_in == 0.0)[:, None], k0, first)
    last = np.where(step > 0, np.ceil(x_out) - 1, np.floor(x_out)).astype(np.int64)
    first, last = np.clip(first, lo - 1, hi + 1), np.clip(last, lo - 1, hi + 1)
    # flat indices into the box (x-major, z fastest) and whether each voxel lies in the box (not its grown layer)
    shape = hi - lo + 1
    stride = np.array([shape[1] * shape[2], shape[2], 1], np.int64)

    def place(flat, inside, k, axis):
        """Adds key k's part of the flat index; clears `inside` where k leaves the box."""
        rel = k - lo[axis]
        flat += rel * stride[axis]
        inside &= rel.view(np.uint64) < np.uint64(shape[axis])

    flat0, inside0 = np.zeros(len(d), np.int64), np.ones(len(d), bool)
    for axis in range(3):
        place(flat0, inside0, first[:, axis], axis)
    flats, insides, owner_parts = [flat0], [inside0], [np.arange(len(d))]
    for axis in range(3):
        n = np.abs(last[:, axis] - first[:, axis])
        if not n.any():
            continue
        ray = np.repeat(np.arange(len(d)), n)
        j = np.arange(len(ray)) - np.repeat(np.cumsum(n) - n, n) + 1  # 1..n within each beam
        entered = first[:, axis][ray] + step[:, axis][ray] * j
        t = _crossing(beams, axis, ray, entered)
        flat, inside = np.zeros(len(ray), np.int64), np.ones(len(ray), bool)
        place(flat, inside, entered, axis)
        for other in {0, 1, 2} - {axis}:
            # the position there, from octomap's parameter t along its unit direction; within 1e-6 voxel of a plane
            # (octomap's planes sit 1e-8 voxel off the exact ones: its float half voxel) the crossings decide
            x = (o[other] + t * unit[:, other][ray]) / r
            k = np.floor(x)
            frac = x - k
            k = k.astype(np.int64)
            near = np.flatnonzero((frac < 1e-6) | (frac > 1.0 - 1e-6))
            if len(near):
                k[near] = _voxel_at(beams, t[near], axis, other, ray[near], first, last, step, x[near])
            place(flat, inside, k, other)
        flats.append(flat)
        insides.append(inside)
        owner_parts.append(ray)
    flat, inside, owner = np.concatenate(flats), np.concatenate(insides), np.concatenate(owner_parts)
    if drop_end:
        end_flat, end_inside = np.zeros(len(d), np.int64), np.ones(len(d), bool)
        for axis in range(3):
            place(end_flat, end_inside, end_key[:, axis], axis)
        inside &= flat != np.where(end_inside, end_flat, -1)[owner]
    return (flat[inside], np.flatnonzero(keep)[owner[inside]]) if owners else flat[inside]


def _encode(keys):
    """One int64 per voxel key (each axis within +-2^20 voxels)."""
    k = np.asarray(keys, np.int64) + (1 << 20)
    return (k[:, 0] << 42) | (k[:, 1] << 21) | k[:, 2]


def _ranges(starts, lengths):
    """arange(s, s + n) for each (s, n), concatenated."""
    lengths = np.asarray(lengths, np.int64)
    total = int(lengths.sum())
    if total == 0:
        return np.zeros(0, np.int64)
    return np.repeat(np.asarray(starts, np.int64) - (np.cumsum(lengths) - lengths), lengths) + np.arange(total)


def beam_keys(origin, ends, lo, hi, resolution, drop_end=True):
    """Keys (M, 3) of beam_voxels(): the voxels each beam origin -> end crosses in the key box lo..hi."""
    lo, hi = np.asarray(lo, np.int64), np.asarray(hi, np.int64)
    shape = hi - lo + 1
    flat = beam_voxels(origin, ends, lo, hi, resolution, drop_end)
    return np.column_stack([flat // (shape[1] * shape[2]), (flat // shape[2]) % shape[1], flat % shape[2]]) + lo


class CroppedVolume:
    """A live map's box (the costmap's x-y bounds, the voxel layers the projection counts) and a dense copy of the
    tree's log-odds there. insert() updates the octree through octomap's own updateNode (its hit/miss log-odds and
    clamping: octomap's occupancy model) for every voxel of the box a beam crosses or ends in, once per cloud,
    occupied before free (as insertPointCloud); the copy applies octomap's arithmetic (float32 add, clamp) beside it,
    so a voxel already clamped, which octomap's updateNode would leave as it is, is skipped without a call, and the
    projection reads the copy. Only the box is updated: the tree holds nothing outside it."""

    MAX_VOXELS = 1 << 26  # 256 MB of float32: a box this large is a misconfiguration, not a costmap
    CHUNK = 2048  # beams traversed at once (measured: 2-3x faster at 1 cm than all at once)

    def __init__(self, occupancy_map, xy_min, xy_max, min_z, max_z):
        self.map = occupancy_map
        r = occupancy_map.resolution
        z_lo, z_hi = band_layers(r, min_z, max_z)
        # key box: every voxel meeting [xy_min, xy_max] (the small slack keeps a bound on a voxel face exact)
        self.lo = np.array([int(np.floor(v / r + 1e-6)) for v in xy_min] + [z_lo], np.int64)
        self.hi = np.array([int(np.ceil(v / r - 1e-6)) - 1 for v in xy_max] + [z_hi], np.int64)
        self.shape = tuple(int(v) for v in self.hi - self.lo + 1)
        if min(self.shape) < 1 or np.prod(self.shape) > self.MAX_VOXELS:
            raise ValueError(
                "octomap crop: box %s..%s m at %.3f m is %s voxels (at least 1 and at most %d)"
                % (list(xy_min), list(xy_max), r, self.shape, self.MAX_VOXELS)
            )
        tree = occupancy_map.tree
        self.hit, self.miss = np.float32(tree.getProbHitLog()), np.float32(tree.getProbMissLog())
        self.clamp_min, self.clamp_max = (
            np.float32(tree.getClampingThresMinLog()),
            np.float32(tree.getClampingThresMaxLog()),
        )
        self.threshold = np.float32(tree.getOccupancyThresLog())
        self.log_odds = np.full(int(np.prod(self.shape)), np.nan, np.float32)  # NaN: unknown (no node)
        self._beams = None  # the current hit beams: origin, end codes, their voxels' runs, counts (_mark_hits)

    def clear(self):
        """Forgets every measurement (with the tree's clear)."""
        self.log_odds[:] = np.nan
        self._beams = None

    def _flat(self, keys):
        rel = keys - self.lo
        return (rel[:, 0] * self.shape[1] + rel[:, 1]) * self.shape[2] + rel[:, 2]

    def _inside(self, keys):
        return np.all((keys >= self.lo) & (keys <= self.hi), axis=1)

    def insert(self, hit_keys, origin, cleared_keys=None, stop_short=0.0):
        """One cloud, as voxel keys (N, 3) (one per voxel, as insertPointCloud's discretize): beams origin -> each hit
        voxel's centre (beyond max_range: cut there, free only), and origin -> each cleared voxel's centre stopping
        `stop_short` [m] before it (free only: the self-filter's points). Returns the number of tree updates."""
        r, max_range = self.map.resolution, self.map.max_range
        origin = _f32(np.asarray(origin, float).reshape(3))
        hits = np.asarray(hit_keys, np.int64).reshape(-1, 3)
        ends = [(hits + 0.5) * r]
        if max_range > 0:
            ray = ends[0] - origin
            length = np.linalg.norm(ray, axis=1)
            far = length > max_range
            ends[0][far] = origin + ray[far] * (max_range / length[far])[:, None]
            hits = hits[~far]
        if cleared_keys is not None and len(cleared_keys):
            ray = (np.asarray(cleared_keys, np.int64).reshape(-1, 3) + 0.5) * r - origin
            length = np.linalg.norm(ray, axis=1)
            keep = np.maximum(length - stop_short, 0.0)
            if max_range > 0:
                keep = np.minimum(keep, max_range)
            ends.append(origin + ray * (keep / np.maximum(length, 1e-12))[:, None])
        free = np.zeros(len(self.log_odds), bool)
        if max_range > 0:  # the beams cut at max_range end in a voxel they do not clear
            ends = [ends[0][~far], ends[0][far]] + ends[1:]
        # a hit's own voxel is marked occupied below, which takes it out of the free ones: no need to drop it here
        self._mark_hits(free, origin, hits, ends[0])
        if len(ends) > 1:
            self._mark(free, origin, np.concatenate(ends[1:]), drop_end=True)
        occupied = np.unique(self._flat(hits[self._inside(hits)]))
        free[occupied] = False  # a voxel a beam ends in is occupied, not free (insertPointCloud)
        return self._update(np.flatnonzero(free), False) + self._update(occupied, True)

    def _mark(self, free, origin, ends, drop_end):
        """free[voxel] = True for every box voxel the beams cross, a chunk of beams at a time (its arrays stay in the
        cache: at 1 cm a cloud's beams cross 2 M voxels)."""
        for i in range(0, len(ends), self.CHUNK):
            free[beam_voxels(origin, ends[i : i + self.CHUNK], self.lo, self.hi, self.map.resolution, drop_end)] = True

    def _mark_hits(self, free, origin, keys, ends):
        """_mark() for the hit beams (to voxel centres `ends`, keys (N, 3)), traversing only the beams the last cloud
        did not have: a beam's voxels depend only on the origin and its end voxel, so the box keeps each beam's voxels
        and how many of the current beams cross each voxel; a cloud removes the beams it lost, adds its new ones, and
        a voxel is crossed when its count is positive. The same voxels as traversing every beam; with the camera still
        (a fixed camera; a scene changing where the arm moves) most beams are kept, not traversed."""
        codes, first = np.unique(_encode(keys), return_index=True)
        ends = ends[first]
        c = self._beams
        if c is None or c["origin"] != origin.tobytes():
            c = self._beams = {
                "origin": origin.tobytes(),
                "codes": np.zeros(0, np.int64),
                "start": np.zeros(0, np.int64),
                "length": np.zeros(0, np.int64),
                "flat": np.zeros(0, np.int32),
                "count": np.zeros(len(self.log_odds), np.int32),
            }
        if len(c["codes"]):
            pos = np.minimum(np.searchsorted(c["codes"], codes), len(c["codes"]) - 1)
            seen = c["codes"][pos] == codes
        else:
            pos, seen = np.zeros(len(codes), np.int64), np.zeros(len(codes), bool)
        kept = np.zeros(len(c["codes"]), bool)
        kept[pos[seen]] = True
        lost = np.flatnonzero(~kept)
        if len(lost):
            gone = c["flat"][_ranges(c["start"][lost], c["length"][lost])]
            c["count"] -= np.bincount(gone, minlength=len(c["count"])).astype(np.int32)
        new = np.flatnonzero(~seen)
        runs, lengths = [], []
        for i in range(0, len(new), self.CHUNK):
            part = new[i : i + self.CHUNK]
            flat, owner = beam_voxels(origin, ends[part], self.lo, self.hi, self.map.resolution, False, owners=True)
            order = np.argsort(owner.astype(np.int16), kind="stable")  # a radix sort: owner < CHUNK
            runs.append(flat[order].astype(np.int32))
            lengths.append(np.bincount(owner, minlength=len(part)))
        if runs:
            added = np.concatenate(runs)
            c["count"] += np.bincount(added, minlength=len(c["count"])).astype(np.int32)
            lengths = np.concatenate(lengths)
            start_new = len(c["flat"]) + np.cumsum(lengths) - lengths
            c["flat"] = np.concatenate([c["flat"], added])
        else:
            lengths, start_new = np.zeros(0, np.int64), np.zeros(0, np.int64)
        # the beams now: the kept ones (their runs where they are) and the new ones, by code
        old = np.flatnonzero(kept)
        all_codes = np.concatenate([c["codes"][old], codes[new]])
        order = np.argsort(all_codes, kind="stable")
        c["codes"] = all_codes[order]
        c["start"] = np.concatenate([c["start"][old], start_new])[order]
        c["length"] = np.concatenate([c["length"][old], lengths])[order]
        if len(c["flat"]) > 2 * int(c["length"].sum()) + (1 << 16):  # lost beams' runs: compact the store
            c["flat"] = c["flat"][_ranges(c["start"], c["length"])]
            c["start"] = np.cumsum(c["length"]) - c["length"]
        np.logical_or(free, c["count"] > 0, out=free)

    def _update(self, flat, occupied):
        """octomap's updateNode on these voxels of the box, and the same log-odds arithmetic on the copy."""
        value = self.log_odds[flat]
        known = ~np.isnan(value)
        at_clamp = known & ((value >= self.clamp_max) if occupied else (value <= self.clamp_min))
        flat, value, known = flat[~at_clamp], value[~at_clamp], known[~at_clamp]
        value = np.where(known, value, np.float32(0.0)) + (self.hit if occupied else self.miss)
        value = np.where(
            value < self.clamp_min, self.clamp_min, np.where(value > self.clamp_max, self.clamp_max, value)
        )
        self.log_odds[flat] = value
        if len(flat):
            z = flat % self.shape[2]
            y = (flat // self.shape[2]) % self.shape[1]
            x = flat // (self.shape[1] * self.shape[2])
            r = self.map.resolution
            # as tuples of floats: the binding's loop indexes rows of an array 2x slower
            centres = zip(
                ((x + self.lo[0] + 0.5) * r).tolist(),
                ((y + self.lo[1] + 0.5) * r).tolist(),
                ((z + self.lo[2] + 0.5) * r).tolist(),
            )
            self.map.tree.updateNodes(list(centres), bool(occupied), lazy_eval=False)
        return len(flat)

    def project(self):
        """The projected map of the box (ProjectedMap): from the copy, by the projection rule (every voxel of the box
        counts: the box holds only the layers that do)."""
        cube = self.log_odds.reshape(self.shape)
        occupied = (cube >= self.threshold).any(axis=2)  # NaN compares false: unknown is not occupied
        known = (~np.isnan(cube)).any(axis=2)
        grid = np.where(occupied, OCCUPIED, np.where(known, FREE, UNKNOWN)).astype(np.int8).T
        return ProjectedMap(np.ascontiguousarray(grid), self.map.resolution, self.lo[:2] * self.map.resolution)
