"""Assistance of the shared control (thesis 2.2): the assisted command v_sc = u + a, the pick rule (eq. 2.24)
and SharedControl, one trial of the SC node without ROS.

a follows the first-order approximation of argmax_a Q*(b, u, a) of [18]: per target −∇_x Q at x',
per goal its best target, goals mixed by their probabilities; the gains m_far / m_close of the
thesis scale it far from (d > δ) and close to (d ≤ δ) a target (a detail the thesis leaves open).
The best target is k* = argmin_k V_k(x') of eq. 2.19, where [18]'s public code takes the one nearest the
current position x: a deliberate difference, argued in hybrid_sa.control.prediction (the same target as the
belief's Q_g; with one target per goal the two coincide).
"""

import numpy as np

from hybrid_sa.control.prediction import GoalPredictor, HuberCost, pad_targets, target_geometry
from hybrid_sa.protocol.param_schema import Params
from hybrid_sa.protocol.validation import clamp_speed

PROFILE_KEYS = ("linear", "delta", "constant", "m_far", "m_close", "attracted")


def select_profile(params):
    """The SC parameters (param_schema.Params) with the profile in use, params.profiles[params.profile], over the
    top level."""
    profiles, name = params.profiles, params.profile
    if name not in profiles:
        raise ValueError("unknown SC profile %r (one of %s)" % (name, sorted(profiles)))
    selected = Params(dict({k: v for k, v in params.items() if k != "profiles"}, **dict(profiles[name].items())))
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
        magnitude = (
            self.cost.cost(d)
            * np.where(d > self.cost.delta, self.m_far, self.m_close)
            * np.minimum(d / self.near_distance, 1.0)
            / self.robot_cost_multiplier
        )
        p = np.asarray(probabilities, dtype=float)
        return (p * magnitude / np.where(d > 0.0, d, 1.0)) @ geometry.to_best / p.sum()

    def assisted_velocity(self, x, u, probabilities, geometry=None):
        """v_sc = u + a (thesis 2.2)."""
        return np.asarray(u, dtype=float) + self.action(x, u, probabilities, geometry)


def threshold_reached(probabilities, p_thresh):
    """Eq. 2.24: the top goal beats every other by at least p_thresh (true for a single goal)."""
    p = np.sort(np.asarray(probabilities, dtype=float))
    return len(p) > 0 and (len(p) == 1 or p[-1] >= p[-2] + p_thresh)


class SharedControl:
    """One trial of the SC (thesis 2.2): belief update, assisted command, and the pick at most once.

    params: an SC profile as select_profile gives it (the keys of config/sc.yaml).
    """

    def __init__(self, goals, params):
        p = params
        self.cost = HuberCost(p.linear, p.delta, p.constant, p.apply_time)
        self.predictor = GoalPredictor(goals, self.cost, p.max_prob)
        self.policy = AssistancePolicy(goals, self.cost, p.m_far, p.m_close, p.robot_cost_multiplier, p.near_distance)
        self.attracted = bool(p.attracted)
        self.max_speed = float(p.max_speed)
        self.threshold_enabled = bool(p.threshold_enabled)
        self.p_thresh = float(p.p_thresh)
        self.reset()

    def reset(self):
        """A new trial: uniform belief, no held command, no pick yet."""
        self.predictor.reset()
        self.last_command = np.zeros(3)
        self.picked = False

    def drop_command(self):
        """Forget the held command ("always attracted"), e.g. after a rejected input."""
        self.last_command = np.zeros(3)

    def step(self, x, u, w_sc=1.0):
        """v_sc of this tick, after the belief update with (x, u, w_sc) (eq. 2.17, 2.33).

        "always attracted": u = 0 acts as the last non-zero command (zero before the first one), and
        v_sc = u + a every tick. "not attracted": u = 0 gives v_sc = 0 (the belief still sees u = 0).
        v_sc is scaled down below max_speed (validation.clamp_speed's margin).
        """
        u = np.asarray(u, dtype=float)
        moving = bool(np.any(u != 0.0))
        if self.attracted:
            if moving:
                self.last_command = u
            else:
                u = self.last_command
        geometry = target_geometry(self.predictor.targets, x, u, self.cost.apply_time)
        p = self.predictor.update(x, u, w_sc, geometry)
        if not (moving or self.attracted):
            return np.zeros(3)
        return clamp_speed(self.policy.assisted_velocity(x, u, p, geometry), self.max_speed)

    def pick(self, x, requested=False):
        """(goal, target, reason) of the most probable goal's best target at x, at most once per trial:
        when eq. 2.24 holds (if threshold_enabled) or when requested (the user's pick); else None."""
        p = self.predictor.probabilities
        by_threshold = self.threshold_enabled and threshold_reached(p, self.p_thresh)
        if self.picked or not (by_threshold or requested):
            return None
        self.picked = True
        g = int(np.argmax(p))
        return g, int(self.predictor.best_targets(x)[g]), "threshold eq. 2.24" if by_threshold else "user pick"
