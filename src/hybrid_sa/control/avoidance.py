"""Safe velocity by trajectory sampling over the costmap (thesis 2.3.2, eq. 2.25-2.28).

Decisions the thesis leaves open (also in docs/decisions.md, "Collision avoidance and blend"):
- samples v_min + i·(v_max − v_min)/(n − 1) (eq. 2.25-2.26 with the offset the thesis omits);
- the points of eq. 2.27 are x_o + j·t_step·v, j = 0..t_samples − 1, t_step = t_max / t_samples;
- a trajectory is discarded when one of its points is on a cell of cost >= 253 or off the map;
- u_dist of point j is its distance to the user's point j, x_o + j·t_step·v_in;
- the winner is rescaled to the planar norm of v_in (a winner with |v| < 1e-9 gives zero); zero
  when no trajectory survives.
Two additions, both for safety and fidelity to the user:
- v_in itself is one more candidate, so in free space v_ca = v_in exactly (alpha = 0, eq. 2.29)
  instead of the nearest grid sample's direction;
- the command actually sent is the rescaled one, so a candidate also needs its rescaled trajectory
  x_o + j·t_step·v·|v_in|/|v| to be safe: a slow sample that only looks safe because it is short
  cannot win and then be sped up into an obstacle.
One option, `escape_inscribed` (off by default, on in config/ca.yaml): with the gripper already on an
inscribed cell (253, e.g. after cutting a cell corner between two time points) the rule above
discards every trajectory and the robot freezes against the obstacle for good; with the option a
trajectory may run over 253 cells while it is still leaving that initial region, never over a
lethal, unknown or off-map cell, never re-entering 253 cells once out, out by its last point, and
among those only the ones that get out soonest compete by eq. 2.28 (leave first, then follow the user).
"""

from dataclasses import dataclass

import numpy as np

from hybrid_sa.control.costmap import INSCRIBED

STOP_EPS = 1e-9


@dataclass
class Evaluation:
    """Every candidate of one CA decision (for the choice and for debug markers)."""

    velocities: np.ndarray  # (N, 2) sampled (v_x, v_y), the last one v_in
    commands: np.ndarray  # (N, 2) the same rescaled to |v_in| (what would be sent)
    xy: np.ndarray  # (2, N, 2, T): axis, candidate, [sampled S (eq. 2.27), rescaled], time point
    safe: np.ndarray  # (N,) bool: both trajectories free of cells >= 253 and on the map
    cost: np.ndarray  # (N,) eq. 2.28 objective, inf where not safe
    best: int  # index of S*, -1 when none is safe
    costs: np.ndarray = (
        None  # (N, 2, T) cell costs along both trajectories (for a re-choice: hybrid_sa.control.goal_aware)
    )

    @property
    def points(self):
        """(N, T, 2) sampled trajectories S of eq. 2.27."""
        return self.xy[:, :, 0].transpose(1, 2, 0)

    @property
    def executed(self):
        """(N, T, 2) trajectories of the rescaled commands."""
        return self.xy[:, :, 1].transpose(1, 2, 0)

    @property
    def velocity(self):
        """v_safe: the chosen command, zeros when no trajectory survives."""
        return self.commands[self.best].copy() if self.best >= 0 else np.zeros(self.commands.shape[1])


def candidates(sampler, x_o, v_in, v_norm):
    """The sampled velocities and v_in, their commands rescaled to |v_in| and both trajectories (eq. 2.27):
    positions (axis, candidate, [sampled, rescaled], time point); the last candidate is v_in itself."""
    velocities = np.vstack([sampler.grid, v_in])
    commands = np.vstack([sampler.directions * v_norm, v_in])
    points = np.empty((len(x_o), len(velocities), 2, len(sampler.times)))
    points[:, :-1, 0] = sampler._grid_times + x_o[:, None, None]
    points[:, :-1, 1] = sampler._direction_times * v_norm + x_o[:, None, None]
    points[:, -1, :] = (x_o[:, None] + v_in[:, None] * sampler.times)[:, None]
    return velocities, commands, points


def surviving(costs, escape_inscribed):
    """Which candidates survive (module docstring): costs (N, 2, T) of the sampled and the rescaled trajectory."""
    if escape_inscribed and costs[0, 0, 0] == INSCRIBED:  # j = 0 is x_o for every candidate
        inside = np.logical_and.accumulate(costs == INSCRIBED, axis=2)  # the run of 253 cells from j = 0
        blocked = (costs >= INSCRIBED) & ~inside
        blocked[..., -1] = costs[..., -1] >= INSCRIBED  # out by the last point
        safe = ~np.any(blocked, axis=(1, 2))
        if safe.any():  # leave as fast as possible: the shortest run only
            run = inside.sum(axis=2).max(axis=1)
            safe &= run == run[safe].min()
        return safe
    return costs.reshape(len(costs), -1).max(axis=1) < INSCRIBED


def trajectory_cost(costs, safe, u_dist, c_scale, u_scale):
    """Eq. 2.28's objective per candidate over its sampled trajectory's cells, inf where not safe."""
    c_sum = costs[:, 0].sum(axis=1, dtype=np.int64)
    return np.where(safe, c_sum * c_scale + u_dist * u_scale, np.inf)


class SafeVelocitySampler:
    """Chooses the safe planar velocity closest to the user's among sampled trajectories (eq. 2.25-2.28)."""

    def __init__(
        self,
        v_min=(-0.2, -0.2),
        v_max=(0.2, 0.2),
        samples=(21, 21),
        t_max=1.0,
        t_samples=20,
        c_scale=1.0,
        u_scale=1.0,
        escape_inscribed=False,
    ):
        v_min, v_max = np.asarray(v_min, float).reshape(2), np.asarray(v_max, float).reshape(2)
        nx, ny = (int(n) for n in samples)
        if nx < 1 or ny < 1 or int(t_samples) < 1 or not t_max > 0:
            raise ValueError("need samples >= 1, t_samples >= 1 and t_max > 0")
        vx = np.linspace(v_min[0], v_max[0], nx)  # eq. 2.25
        vy = np.linspace(v_min[1], v_max[1], ny)  # eq. 2.26
        self.grid = np.stack(np.meshgrid(vx, vy, indexing="ij"), axis=-1).reshape(-1, 2)
        self.times = np.arange(int(t_samples)) * (t_max / int(t_samples))  # j·t_step of eq. 2.27
        speed = np.hypot(self.grid[:, 0], self.grid[:, 1])[:, None]
        self.directions = np.divide(self.grid, speed, out=np.zeros_like(self.grid), where=speed >= STOP_EPS)
        # (axis, sample, T): v·t_j and v̂·t_j of the grid, so a decision only shifts and scales them
        self._grid_times = self.grid.T[:, :, None] * self.times
        self._direction_times = self.directions.T[:, :, None] * self.times
        self.c_scale = float(c_scale)
        self.u_scale = float(u_scale)
        self.escape_inscribed = bool(escape_inscribed)

    def evaluate(self, costmap, position_xy, v_in_xy):
        """All candidates' trajectories (eq. 2.27), safety and cost (eq. 2.28) with one batched cost lookup."""
        x_o = np.asarray(position_xy, float).reshape(2)
        v_in = np.asarray(v_in_xy, float).reshape(2)
        v_norm = np.hypot(*v_in)
        velocities, commands, xy = candidates(self, x_o, v_in, v_norm)
        costs = costmap.cost_at_xy(xy[0], xy[1])  # one lookup for every candidate and time point
        safe = surviving(costs, self.escape_inscribed)
        # u_dist of point j to the user's point j (x_o + t_j·v_in) is t_j·|v − v_in|
        u_dist = np.hypot(velocities[:, 0] - v_in[0], velocities[:, 1] - v_in[1]) * self.times.sum()
        cost = trajectory_cost(costs, safe, u_dist, self.c_scale, self.u_scale)
        best = int(np.argmin(cost)) if safe.any() else -1
        return Evaluation(velocities, commands, xy, safe, cost, best, costs)

    def safe_velocity(self, costmap, position_xy, v_in_xy):
        """v_safe (eq. 2.28, rescaled to |v_in|): the planar command to send, zeros when none survives."""
        return self.evaluate(costmap, position_xy, v_in_xy).velocity
