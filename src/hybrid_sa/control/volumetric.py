"""Volumetric collision avoidance (issue 19, the thesis's future work of 3.4/3.6.2): a 3D cost built from
the OctoMap itself and safe velocities sampled in (v_x, v_y, v_z), with the arm's links checked along
the predicted motion (hybrid_sa.control.arm_model).

Eq. 2.25-2.28 generalised (the planar ones in hybrid_sa.control.avoidance, same decisions):

    V^a = { v_a | v_a = v_min^a + i·(v_max^a − v_min^a)/(v_sample^a − 1), i = 0..v_sample^a − 1 },  a ∈ {x, y, z}
                                                                                     (2.25V, 2.26V, 2.26Vz)
    S = { (x, y, z) | (x, y, z) = (x_o, y_o, z_o) + j·t_step·(v_x, v_y, v_z), j = 0..t_sample − 1 }     (2.27V)
    S_s = { c_s + j·t_step·M_s·v }  for every sphere s of the arm (arm_model: ċ_s = M_s·v)           (2.27A)
    S* = argmin_S Σ_{(x,y,z) ∈ S} C(x, y, z)·c_scale + u_dist(x, y, z)·u_scale                        (2.28V)
         over the S whose points all have C < 253 (inscribed) and whose arm spheres all keep
         d(c) > r_s + arm_padding (d: distance to the nearest lethal voxel)

u_dist of point j is its distance to the user's point j; v_in itself is a candidate; the command sent is
the winner rescaled to |v_in| (3D norm) and its rescaled trajectory must be safe too; zero when nothing
survives; `escape_inscribed` as in the planar sampler (hybrid_sa.control.avoidance.surviving, shared), and for the
arm: a sphere already too close may move on while it gets no closer (VolumetricSampler.arm_clear).

3D cost (Costmap3D, costmap_2d's cost law in 3D, hybrid_sa.control.costmap.inflation_cost reused):
- Voxels from the OctoMap's leaves in the CA's z-range (octomap publishes them on octomap/leaves:
  centre, size, occupied): occupied -> lethal (254); free stays free; unknown voxels *beneath* an
  occupied voxel of their column are lethal too (decision: the camera above sees the tops of what stands
  on the table, the rest of it is occluded solid; a shelf's underside seen free stays free); other
  unknown voxels (camera shadows with nothing above them) are free, as the 2D projection makes such a
  column free once any voxel of it was seen free (octomap_server's projected_map).
- Inflation with the exact Euclidean distance to the nearest lethal voxel (scipy.ndimage), 254 at the
  obstacle, 253 within the inscribed radius, 252·exp(−k·(d − r_inscribed)) out to inflation_radius.
- Goals (grasp approach kept free from above, decision): each goal's column, its clear square (the 2D
  rule's footprint, hybrid_sa.control.goal_clearing) from the goal's bottom face up, is costed by the other
  obstacles only, so the gripper may descend into it from above and grasp; outside the column the goal's
  voxels are lethal and inflate like any obstacle, so approaching the cube from the side below its top
  is refused (the goal collisions of 3.6.2). A support under the goal (a pedestal) stays an obstacle.
- Lookups: outside the map in x/y -> 255 (unknown: unsafe for the gripper point, as in 2D); above its
  top -> free (the map's z-range ends below the parked gripper, thesis 2.3.1); below its bottom -> free:
  that is the table top the z-range cuts, as the 2D map does (the simulator's workspace box keeps the
  gripper above it), and a look-ahead that reaches down there (a 1 s trajectory descending onto a goal's
  target at 0.2 m/s) must not make the descent itself unsafe.
  Arm spheres outside the map meet nothing (d = inf): the camera maps the table, not the robot's base.
  Inside a goal column the arm, like the gripper point, sees the other obstacles only: a palm sphere
  whose 1 s look-ahead dips onto the cube while the gripper descends onto its target (the user stops
  there) must not refuse the descent; the cube's sides still count outside the column.
"""

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import distance_transform_edt

from hybrid_sa.control.avoidance import STOP_EPS, Evaluation, candidates, surviving, trajectory_cost
from hybrid_sa.control.costmap import FREE_SPACE, NO_INFORMATION, cell_distance, inflation_cost
from hybrid_sa.control.goal_aware import CandidateSpace

UNKNOWN, FREE, OCCUPIED = 0, 1, 2


class MapError(ValueError):
    """A 3D map that cannot be used (e.g. without height information); the message says why."""


def voxel_states(centres, sizes, occupied, resolution, lo, hi):
    """Leaves -> uint8 states [z, y, x] (UNKNOWN / FREE / OCCUPIED) on the grid of cells [lo, hi) (metres,
    on voxel boundaries); occupied wins where leaves overlap."""
    shape = tuple(np.rint((np.asarray(hi) - np.asarray(lo)) / resolution).astype(int)[::-1])
    states = np.full(shape, UNKNOWN, dtype=np.uint8)
    centres = np.asarray(centres, dtype=float).reshape(-1, 3)
    sizes = np.asarray(sizes, dtype=float).reshape(-1)
    occupied = np.asarray(occupied, dtype=bool).reshape(-1)
    cells = np.maximum(np.rint(sizes / resolution).astype(np.int64), 1)
    corner = np.rint((centres - sizes[:, None] / 2.0 - np.asarray(lo)) / resolution).astype(np.int64)[:, ::-1]
    for value, which in ((FREE, ~occupied), (OCCUPIED, occupied)):
        for n in np.unique(cells[which]):
            c = corner[which & (cells == n)]
            offsets = np.stack(np.meshgrid(*[np.arange(n)] * 3, indexing="ij"), axis=-1).reshape(-1, 3)
            idx = (c[:, None, :] + offsets[None]).reshape(-1, 3)
            inside = np.all((idx >= 0) & (idx < np.array(shape)), axis=1)
            states[tuple(idx[inside].T)] = value
    return states


def lethal_voxels(states):
    """Occupied voxels and the unknown ones beneath an occupied voxel of their column (module docstring)."""
    occupied = states == OCCUPIED
    above = np.logical_or.accumulate(occupied[::-1], axis=0)[::-1]  # an occupied voxel at or above
    return occupied | ((states == UNKNOWN) & above)


@dataclass
class GoalColumn:
    """A goal's grasp approach: the square (centre (x, y), side) from z_bottom up (module docstring)."""

    center: np.ndarray
    side: float
    z_bottom: float


class Costmap3D:
    """Inflated 3D costs [z, y, x] (uint8, costmap_2d values) and the distance to the nearest lethal voxel."""

    def __init__(self, costs, distance, resolution, origin):
        self.costs = np.asarray(costs, dtype=np.uint8)
        self.distance = np.asarray(distance, dtype=np.float32)
        self.resolution = float(resolution)
        self.origin = np.asarray(origin, dtype=float).reshape(3)

    @classmethod
    def from_leaves(
        cls,
        centres,
        sizes,
        occupied,
        resolution,
        min_z,
        max_z,
        inscribed_radius,
        inflation_radius,
        cost_scaling_factor,
        columns=(),
    ):
        """The inflated 3D cost of an OctoMap's leaves between min_z and max_z; MapError when it has no height."""
        centres = np.asarray(centres, dtype=float).reshape(-1, 3)
        sizes = np.asarray(sizes, dtype=float).reshape(-1)
        if len(centres) == 0 or not np.all(np.isfinite(centres)) or not np.all(sizes > 0):
            raise MapError("no leaves (or non-finite ones): nothing to build a 3D cost from")
        r = float(resolution)
        lo = np.floor((centres - sizes[:, None] / 2.0) / r + 1e-6) * r
        hi = np.ceil((centres + sizes[:, None] / 2.0) / r - 1e-6) * r
        lo, hi = lo.min(axis=0), hi.max(axis=0)
        lo[2] = max(lo[2], np.floor(min_z / r + 1e-6) * r)
        hi[2] = min(hi[2], np.ceil(max_z / r - 1e-6) * r)
        if hi[2] - lo[2] < 2 * r - 1e-9:
            raise MapError(
                "the map has no height information: its leaves span %.3f m in z within [%.2f, %.2f]"
                % (max(hi[2] - lo[2], 0.0), min_z, max_z)
            )
        states = voxel_states(centres, sizes, occupied, r, lo, hi)
        return cls.inflated(
            lethal_voxels(states), r, lo, inscribed_radius, inflation_radius, cost_scaling_factor, columns
        )

    @classmethod
    def inflated(cls, lethal, resolution, origin, inscribed_radius, inflation_radius, cost_scaling_factor, columns=()):
        """costmap_2d's inflation in 3D around the lethal voxels [z, y, x], goal columns costed by the rest."""
        lethal = np.asarray(lethal, dtype=bool)
        distance = distance_transform_edt(~lethal) if lethal.any() else np.full(lethal.shape, np.inf)
        radius = cell_distance(inflation_radius, resolution)
        to_cost = distance  # the distance the cost law (and the arm check) is applied to
        xs, ys, zs = (origin[a] + (np.arange(lethal.shape[2 - a]) + 0.5) * resolution for a in range(3))
        for column in columns:
            in_x = np.abs(xs - column.center[0]) <= column.side / 2.0
            in_y = np.abs(ys - column.center[1]) <= column.side / 2.0
            in_z = zs >= column.z_bottom
            if not (in_x.any() and in_y.any() and in_z.any()):
                continue
            # the other obstacles within the inflation radius of the column: a local transform suffices
            box = tuple(
                slice(max(0, np.flatnonzero(m)[0] - radius - 1), np.flatnonzero(m)[-1] + radius + 2)
                for m in (in_z, in_y, in_x)
            )
            inside = (in_z[:, None, None] & in_y[None, :, None] & in_x[None, None, :])[box]
            others = lethal[box] & ~inside
            local = distance_transform_edt(~others) if others.any() else np.full(others.shape, np.inf)
            to_cost = to_cost.copy() if to_cost is distance else to_cost
            to_cost[box] = np.where(inside, local, to_cost[box])
        reach = to_cost <= radius
        costs = np.full(lethal.shape, FREE_SPACE, dtype=np.uint8)
        costs[reach] = inflation_cost(to_cost[reach], resolution, inscribed_radius, cost_scaling_factor)
        return cls(costs, to_cost * resolution, resolution, origin)

    def _index(self, points):
        """(flat voxel index, in_xy, below, above) of points (3, ...) [m]; NaN counts as below: unsafe."""
        points = np.asarray(points, dtype=float)
        f = (points - self.origin.reshape((3,) + (1,) * (points.ndim - 1))) / self.resolution
        nz, ny, nx = self.costs.shape
        in_xy = (f[0] >= 0) & (f[0] < nx) & (f[1] >= 0) & (f[1] < ny)
        below, above = ~(f[2] >= 0), f[2] >= nz
        with np.errstate(invalid="ignore"):
            i = f.astype(np.intp)
        return (i[2] * ny + i[1]) * nx + i[0], in_xy, below, above

    def cost_at_xyz(self, xs, ys, zs):
        """Costs at points given as three arrays of one shape; off the map 255, above its top free."""
        return self.cost_at(np.stack(np.broadcast_arrays(xs, ys, zs)))

    def cost_at(self, points):
        """cost_at_xyz of points (3, ...): one array, as the samplers hold them."""
        flat, in_xy, below, above = self._index(points)
        out = np.asarray(self.costs.ravel().take(flat, mode="clip"))  # an array also for a single point
        out[above | below] = FREE_SPACE
        out[~in_xy] = NO_INFORMATION
        return out

    def distance_at_xyz(self, xs, ys, zs):
        """Distance [m] to the nearest lethal voxel; inf outside the map (module docstring)."""
        return self.distance_at(np.stack(np.broadcast_arrays(xs, ys, zs)))

    def distance_at(self, points):
        """distance_at_xyz of points (3, ...)."""
        flat, in_xy, below, above = self._index(points)
        out = np.asarray(self.distance.ravel().take(flat, mode="clip"))
        out[~in_xy | below | above] = np.inf
        return out


@dataclass
class VolumetricEvaluation(Evaluation):
    """Evaluation with the arm check: arm_safe[i] for the candidates checked (True where not checked)."""

    arm_safe: np.ndarray = None
    arm_checked: int = 0
    arm_tested: np.ndarray = None  # (N,) bool: the candidates checked (there arm_safe is the check's verdict)


@dataclass
class ArmMotion:
    """The arm's spheres at this tick: centres (S, 3), radii (S,), M (S, 3, 3) with ċ_s = M_s·v (eq. 2.27A)."""

    centres: np.ndarray
    radii: np.ndarray
    M: np.ndarray


class VolumetricSampler:
    """The safe 3D velocity closest to the user's, gripper point and arm checked (eq. 2.25V-2.28V)."""

    def __init__(
        self,
        v_min=(-0.2, -0.2, -0.2),
        v_max=(0.2, 0.2, 0.2),
        samples=(11, 11, 11),
        t_max=1.0,
        t_samples=20,
        c_scale=1.0,
        u_scale=1.0,
        escape_inscribed=False,
        arm_padding=0.02,
        arm_time_stride=2,
        arm_batch=64,
    ):
        v_min, v_max = np.asarray(v_min, float).reshape(3), np.asarray(v_max, float).reshape(3)
        n = [int(k) for k in samples]
        if min(n) < 1 or int(t_samples) < 1 or not t_max > 0:
            raise ValueError("need samples >= 1, t_samples >= 1 and t_max > 0")
        axes = [np.linspace(v_min[a], v_max[a], n[a]) for a in range(3)]  # eq. 2.25V, 2.26V, 2.26Vz
        self.grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
        self.times = np.arange(int(t_samples)) * (t_max / int(t_samples))
        speed = np.linalg.norm(self.grid, axis=1)[:, None]
        self.directions = np.divide(self.grid, speed, out=np.zeros_like(self.grid), where=speed >= STOP_EPS)
        self._grid_times = self.grid.T[:, :, None] * self.times
        self._direction_times = self.directions.T[:, :, None] * self.times
        self.c_scale, self.u_scale = float(c_scale), float(u_scale)
        self.escape_inscribed = bool(escape_inscribed)
        self.arm_padding = float(arm_padding)
        self.arm_times = self.times[:: max(1, int(arm_time_stride))]
        self.arm_batch = max(1, int(arm_batch))

    def evaluate(self, costmap, position, v_in, arm=None):
        """All candidates (eq. 2.27V), gripper-point safety and cost (2.28V); then the arm check (2.27A) in
        order of cost until a candidate passes: that one is S*."""
        x_o = np.asarray(position, float).reshape(3)
        v_in = np.asarray(v_in, float).reshape(3)
        v_norm = np.linalg.norm(v_in)
        velocities, commands, xyz = candidates(self, x_o, v_in, v_norm)
        costs = costmap.cost_at(xyz)
        safe = surviving(costs, self.escape_inscribed)
        u_dist = np.linalg.norm(velocities - v_in, axis=1) * self.times.sum()
        cost = trajectory_cost(costs, safe, u_dist, self.c_scale, self.u_scale)
        best, arm_safe, tested = -1, np.ones(len(velocities), dtype=bool), np.zeros(len(velocities), dtype=bool)
        if safe.any():
            if arm is None:
                best = int(np.argmin(cost))
            else:
                best, arm_safe, tested = self.first_arm_clear(costmap, arm, commands, cost)
            cost = np.where(arm_safe, cost, np.inf)
        return VolumetricEvaluation(
            velocities, commands, xyz, safe & arm_safe, cost, best, costs, arm_safe, int(tested.sum()), tested
        )

    def first_arm_clear(self, costmap, arm, commands, cost, known=None):
        """Eq. 2.27A over the finite-cost candidates in order of cost until one passes: (its index or -1,
        arm_safe (N,) with True where not checked, which were checked (N,)). The best first (free space: it
        passes), then batches of arm_batch. known (N,) int8: verdicts already had (1 clear, 0 not, -1 none),
        taken instead of checking again (a verdict depends on the command alone: arm_verdicts)."""
        order = np.argsort(cost, kind="stable")[: int(np.isfinite(cost).sum())]
        arm_safe = np.ones(len(cost), dtype=bool)
        tested = np.zeros(len(cost), dtype=bool)
        known = np.full(len(cost), -1, dtype=np.int8) if known is None else known
        now = self.arm_distances(costmap, arm)
        bounds = [0, 1] + list(range(1 + self.arm_batch, len(order), self.arm_batch)) + [len(order)]
        for start, stop in zip(bounds[:-1], bounds[1:]):
            batch = order[start:stop]
            ok = known[batch] > 0
            todo = known[batch] < 0
            if todo.any():
                ok[todo] = self.spheres_clear(costmap, arm, commands[batch[todo]], now)
            arm_safe[batch] = ok
            tested[batch] = True
            if ok.any():
                return int(batch[np.argmax(ok)]), arm_safe, tested
        return -1, arm_safe, tested

    def candidate_space(self, costmap, arm=None, evaluation=None):
        """These candidates for the goal-aware choice (hybrid_sa.control.goal_aware): this sampler, the arm check best-first;
        with `evaluation` (this sampler's, on this costmap and arm) its arm verdicts are reused (arm_verdicts)."""
        if arm is None:
            return CandidateSpace(self)

        def pick(commands, cost):
            known = None if evaluation is None else arm_verdicts(evaluation, commands)
            return self.first_arm_clear(costmap, arm, commands, cost, known)[:2]

        return CandidateSpace(self, pick)

    def arm_clear(self, costmap, arm, commands):
        """Which commands (K, 3) keep every sphere clear along c_s + t·M_s·v (eq. 2.27A) over the look-ahead.

        With escape_inscribed, a sphere already within its radius + arm_padding of an obstacle (the bounding
        spheres are conservative: it need not touch) may go on as long as it gets no closer than it is now;
        without, every candidate fails and the arm freezes there for good."""
        return self.spheres_clear(costmap, arm, commands, self.arm_distances(costmap, arm))

    def arm_distances(self, costmap, arm):
        """The spheres' distances (S,) to the nearest lethal voxel now, for escape_inscribed (None without it)."""
        return costmap.distance_at(arm.centres.T) if self.escape_inscribed else None

    def spheres_clear(self, costmap, arm, commands, now):
        """arm_clear with the spheres' distances now (arm_distances) given: each command's verdict alone."""
        rates = np.einsum("sij,kj->ksi", arm.M, commands)  # (K, S, 3)
        # c_s + t·M_s·v as (3, K, S, T), written in place: one contiguous array for the lookup
        xyz = np.multiply(
            np.moveaxis(rates, -1, 0)[..., None],
            self.arm_times,
            out=np.empty((3,) + rates.shape[:2] + self.arm_times.shape),
        )
        xyz += arm.centres.T[:, None, :, None]
        d = costmap.distance_at(xyz)
        blocked = d <= (arm.radii + self.arm_padding)[None, :, None]
        if now is not None:
            blocked &= d < now[None, :, None]
        return ~np.any(blocked, axis=(1, 2))

    def safe_velocity(self, costmap, position, v_in, arm=None):
        """v_safe (3,) to send, zeros when none survives."""
        return self.evaluate(costmap, position, v_in, arm).velocity


def arm_verdicts(evaluation, commands):
    """(N,) int8: the VolumetricEvaluation's arm verdict (1 clear, 0 not) where commands[i] is the command it
    checked, else -1 (unchecked, or another command, e.g. a re-choice's slower one, eq. G.6)."""
    same = evaluation.arm_tested & np.all(commands == evaluation.commands, axis=1)
    return np.where(same, evaluation.arm_safe.astype(np.int8), np.int8(-1))
