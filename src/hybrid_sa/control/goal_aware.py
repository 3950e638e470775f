"""Goal-aware collision avoidance of the `hybrid_goal` architecture (beyond the thesis; issue 18).

Why. The thesis's CA (eq. 2.25-2.28) knows only the user's command v_in. In front of a wall it
keeps the safe candidate nearest v_in: with the user's error pointing away from the passage it
slides the wrong way (sim3), aimed at the goal through a block it stops (sim4), and the blend then
hands the robot to it (w_ca -> 1, eq. 2.30) so the SC's knowledge of the goal is thrown away. The
thesis's conclusion asks for "an additional policy to coordinate movements". Here the SC's belief
informs the CA, inside the thesis's structure (SC and CA in parallel on v_in, the blend of eq.
2.29-2.32 unchanged, w_sc back into the belief by eq. 2.33):

    D_g(c) = geodesic distance [m] from cell c to goal g's cell through the cells of cost < 253,
             8-connected (steps res, res*sqrt(2)); inf where g cannot be reached         (G.1)
    D_g(c) = D_g(c') + |c - c'|  on a cell of cost >= 253, c' its nearest cell of cost < 253 (G.1')
    n_g    = the step from x_o's cell to its 8-neighbour of least D_g: where the way to g starts
             (the steps of two goals agree when they are less than 90 deg apart)           (G.2)
    g_u    = argmax_g  v_in . e_g(x_o) / (|v_in| |e_g|),  e_g = goal_g - x_o (plane):
             the goal the user's command points at now (none on a tie)                     (G.3)
    w      = sum_g p_g [n_g . n_gu > 0]:  the belief that the user's way starts where the way
             to g_u does (g_u's own p, plus every goal reached by way of the same side)    (G.3')
    x^g_j  = the point at arc length |v_in| * t_j along the descent of D_gu from x_o (cell to
             8-neighbour of least D_gu, from x_o through the cells' centres), held at its end:
             the way to g_u at the user's speed; in 3D with the user's own z               (G.4)
    S*_G   = argmin_S  c_scale * sum_j cost(x_j)
                       + u_scale * [ (1 - w) sum_j |x_j - x^u_j| + w sum_j |x_j - x^g_j| ]
             over safe S (x_j the points of the command actually sent, eq. G.6; x^u_j the user's
             trajectory of eq. 2.28): eq. 2.28 with the user's trajectory replaced, in belief
             weight w, by the way to the goal the user points at. Applied only when v_in's own
             trajectory is not among eq. 2.28's best and the goal term informs (w > 0, D_gu(x_o)
             finite); else the thesis's S*                                                 (G.5)
    v_S    = v * min(1, |v_in| / |v|):  the command sent for the sampled v of S, safe when its own
             trajectory x_o + j*t_step*v_S is; x_j of eq. G.5 are its points               (G.6)

Argument.
- Side of an obstacle by the goal (G.1, G.4): D is the distance around obstacles, not through them,
  so its descent from x_o is the shortest way to g_u round every obstacle, through the passages the
  gripper fits (the CA's own inflated costmap); this is the "goal distance" of base_local_planner's
  trajectory scoring (DWA). In front of a wall x^g runs along it to the gap and into it.
- What the user's command means (G.5): eq. 2.28 keeps the safe candidate nearest the user's own
  trajectory. Where that trajectory runs into a wall the user aims at a goal behind it, so the
  trajectory the command stands for is the way to that goal at the commanded speed; the belief says
  how sure that reading is (w), and eq. 2.28's distance becomes the w-weighted mix of the distances
  to the two. Same units, the thesis's one scale u_scale for both, no new gain; with w = 0 it is
  eq. 2.28. No numeric value was tuned, but the equations themselves were revised after failures on
  the worlds the suites score it on (below).
- Why not progress against the literal command (the first version, session 5: u_scale * w * sum_j
  (D_gu(x_j) - D_gu(x_o)) added to eq. 2.28's objective): where the way turns away from v_in by more
  than ~120 deg (a gap on the other goal's side, the gripper at its mouth), a slide along the way
  deviates from v_in by about 2 |v_in| t_j per point and gains at most |v_in| t_j, while a stop
  deviates by |v_in| t_j and gains nothing; with the cell costs of a narrow mouth the stop won and the
  gripper waited there to the time-out (9 of 240 generated trials; gen00 box0: 4 cm short of the gap).
  Measured against x^g the stop deviates by the whole way and a slide along it by almost nothing.
- The user stays in charge:
  * (G.5) where the thesis's CA leaves v_in alone (free space, a safe v_in that eq. 2.28 keeps),
    v_ca = v_in exactly: hybrid_goal's output is hybrid's there;
  * (G.3) only the goal the user's command points at now gives the direction, so the CA never pulls
    towards a goal the user is not aiming at, whatever the belief says: a belief of 0.5/0.5 (or one
    sure of the other goal) never steers into a side the user did not choose; a user who turns to the
    other goal turns the help with them at that tick, and the belief (eq. 2.33) follows;
  * (G.3') the belief sets how strongly: by the probability of every goal whose way starts on the
    same side as g_u's. In sim4 (a passage per goal) that is p of g_u alone; in sim3 (one passage to
    both goals) it is 1, however unsure the SC is between the goals, since both lie the same way. A
    goal the belief is sure of but the user does not aim at adds nothing when its way differs, so a
    stale belief cannot hold back a user who changed goals.
- Speed (G.6): the thesis sends every winner at |v_in|, so every candidate is a straight line of
  |v_in|*t_max (0.1 m at the user's 0.1 m/s); at the mouth of a passage whose band of centre
  positions is a few cm wide no such line fits and eq. 2.28's stop wins (sim4: the gripper waits at
  the corner of the central block; measured in both the kinematic loop and the simulator). A local
  planner slows down there instead (base_local_planner samples speeds for this): hybrid_goal sends a
  sample at its own speed up to |v_in|, never faster, with the trajectory it actually drives checked.
  This applies only where (G.5) re-chooses: the CA intervenes and the goal term informs. Without the
  goal term a slower sample straight on is always nearer v_in than any way round (u_dist (1-s)|v_in|),
  so the gripper would creep ever slower towards an obstacle instead of stopping, sliding or (in 3D)
  passing over it as the thesis's CA does.
- Safety is the thesis's: only trajectories eq. 2.27/2.28 keeps as safe compete (escape_inscribed
  included); the goal term only re-orders them. Where D_gu is not finite at x_o (g_u behind a gap
  the gripper does not fit, or off the map) there is no way to follow and the thesis's choice stands.
  On an inscribed cell (escape_inscribed) eq. G.1' lets the goal choose among the quickest ways out.
- The blend is eq. 2.29-2.32 as in `hybrid`: alpha is measured between v_in and v_ca, so a CA that
  takes the robot towards the passage against the user's literal command counts as intervening (w_ca
  high, the SC's straight pull into the wall not mixed in) and freezes the belief as eq. 2.33 says
  (the motion is then not the user's).
Design worlds and held-out worlds (from the git history). The equations were revised after trials
on the very worlds suite `passages` scores them on, so those worlds measure the design that was fitted
to them, not a held-out test:
- dfead60, the first G.1-G.5 (progress against the literal command, weighted by the confidence in one
  goal): argued from the hybrid's failures in sim3 (outward errors) and sim4 in suites thesis and
  physical. The mirrors and gen00-gen23 (hybrid_sa.campaigns.passages, seed 18) were written in the same commit.
- b4ca7c5, G.6 (slower samples): sim4's passage mouth, in the simulator and a kinematic loop.
- f0cf150, G.5 keeps the thesis's answer whenever v_in is among eq. 2.28's best; the commit names no
  world. 85b99ae regenerated gen00-gen23 with a stricter goal separation (eq. 3.3's bound >= 3 epsilon),
  a rule; whether any trial on the first gen worlds came before it, the history does not say.
- bac1696, G.3' (every goal whose way starts on g_u's side): sim3's outward errors in the simulator.
  A reduced `passages` run on this code (physical protocol; sim1-sim4 and the mirrors at errors -2, 0, 2,
  gen00-gen19 at error 0) showed gen00 box0 stopping at its gap's mouth.
- a538ea8, the goal term only where it informs (w > 0, D finite): the volumetric CA in front of the
  gapless wall of test/rostest/ca/ca_volumetric.test.
- Run at 53893ef: hybrid_goal on every world of suite `passages` (sim1_central, sim1_side, sim3, sim4,
  sim3_mirror, sim4_mirror, gen00-gen23; both protocols, every error, the switching users); suite
  `volumetric` (sim1_central, sim3, wall_over, forearm_post, cube_top) ran hybrid_goal at baa24a6.
- 274a7d1, G.4-G.5 as above (distance to the way instead of progress), after that run's gap-mouth
  time-outs in gen00, gen05, gen11, gen12 and gen20. The last change of the equations: f5d4711, 664c36e
  and 8b064f8 are speed-ups recorded as making bitwise the same choices, f78409d merges two lookups of
  the same cell.
Held out: none. Every world of suites `passages` and `volumetric` had been run with hybrid_goal before
274a7d1 froze the design; no world has met it only afterwards. A held-out test needs worlds made after
the freeze, e.g. `make_passage_worlds --seed <other than 18> --out DIR` (the generator's rules have not
changed since 85b99ae); hybrid_sa.campaigns.passages_report reports worlds outside DESIGN_WORLDS apart.

Known limit: the CA sees the belief of the previous tick (the SC publishes it after its v_sc); in a
batch of trials the first tick after a reset may see the last belief of the trial before, which
cannot matter at a start in free space, where (G.5) gives v_in.
"""

import dataclasses
import functools

import numpy as np
from scipy.ndimage import distance_transform_edt
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from hybrid_sa.control.costmap import INSCRIBED

# (row, col) steps of the 8-connected grid, each undirected edge once
NEIGHBOUR_STEPS = ((0, 1), (1, 0), (1, 1), (1, -1))


def geodesic_distance(traversable, resolution, source_rc):
    """Eq. G.1: (rows, cols) distance [m] from cell source_rc through traversable cells; inf elsewhere."""
    traversable = np.asarray(traversable, bool)
    rows, cols = traversable.shape
    r, c = source_rc
    out = np.full((rows, cols), np.inf)
    if not (0 <= r < rows and 0 <= c < cols and traversable[r, c]):
        return out
    index = np.arange(rows * cols).reshape(rows, cols)
    heads, tails, lengths = [], [], []
    for dr, dc in NEIGHBOUR_STEPS:
        c0, c1 = max(0, -dc), cols - max(0, dc)
        a = (slice(0, rows - dr), slice(c0, c1))
        b = (slice(dr, rows), slice(c0 + dc, c1 + dc))
        ok = traversable[a] & traversable[b]
        heads.append(index[a][ok])
        tails.append(index[b][ok])
        lengths.append(np.full(int(ok.sum()), resolution * np.hypot(dr, dc)))
    graph = coo_matrix(
        (np.concatenate(lengths), (np.concatenate(heads), np.concatenate(tails))), shape=(rows * cols, rows * cols)
    ).tocsr()
    return dijkstra(graph, directed=False, indices=r * cols + c).reshape(rows, cols)


def goal_distance_fields(costmap, goals_xy):
    """Eq. G.1 for every goal: (G, rows, cols) over the cells a gripper centre may occupy (cost < 253),
    extended to the other cells as the field at the nearest such cell plus the straight way to it (eq. G.1'),
    so that a gripper already on an inscribed cell (escape_inscribed) still knows which way out leads on."""
    traversable = costmap.costs < INSCRIBED
    fields = []
    if not traversable.any():
        return np.full((len(np.reshape(goals_xy, (-1, 2))), *costmap.shape), np.inf)
    way, (near_r, near_c) = distance_transform_edt(~traversable, return_indices=True)
    for xy in np.reshape(np.asarray(goals_xy, float), (-1, 2)):
        col, row = np.floor((xy - costmap.origin) / costmap.resolution).astype(int)
        field = geodesic_distance(traversable, costmap.resolution, (row, col))
        fields.append(field[near_r, near_c] + way * costmap.resolution)
    return np.array(fields).reshape(-1, *costmap.shape)


def descent_steps(fields):
    """Eq. G.2 at every cell: (G, rows, cols, 2) integer (x, y) steps (-1, 0 or 1 each) to the cell's 8-neighbour
    of least D_g (the first in row-major order on a tie); zero where no neighbour is lower (at the goal, or
    unreachable). Integers: n_g . n_gu has no rounding."""
    _, rows, cols = fields.shape
    steps = np.array([(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if dr or dc])
    padded = np.pad(fields, ((0, 0), (1, 1), (1, 1)), constant_values=np.inf)
    around = np.stack([padded[:, 1 + dr : 1 + dr + rows, 1 + dc : 1 + dc + cols] for dr, dc in steps], axis=-1)
    best = np.argmin(around, axis=-1)
    descends = np.take_along_axis(around, best[..., None], axis=-1)[..., 0] < fields
    return np.where(descends[..., None], steps[best][..., ::-1], 0)


def user_goal(position_xy, v_in_xy, goals_xy, tie=1e-9):
    """Eq. G.3: index of the goal v_in points at most nearly (cosine of the planar angle); -1 on a tie or
    with no command."""
    v = np.asarray(v_in_xy, float)
    e = np.reshape(np.asarray(goals_xy, float), (-1, 2)) - np.asarray(position_xy, float)
    norms = np.hypot(e[:, 0], e[:, 1]) * np.hypot(*v)
    if len(e) == 0 or not np.hypot(*v) > 0:
        return -1
    cosine = np.divide(e @ v, norms, out=np.full(len(e), -np.inf), where=norms > 0)
    order = np.argsort(cosine)[::-1]
    if len(e) > 1 and cosine[order[0]] - cosine[order[1]] < tie:
        return -1
    return int(order[0])


@dataclasses.dataclass
class CandidateSpace:
    """Where GoalAwareAvoidance re-chooses: the sampler of the Evaluation (times, c_scale, u_scale) and
    pick(commands, cost) -> (index or -1, acceptable (N,)): the first candidate in order of cost that a further
    check accepts (the volumetric arm check), or None (the lowest cost wins)."""

    sampler: object
    pick: object = None


class GoalAwareAvoidance:
    """Eq. G.1-G.6 over one costmap and its goals: re-chooses among the candidates of an Evaluation of `sampler`."""

    def __init__(self, costmap, goal_ids, goals_xy, sampler):
        self.costmap = costmap
        self.goal_ids = list(goal_ids)
        self.goals_xy = np.reshape(np.asarray(goals_xy, float), (-1, 2))
        self.fields = goal_distance_fields(costmap, self.goals_xy)
        self.steps = descent_steps(self.fields)  # eq. G.2 at every cell, for G.3' and the descent of G.4
        self.sampler = sampler

    def weight(self, belief, x_o, goal):
        """Eq. G.3' from a {goal id: p} belief (goals it lacks: p = 0; no belief: 0) for the user's goal."""
        p = np.array([belief.get(g, 0.0) for g in self.goal_ids], float) if belief else np.zeros(len(self.goal_ids))
        if not p.sum() > 0:
            return 0.0
        cell = self._cell(x_o)
        n = self.steps[(slice(None), *cell)] if cell else np.zeros((len(p), 2), int)
        same_way = n @ n[goal] > 0
        same_way[goal] = True
        return float(p[same_way].sum() / p.sum())

    def way(self, goal, x_o, times, speed):
        """Eq. G.4: (T, 2) points x^g_j at arc length speed * t_j along the descent of D_goal from x_o (held at
        its end: the goal's cell, or where D stops falling); None where D_goal(x_o) is not finite."""
        cell = self._cell(x_o)
        if cell is None or not np.isfinite(self.fields[(goal, *cell)]):
            return None
        res, wanted = self.costmap.resolution, speed * times[-1]
        # k steps are at least (k - 1/2) res long (x_o to a neighbour's centre, then centre to centre): count steps
        # reach `wanted`, twice as many if rounding says otherwise; D falls at each step, so no cell comes twice
        limit = self.fields[goal].size
        count = int(min(wanted / res, limit)) + 2 if wanted > 0 else 0
        while True:
            cells = self.descent(goal, cell, count)
            path = np.vstack([np.asarray(x_o, float), self.costmap.origin + (cells + 0.5) * res])
            arc = np.r_[0.0, np.cumsum(np.hypot(*np.diff(path, axis=0).T))]
            if count == 0 or len(cells) < count or arc[-1] >= wanted:  # no walk, its end, or far enough
                break
            count *= 2
        far = np.flatnonzero(arc >= wanted)  # the walk stops at the first point as far as wanted along it
        if len(far):
            path, arc = path[: far[0] + 1], arc[: far[0] + 1]
        s = np.minimum(speed * np.asarray(times), arc[-1])
        return np.stack([np.interp(s, arc, path[:, 0]), np.interp(s, arc, path[:, 1])], axis=-1)

    def descent(self, goal, cell, count):
        """Eq. G.4's walk: (K, 2) integer (col, row) of up to `count` cells after `cell` (row, col), each the 8-neighbour
        of least D_goal of the one before (eq. G.2); fewer where D stops falling (the goal's cell, or unreachable)."""
        steps, (r, c), cells = self.steps[goal], cell, []
        while len(cells) < count:
            dc, dr = steps.item(r, c, 0), steps.item(r, c, 1)
            if not (dc or dr):
                break
            r, c = r + dr, c + dc  # a neighbour of lower, finite D: on the map
            cells.append((c, r))
        return np.array(cells, dtype=int).reshape(-1, 2)

    def _cell(self, xy):
        """(row, col) of the cell holding xy; None off the map."""
        col, row = np.floor((np.asarray(xy, float) - self.costmap.origin) / self.costmap.resolution).astype(int)
        rows, cols = self.costmap.shape
        return (row, col) if 0 <= row < rows and 0 <= col < cols else None

    def planar(self):
        """The thesis's candidates: the planar sampler, nothing more to check."""
        return CandidateSpace(self.sampler)

    def sent(self, evaluation, space):
        """Eq. G.6: (commands, safe, sampled (N,): the candidates sent at their sampled speed, whose trajectory is
        S itself, else the rescaled one; cell term c_scale * sum of costs (N,), user distance [m] (N,) of eq. 2.28)
        with every candidate sent at its sampled speed capped at |v_in|; the thesis's own (rescaled) candidates
        while escaping an inscribed cell. The cell costs are the Evaluation's own: both trajectories were looked
        up there."""
        costs = evaluation.costs[:, 0]  # (N, T) along the sampled S (eq. 2.27)
        v = evaluation.velocities
        v_in = v[-1]
        u_dist = norm(v - v_in) * space.sampler.times.sum()
        cells = costs.sum(axis=1, dtype=np.int64) * space.sampler.c_scale
        if costs[0, 0] >= INSCRIBED:  # on an inscribed cell: escape_inscribed's rule
            return evaluation.commands, evaluation.safe, np.zeros(len(v), dtype=bool), cells, u_dist
        slower = norm(v) <= norm(v_in)
        commands = np.where(slower[:, None], v, evaluation.commands)
        safe = np.where(slower[:, None], costs, evaluation.costs[:, 1]).max(axis=1) < INSCRIBED
        return commands, safe, slower, cells, u_dist

    def choose(self, evaluation, belief, space=None):
        """Eq. G.5-G.6: the Evaluation re-chosen (the same object when the thesis's choice stands: v_in kept).

        Over the planar candidates by default; the volumetric CA passes its CandidateSpace (3D sampler, the
        arm check best-first over the re-chosen order). The way stays planar (G.1-G.4 on the CA's 2D costmap;
        z of x^g is the user's): the 2D projection blocks what any height blocks, so a wall the 3D CA may pass
        over leaves D infinite behind it and the thesis's choice stands."""
        user = len(evaluation.velocities) - 1  # the last candidate is v_in itself
        if not np.any(evaluation.velocities[user]) or (
            evaluation.safe[user] and evaluation.cost[user] <= evaluation.cost[evaluation.best]
        ):
            return evaluation  # v_in is (one of) eq. 2.28's best: the thesis's answer
        x_o = evaluation.points[user, 0, :2]
        g = user_goal(x_o, evaluation.velocities[user][:2], self.goals_xy)
        weight = self.weight(belief, x_o, g) if g >= 0 else 0.0
        if weight == 0.0:
            return evaluation  # no goal term: the thesis's answer
        space = space or self.planar()
        commands, safe, sampled, cells, u_user = self.sent(evaluation, space)
        if not safe.any():
            return evaluation
        way = self.way(g, x_o, space.sampler.times, norm(evaluation.velocities[user]))
        if way is None:
            return evaluation  # the goal unreachable on the map: no information
        reference = evaluation.xy[:, user, 0].copy()  # the user's trajectory x^u_j (eq. 2.27); in 3D its z is kept
        reference[:2] = way.T
        rows = np.flatnonzero(safe)  # only safe candidates compete: the distance of those alone
        u_goal = goal_distance(evaluation.xy, sampled, rows, reference)
        cost = np.full(len(safe), np.inf)
        cost[rows] = cells[rows] + space.sampler.u_scale * ((1 - weight) * u_user[rows] + weight * u_goal)
        if space.pick is None:
            return dataclasses.replace(evaluation, commands=commands, safe=safe, cost=cost, best=int(np.argmin(cost)))
        best, acceptable = space.pick(commands, cost)
        if best < 0:
            return evaluation  # nothing re-chosen passes (the arm): the thesis's answer
        return dataclasses.replace(
            evaluation, commands=commands, safe=safe & acceptable, cost=np.where(acceptable, cost, np.inf), best=best
        )


def goal_distance(xy, sampled, rows, reference):
    """Eq. G.5's sum_j |x_j - x^g_j| (K,) for the candidates `rows` of an Evaluation's xy (D, N, 2, T): x_j on the
    sampled trajectory where `sampled`, else on the rescaled one (eq. G.6); reference (D, T) the x^g_j."""
    dims, n, _, times = xy.shape
    which = 2 * rows + np.where(sampled[rows], 0, 1)  # rows of xy as (D, N * 2, T): [sampled, rescaled] per candidate
    offsets = xy.reshape(dims, 2 * n, times).take(which, axis=1)  # (D, K, T), one gather
    offsets -= reference[:, None, :]
    return norm(offsets, axis=0).sum(axis=1)


def norm(v, axis=-1):
    """|v| of vectors along axis (the last: (..., D)) by nested hypot (for D = 2 exactly np.hypot, as the planar
    sampler computes it)."""
    return functools.reduce(np.hypot, np.moveaxis(np.asarray(v, float), axis, 0))
