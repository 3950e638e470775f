"""Assistance of the shared control (thesis 2.2): the assisted command v_sc = u + a and the pick rule (eq. 2.24).

a follows the first-order approximation of argmax_a Q*(b, u, a) of [18]: per target −∇_x Q at x',
per goal its best target, goals mixed by their probabilities; the gains m_far / m_close of the
thesis scale it far from (d > δ) and close to (d ≤ δ) a target (DESIGN.md "Details the thesis
leaves open").
"""
import numpy as np

from hybrid_sa.params import merge
from hybrid_sa.prediction import next_position, pad_targets

PROFILE_KEYS = ("linear", "delta", "constant", "m_far", "m_close", "attracted")


def select_profile(params):
    """The SC parameters with params["profiles"][params["profile"]] merged over the top level."""
    profiles = params.get("profiles", {})
    name = params.get("profile")
    if name not in profiles:
        raise ValueError("unknown SC profile %r (one of %s)" % (name, sorted(profiles)))
    selected = merge({k: v for k, v in params.items() if k != "profiles"}, profiles[name])
    missing = [k for k in PROFILE_KEYS if k not in selected]
    if missing:
        raise ValueError("SC profile %r lacks %s" % (name, missing))
    return selected


class AssistancePolicy:
    """v_sc from (x, u, probabilities): u plus the probability-weighted −∇Q of each goal's best target."""

    def __init__(self, goals, cost, m_far=1.0, m_close=1.0, robot_cost_multiplier=40.0, near_distance=0.02):
        if not (robot_cost_multiplier > 0.0 and near_distance > 0.0):
            raise ValueError("robot_cost_multiplier and near_distance must be > 0")
        self.targets = pad_targets(goals)
        self.cost = cost
        self.m_far = float(m_far)
        self.m_close = float(m_close)
        self.robot_cost_multiplier = float(robot_cost_multiplier)
        self.near_distance = float(near_distance)
        self._goal_index = np.arange(len(self.targets))

    def target_actions(self, x, u):
        """(G, K, 3) per-target assistance −∇_x Q at x' (unit vector to the target × c(d')), scaled and gained."""
        diff = self.targets - next_position(x, u, self.cost.apply_time)
        d = np.sqrt(np.einsum("...i,...i->...", diff, diff))
        finite = np.isfinite(d)
        d = np.where(finite, d, 0.0)  # padded targets: no action
        # magnitude of ∇V = c(d); below near_distance it fades linearly to 0 so the gripper settles
        magnitude = (self.cost.cost(d) / self.robot_cost_multiplier
                     * np.minimum(d / self.near_distance, 1.0)
                     * np.where(d > self.cost.delta, self.m_far, self.m_close))
        safe_d = np.where(d > 0.0, d, 1.0)
        return np.where(finite[..., None], diff, 0.0) * (magnitude / safe_d)[..., None], d, finite

    def action(self, x, u, probabilities):
        """Assistance a: each goal's best target (k* = argmin_k V_k(x'), eq. 2.19), mixed by p(g)."""
        actions, d, finite = self.target_actions(x, u)
        best = np.argmin(np.where(finite, d, np.inf), axis=1)  # V is increasing in d
        p = np.asarray(probabilities, dtype=float)
        return p @ actions[self._goal_index, best] / p.sum()

    def assisted_velocity(self, x, u, probabilities):
        """v_sc = u + a (thesis 2.2)."""
        return np.asarray(u, dtype=float) + self.action(x, u, probabilities)


def threshold_reached(probabilities, p_thresh):
    """Eq. 2.24: the top goal beats every other by at least p_thresh (true for a single goal)."""
    p = np.sort(np.asarray(probabilities, dtype=float))
    return len(p) > 0 and (len(p) == 1 or p[-1] >= p[-2] + p_thresh)


def clamp_speed(v, max_speed):
    """v scaled down to norm max_speed when faster (direction kept)."""
    speed = float(np.linalg.norm(v))
    return v * (max_speed / speed) if speed > max_speed else v
