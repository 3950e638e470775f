"""Goal prediction of the shared control (thesis 2.1.2, eq. 2.15-2.23, 2.33).

Translation only (the thesis ignores rotation). The belief and its cap follow the reference
implementation of [18] (Javdani et al.), a decision the thesis leaves open: log-space update, logsumexp
normalisation, then the top goal capped at max_prob with the excess spread evenly over the others.

One deliberate difference from [18]'s public code (ada_assistance_policy, AssistancePolicyOneGoal): it
takes each goal's target for Q_g and for the assistance as the one of least value at the current
position x; here it is the one of least value at x' = x + u·apply_time, as eq. 2.18-2.19 write it. The
thesis is the specification where it and [18]'s code differ, and x' names the target the command heads
for, so a user who turns towards another target of the same goal is read (and assisted) towards it at
once, not only once the gripper is nearer it. V_g of eq. 2.20 stays the minimum at x, so V_g and Q_g
may refer to different targets. With one target per goal, as the goal detector publishes, the two
choices coincide.

Goals may have different numbers of targets: they are padded to one (G, K, 3) array whose unused
entries lie at infinity, so their distance and value are +inf and they are never the best target.
"""

import math
from typing import NamedTuple

import numpy as np


class HuberCost:
    """User cost of eq. 2.23 as a Huber function of the distance d to a target (after [18])."""

    def __init__(self, linear=2.25, delta=0.07, constant=0.2, apply_time=0.1):
        if not (linear >= 0.0 and delta > 0.0 and constant >= 0.0 and apply_time > 0.0):
            raise ValueError(
                "HuberCost needs linear >= 0, delta > 0, constant >= 0, apply_time > 0; got "
                "%r, %r, %r, %r" % (linear, delta, constant, apply_time)
            )
        self.linear = float(linear)
        self.delta = float(delta)
        self.constant = float(constant)
        self.apply_time = float(apply_time)
        self._far_slope = self.linear + self.constant
        self._near_slope = self.linear / self.delta

    def cost(self, d):
        """Step cost c(d) of eq. 2.23: linear+constant far (d > δ), linear·d/δ + constant near; also dV/dd."""
        return self._near_slope * np.minimum(d, self.delta) + self.constant  # one expression, both branches

    def value(self, d):
        """V(d) (eq. 2.20's V_k): d²·linear/(2δ) + constant·d for d ≤ δ, else (linear+constant)·d − linear·δ/2."""
        # the near parabola up to δ, then its tangent: one expression, both branches
        near = np.minimum(d, self.delta)
        far = np.maximum(d - self.delta, 0.0)
        return (0.5 * self._near_slope * near + self.constant) * near + self._far_slope * far

    def qvalue(self, d_now, d_next):
        """Q (eq. 2.18's Q_k) = apply_time·c(d_now) + V(d_next): one step of cost, then the value at x'."""
        return self.apply_time * self.cost(d_now) + self.value(d_next)


def pad_targets(goals):
    """Targets per goal (lists of 3-vectors) -> (G, K, 3) array, missing entries at +inf (never chosen)."""
    goals = [np.asarray(t, dtype=float).reshape(-1, 3) for t in goals]
    if any(len(t) == 0 for t in goals):
        raise ValueError("every goal needs at least one target")
    targets = np.full((len(goals), max((len(t) for t in goals), default=1), 3), np.inf)
    for g, t in enumerate(goals):
        targets[g, : len(t)] = t
    return targets


def target_distances(targets, positions):
    """Distances (..., G, K) from each position (..., 3) to every target of a padded (G, K, 3) array."""
    diff = targets - np.asarray(positions, dtype=float)[..., None, None, :]
    return np.sqrt(np.einsum("...i,...i->...", diff, diff))


class TargetGeometry(NamedTuple):
    """Where the targets are from x and x' for one command; shared by prediction and assistance."""

    d_now: np.ndarray  # (G, K) distances from x to every target (padding: +inf)
    best: np.ndarray  # (G,) k* = argmin_k V_k(x') (eq. 2.19); V is increasing in d
    d_now_best: np.ndarray  # (G,) distance from x to target k*
    d_next_best: np.ndarray  # (G,) distance from x' to target k*
    to_best: np.ndarray  # (G, 3) target k* − x'


def target_geometry(targets, x, u, apply_time):
    """TargetGeometry of the padded (G, K, 3) targets for position x and command u, x' = x + u·apply_time."""
    x = np.asarray(x, dtype=float)
    diff = targets - np.array([x, x + apply_time * np.asarray(u, dtype=float)])[:, None, None, :]
    d_now, d_next = np.sqrt(np.einsum("...i,...i->...", diff, diff))
    best = np.argmin(d_next, axis=1)
    goals = np.arange(len(targets))
    return TargetGeometry(d_now, best, d_now[goals, best], d_next[goals, best], diff[1, goals, best])


def logsumexp(a):
    """log Σ exp(a), stable (eq. 2.16's normaliser in log space)."""
    top = a.max()
    return top + np.log(np.exp(a - top).sum())


def cap_probabilities(log_p, max_prob):
    """Normalised log belief with its top goal capped at max_prob, the excess spread evenly over the others."""
    top = int(np.argmax(log_p))
    if len(log_p) < 2 or log_p[top] <= math.log(max_prob):
        return log_p
    p = np.exp(log_p)
    p += (p[top] - max_prob) / (len(p) - 1)
    p[top] = max_prob
    return np.log(p)


class GoalPredictor:
    """Belief over goals from user commands: eq. 2.15-2.20 with the approximation 2.17, weighted by eq. 2.33."""

    def __init__(self, goals, cost, max_prob=0.99):
        if not 0.0 < max_prob <= 1.0:
            raise ValueError("max_prob must be in (0, 1], got %r" % (max_prob,))
        self.targets = pad_targets(goals)
        if len(self.targets) == 0:
            raise ValueError("GoalPredictor needs at least one goal")
        self.cost = cost
        self.max_prob = float(max_prob)
        self.reset()

    def reset(self):
        """Uniform belief (the prior p(g) of eq. 2.16)."""
        self.log_probabilities = np.full(len(self.targets), -np.log(len(self.targets)))

    @property
    def probabilities(self):
        """p(g | ξ) per goal, sums to 1 (eq. 2.16)."""
        return np.exp(self.log_probabilities)

    def values_and_qvalues(self, x, u, geometry=None):
        """(V_g(x), Q_g(x, u)) per goal: V_g = min_k V_k(x) (2.20), Q_g = Q_k* with k* = argmin_k V_k(x') (2.18-2.19).

        geometry: target_geometry(self.targets, x, u, apply_time) when already computed for this tick.
        """
        if geometry is None:
            geometry = target_geometry(self.targets, x, u, self.cost.apply_time)
        return (
            self.cost.value(geometry.d_now.min(axis=1)),
            self.cost.qvalue(geometry.d_now_best, geometry.d_next_best),
        )

    def update(self, x, u, w_sc=1.0, geometry=None):
        """One command: log p_g += w_sc·(V_g(x) − Q_g(x, u)) (eq. 2.17, 2.33), normalise, cap; the new p."""
        values, qvalues = self.values_and_qvalues(x, u, geometry)
        log_p = self.log_probabilities + w_sc * (values - qvalues)
        self.log_probabilities = cap_probabilities(log_p - logsumexp(log_p), self.max_prob)
        return self.probabilities

    def best_targets(self, x):
        """Index k of the best target of each goal at x: argmin_k V_k(x) (eq. 2.20)."""
        return np.argmin(target_distances(self.targets, x), axis=1)


def goal_problems(ids, poses, targets):
    """Why each goal is unusable (None when fine): no targets, duplicate id, non-finite pose or target.

    ids: goal ids; poses: (7,) position + quaternion per goal; targets: (K, 7) per goal. The first
    goal with an id is kept, later ones with the same id are rejected.
    """
    problems, seen = [], set()
    for goal_id, pose, goal_targets in zip(ids, poses, targets):
        goal_targets = np.asarray(goal_targets, dtype=float).reshape(-1, 7)
        if not goal_id:
            problems.append("empty id")
        elif goal_id in seen:
            problems.append("duplicate id %r" % goal_id)
        elif len(goal_targets) == 0:
            problems.append("goal %r has no targets" % goal_id)
        elif not np.all(np.isfinite(pose)):
            problems.append("goal %r has a non-finite pose" % goal_id)
        elif not np.all(np.isfinite(goal_targets)):
            problems.append("goal %r has a non-finite target pose" % goal_id)
        else:
            problems.append(None)
        seen.add(goal_id)
    return problems
