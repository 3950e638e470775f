"""Assistance of the shared control (thesis 2.2): the assisted command v_sc = u + a and the pick rule (eq. 2.24).

a follows the first-order approximation of argmax_a Q*(b, u, a) of [18]: per target −∇_x Q at x',
per goal its best target, goals mixed by their probabilities; the gains m_far / m_close of the
thesis scale it far from (d > δ) and close to (d ≤ δ) a target (DESIGN.md "Details the thesis
leaves open").
"""
import numpy as np

from hybrid_sa.params import merge
from hybrid_sa.prediction import pad_targets, target_geometry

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

    def action(self, x, u, probabilities, geometry=None):
        """Assistance a: −∇_x Q at x' of each goal's best target (k* = argmin_k V_k(x'), eq. 2.19), mixed by p(g).

        −∇_x Q is the unit vector to the target times c(d') (= dV/dd), faded linearly to zero below
        near_distance (no jitter at the target), times m_far or m_close, over the robot cost multiplier.
        geometry: target_geometry(self.targets, x, u, apply_time) when already computed for this tick.
        """
        if geometry is None:
            geometry = target_geometry(self.targets, x, u, self.cost.apply_time)
        d = geometry.d_next_best
        magnitude = (self.cost.cost(d) * np.where(d > self.cost.delta, self.m_far, self.m_close)
                     * np.minimum(d / self.near_distance, 1.0) / self.robot_cost_multiplier)
        p = np.asarray(probabilities, dtype=float)
        return (p * magnitude / np.where(d > 0.0, d, 1.0)) @ geometry.to_best / p.sum()

    def assisted_velocity(self, x, u, probabilities, geometry=None):
        """v_sc = u + a (thesis 2.2)."""
        return np.asarray(u, dtype=float) + self.action(x, u, probabilities, geometry)


def threshold_reached(probabilities, p_thresh):
    """Eq. 2.24: the top goal beats every other by at least p_thresh (true for a single goal)."""
    p = np.sort(np.asarray(probabilities, dtype=float))
    return len(p) > 0 and (len(p) == 1 or p[-1] >= p[-2] + p_thresh)


def clamp_speed(v, max_speed):
    """v scaled down to norm max_speed when faster (direction kept)."""
    speed = float(np.linalg.norm(v))
    return v * (max_speed / speed) if speed > max_speed else v
