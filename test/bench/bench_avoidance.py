"""CA core per tick (SafeVelocitySampler, 21x21 samples x 20 time points), inflation of a full map, blend.

Two loop versions of the same formula, both checked against the vectorised sampler before timing so
every comparison is between equal results: one Python iteration per trajectory with numpy on that
trajectory's 20 points (Costmap2D.cost_at per trajectory), and a pure-Python one with a scalar cost
lookup per point (the fastest loop). The issue's targets: one CA
decision median <= 1 ms on a 2 m x 2 m map at 1 cm and >= 20x faster than the loop; the blend
<= 20 us; the 60 Hz tick budget is 16.7 ms. hybrid_goal's CA (hybrid_sa.control.goal_aware, issue 18): its decision
where it re-chooses (the thesis's evaluation, then eq. G.3-G.6) at the mouth of gen00's gap, and its goal
fields and descent steps (eq. G.1-G.2, once per costmap), on the world's own costmap.
"""

import math

import numpy as np

from hybrid_sa.campaigns.passages import world_costmap
from hybrid_sa.control.avoidance import SafeVelocitySampler
from hybrid_sa.control.blend import blend, ca_weight, intervention_angle
from hybrid_sa.control.costmap import INSCRIBED, Costmap2D
from hybrid_sa.control.goal_aware import GoalAwareAvoidance
from hybrid_sa.protocol.params import load_defaults
from hybrid_sa.protocol.world import load_world

CA = load_defaults("ca")
BLEND = load_defaults("blend")
SAMPLER = {
    k: CA[k] for k in ("v_min", "v_max", "samples", "t_max", "t_samples", "c_scale", "u_scale", "escape_inscribed")
}
POSITION, V_IN = (0.55, 0.02), (0.1, 0.0)  # in front of sim1's obstacle, heading into it
# gen00, the gripper at the mouth of the wall's one gap (right), the user aiming at box0 (far left)
MOUTH, MOUTH_V_IN, MOUTH_BELIEF = (0.548, -0.293), (0.0514, 0.0858), {"box0": 0.557, "box1": 0.443}


def table_map(resolution):
    """2 m x 2 m from (0, −1) with sim1-like obstacles: a disc, two boxes, an unknown strip."""
    n = int(round(2.0 / resolution))
    cm = Costmap2D(np.zeros((n, n), np.uint8), resolution, (0.0, -1.0))
    c = cm.cell_centers()
    cm.costs[np.linalg.norm(c - (0.72, 0.0), axis=-1) <= 0.06] = 254
    cm.costs[np.all(np.abs(c - (1.2, 0.5)) <= (0.1, 0.05), axis=-1)] = 254
    cm.costs[np.all(np.abs(c - (0.9, -0.6)) <= (0.05, 0.15), axis=-1)] = 254
    cm.costs[c[..., 0] < 0.05] = 255
    return cm


def loop_safe_velocity(sampler, cm, position, v_in, per_point=True):
    """The same decision as SafeVelocitySampler.safe_velocity, one candidate at a time; its points one at a
    time in pure Python (per_point) or as one numpy lookup per trajectory."""
    rows, cols = cm.shape
    ox, oy, res = float(cm.origin[0]), float(cm.origin[1]), cm.resolution
    costs = cm.costs.tolist()
    times = sampler.times.tolist()
    vin_norm = math.hypot(*v_in)
    t_sum = sum(times)

    def cost(x, y):
        col, row = math.floor((x - ox) / res), math.floor((y - oy) / res)
        return costs[row][col] if 0 <= col < cols and 0 <= row < rows else 255

    def trajectory_costs(vx, vy):
        if not per_point:
            return cm.cost_at(np.asarray(position) + sampler.times[:, None] * (vx, vy)).tolist()
        return [cost(position[0] + t * vx, position[1] + t * vy) for t in times]

    best, best_command = None, (0.0, 0.0)
    for vx, vy in [tuple(v) for v in sampler.grid.tolist()] + [tuple(v_in)]:
        speed = math.hypot(vx, vy)
        scale = vin_norm / speed if speed >= 1e-9 else 0.0
        sampled, executed = trajectory_costs(vx, vy), trajectory_costs(vx * scale, vy * scale)
        runs = []
        blocked = False
        for trajectory in (sampled, executed):
            run = 0
            while sampler.escape_inscribed and run < len(trajectory) and trajectory[run] == INSCRIBED:
                run += 1
            blocked |= any(c >= INSCRIBED for c in trajectory[run:]) or trajectory[-1] >= INSCRIBED
            runs.append(run)
        if blocked:
            continue
        total = sum(sampled) * sampler.c_scale + math.hypot(vx - v_in[0], vy - v_in[1]) * t_sum * sampler.u_scale
        key = (max(runs), total)  # escaping: the shortest run of 253 cells first, then eq. 2.28
        if best is None or key < best:
            best, best_command = key, (vx * scale, vy * scale)
    return np.array(best_command)


def benchmarks():
    sampler = SafeVelocitySampler(**SAMPLER)
    blend_args = (BLEND["k"], BLEND["alpha_thresh"], BLEND["h"])
    for resolution in (0.01, 0.02):
        cm = table_map(resolution)
        inflated = cm.inflate(CA["inscribed_radius"], CA["inflation_radius"], CA["cost_scaling_factor"])
        cells = "%dx%d" % cm.shape
        for position in (POSITION, (0.3, -0.4), (0.62, 0.0)):  # graded, free, inscribed (escape)
            vectorised = sampler.safe_velocity(inflated, position, V_IN)
            for per_point in (True, False):
                np.testing.assert_allclose(
                    loop_safe_velocity(sampler, inflated, position, V_IN, per_point), vectorised, atol=1e-12
                )
        yield (
            "ca: safe_velocity 21x21x20, 2 m at %g cm (%s)" % (resolution * 100, cells),
            "<= 1 ms (issue 6); 60 Hz tick 16.7 ms",
            lambda inflated=inflated: sampler.safe_velocity(inflated, POSITION, V_IN),
            300,
        )
        if resolution == 0.01:
            yield (
                "ca: same, Python loop per trajectory (numpy per trajectory)",
                "reference: vectorised >= 20x faster (issue 6)",
                lambda inflated=inflated: loop_safe_velocity(sampler, inflated, POSITION, V_IN, False),
                10,
            )
            yield (
                "ca: same, pure-Python loop per trajectory and point",
                "reference (the fastest loop)",
                lambda inflated=inflated: loop_safe_velocity(sampler, inflated, POSITION, V_IN, True),
                10,
            )
        yield (
            "ca: inflate full map, 2 m at %g cm (%s)" % (resolution * 100, cells),
            "once per map / ClearRegion; << 1 s",
            lambda cm=cm: cm.inflate(CA["inscribed_radius"], CA["inflation_radius"], CA["cost_scaling_factor"]),
            30,
        )
    world = load_world("gen00")
    cm = world_costmap(world, 0.01, CA["inscribed_radius"], CA["inflation_radius"], CA["cost_scaling_factor"])
    goals = {g["id"]: g["position"][:2] for g in world["goals"]}
    aware = GoalAwareAvoidance(cm, list(goals), list(goals.values()), sampler)

    def goal_aware_decision():
        return aware.choose(sampler.evaluate(cm, MOUTH, MOUTH_V_IN), MOUTH_BELIEF).velocity

    thesis = sampler.safe_velocity(cm, MOUTH, MOUTH_V_IN)
    assert np.hypot(*(goal_aware_decision() - thesis)) > 0.05, "at the mouth hybrid_goal must re-choose"
    yield (
        "ca: hybrid_goal decision at gen00's gap mouth (re-chosen), %dx%d" % cm.shape,
        "60 Hz tick 16.7 ms (beside the thesis's <= 1 ms)",
        goal_aware_decision,
        300,
    )
    yield (
        "ca: hybrid_goal goal fields and descent steps (eq. G.1-G.2, 2 goals), %dx%d" % cm.shape,
        "once per costmap; << 1 s",
        lambda: GoalAwareAvoidance(cm, list(goals), list(goals.values()), sampler),
        10,
    )
    v_in, v_ca, v_sc = np.array([0.1, 0.0, 0.01]), np.array([0.07, 0.07, 0.01]), np.array([0.09, 0.03, 0.0])

    def one_blend():
        return blend(v_sc, v_ca, ca_weight(intervention_angle(v_in, v_ca, BLEND["stop_angle"]), *blend_args))

    yield "blend: intervention_angle + ca_weight + blend", "<= 0.020 ms (issue 6)", one_blend, 2000
