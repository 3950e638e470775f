"""SC core per tick: GoalPredictor.update + AssistancePolicy.assisted_velocity, vectorised vs a per-target loop.

The loop version is the straightforward transcription of the same formulas (one Python iteration per
goal and target), in two flavours: distances by numpy on each 3-vector (as the reference
implementation of [18] does, one policy object per target) and by math.dist on tuples (the fastest
pure-Python loop). Both are checked against the vectorised version before timing, so every
comparison is between equal results.
"""

import math

import numpy as np

from hybrid_sa.control.assistance import AssistancePolicy
from hybrid_sa.control.prediction import GoalPredictor, HuberCost, target_geometry

COST = HuberCost(linear=2.25, delta=0.07, constant=0.2, apply_time=0.1)
M_FAR, M_CLOSE, ROBOT_MULT, NEAR, MAX_PROB = 1.0, 1.0, 40.0, 0.02, 0.99


class LoopSharedControl:
    """Per-target Python loops over the formulas of GoalPredictor.update and AssistancePolicy."""

    def __init__(self, goals, dist=math.dist):
        self.goals = [[tuple(t) for t in g] for g in goals]
        self.log_p = [-math.log(len(goals))] * len(goals)
        self.dist = dist

    @staticmethod
    def value(d):
        if d <= COST.delta:
            return d * d * COST.linear / (2 * COST.delta) + COST.constant * d
        return (COST.linear + COST.constant) * d - COST.linear * COST.delta / 2

    @staticmethod
    def cost(d):
        return COST.linear + COST.constant if d > COST.delta else COST.linear * d / COST.delta + COST.constant

    def tick(self, x, u):
        xn = [x[i] + COST.apply_time * u[i] for i in range(3)]
        for g, targets in enumerate(self.goals):
            best_v, best_k, v_now = math.inf, 0, math.inf
            for k, t in enumerate(targets):
                v_now = min(v_now, self.value(self.dist(x, t)))
                v_next = self.value(self.dist(xn, t))
                if v_next < best_v:
                    best_v, best_k = v_next, k
            q = COST.apply_time * self.cost(self.dist(x, targets[best_k])) + best_v
            self.log_p[g] += v_now - q
        top = max(self.log_p)
        norm = top + math.log(sum(math.exp(lp - top) for lp in self.log_p))
        p = [math.exp(lp - norm) for lp in self.log_p]
        i_top = p.index(max(p))
        if len(p) > 1 and p[i_top] > MAX_PROB:
            excess = (p[i_top] - MAX_PROB) / (len(p) - 1)
            p = [MAX_PROB if i == i_top else pi + excess for i, pi in enumerate(p)]
        self.log_p = [math.log(pi) for pi in p]
        a = [0.0, 0.0, 0.0]
        for g, targets in enumerate(self.goals):
            t = min(targets, key=lambda t: self.dist(xn, t))
            d = self.dist(xn, t)
            if d == 0.0:
                continue
            gain = (M_FAR if d > COST.delta else M_CLOSE) * self.cost(d) / ROBOT_MULT * min(d / NEAR, 1.0)
            for i in range(3):
                a[i] += p[g] * gain * (t[i] - xn[i]) / d
        return p, [u[i] + a[i] / sum(p) for i in range(3)]


class VectorisedSharedControl:
    """One SC tick as the node does it: the target geometry once, then prediction and assistance."""

    def __init__(self, goals):
        self.predictor = GoalPredictor(goals, COST, MAX_PROB)
        self.policy = AssistancePolicy(goals, COST, M_FAR, M_CLOSE, ROBOT_MULT, NEAR)

    def tick(self, x, u):
        geometry = target_geometry(self.predictor.targets, x, u, COST.apply_time)
        p = self.predictor.update(x, u, 1.0, geometry)
        return p, self.policy.assisted_velocity(x, u, p, geometry)


def make_goals(n_goals, n_targets, seed=0):
    rng = np.random.default_rng(seed)
    centres = np.column_stack([rng.uniform(0.6, 1.1, n_goals), rng.uniform(-0.5, 0.5, n_goals), np.full(n_goals, 0.09)])
    return [c + rng.uniform(-0.04, 0.04, (n_targets, 3)) for c in centres]


X = np.array([0.45, 0.0, 0.2])
U = np.array([0.08, -0.05, 0.01])


def numpy_dist(a, b):
    """Distance of two 3-vectors by numpy, one call per pair (the per-target style of [18])."""
    return float(np.linalg.norm(np.subtract(a, b)))


def check_equal(goals, dist, ticks=20):
    loop, vec = LoopSharedControl(goals, dist), VectorisedSharedControl(goals)
    x = X.copy()
    for _ in range(ticks):
        p_l, v_l = loop.tick(tuple(x), tuple(U))
        p_v, v_v = vec.tick(x, U)
        np.testing.assert_allclose(p_v, p_l, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(v_v, v_l, rtol=1e-9, atol=1e-12)
        x = x + v_v / 60.0


def benchmarks():
    for n_goals, n_targets, target in (
        (2, 1, "<= 0.050 ms"),
        (10, 4, "< 16.7 ms (60 Hz tick)"),
        (100, 4, "<= 0.5 ms; >= 10x faster than a loop"),
    ):
        goals = make_goals(n_goals, n_targets)
        vec = VectorisedSharedControl(goals)
        x, xt, ut = X.copy(), tuple(X), tuple(U)
        yield (
            "SC update+action %d goals x %d targets" % (n_goals, n_targets),
            target,
            lambda vec=vec, x=x: vec.tick(x, U),
            2000,
        )
        for flavour, dist in (("numpy", numpy_dist), ("math", math.dist)):
            check_equal(goals, dist)
            loop = LoopSharedControl(goals, dist)
            yield (
                "SC %s loop %d goals x %d targets" % (flavour, n_goals, n_targets),
                "reference",
                lambda loop=loop, xt=xt, ut=ut: loop.tick(xt, ut),
                100 if n_goals == 100 else 1000,
            )
