"""hybrid_goal's goal-aware CA (hybrid_sa.control.goal_aware, eq. G.1-G.6): the user stays in charge, the goal picks the side."""

import numpy as np
import pytest

from hybrid_sa.campaigns.passages import world_costmap
from hybrid_sa.control.avoidance import SafeVelocitySampler
from hybrid_sa.control.costmap import LETHAL, Costmap2D
from hybrid_sa.control.goal_aware import GoalAwareAvoidance, descent_steps, geodesic_distance, user_goal
from hybrid_sa.control.volumetric import ArmMotion, Costmap3D, VolumetricSampler
from hybrid_sa.inputs.sim_input import simulated_command
from hybrid_sa.protocol.params import load_defaults
from hybrid_sa.protocol.world import load_world

CA = load_defaults("ca")
SAMPLER_KEYS = ("v_min", "v_max", "samples", "t_max", "t_samples", "c_scale", "u_scale", "escape_inscribed")
SAMPLER = SafeVelocitySampler(**{k: CA[k] for k in SAMPLER_KEYS})


def world_avoidance(name):
    world = load_world(name)
    cm = world_costmap(world, 0.01, CA["inscribed_radius"], CA["inflation_radius"], CA["cost_scaling_factor"])
    goals = {g["id"]: g["position"][:2] for g in world["goals"]}
    return world, cm, GoalAwareAvoidance(cm, list(goals), list(goals.values()), SAMPLER)


def test_geodesic_distance_goes_around_a_wall_through_its_gap():
    free = np.ones((30, 30), bool)
    d = geodesic_distance(free, 0.01, (0, 0))
    assert d[0, 29] == pytest.approx(0.29)
    assert d[29, 29] == pytest.approx(0.29 * np.sqrt(2))
    free[15, :25] = False  # a wall across, its gap at columns 25-29
    d = geodesic_distance(free, 0.01, (0, 0))
    # round the wall's end at (15, 25): octile 10 + 15 sqrt2 there, 11 + 14 sqrt2 back (cells of 1 cm)
    assert d[29, 0] == pytest.approx(0.01 * (21 + 29 * np.sqrt(2)))
    assert np.isinf(d[15, 0])
    free[15, :] = False  # closed: the far side cannot be reached
    assert np.isinf(geodesic_distance(free, 0.01, (0, 0))[29, 0])
    assert np.isinf(geodesic_distance(free, 0.01, (15, 3))).all()  # source on an obstacle


def test_the_way_to_a_goal_starts_down_its_distance_field():
    free = np.ones((30, 30), bool)
    free[15, :25] = False
    fields = np.array([geodesic_distance(free, 0.01, (29, 0)), geodesic_distance(free, 0.01, (0, 29))])
    steps = descent_steps(fields)[:, 10, 5]  # below the wall: both ways start towards its gap (+x)
    assert steps[0][0] == 1 and steps[1][0] == 1
    np.testing.assert_array_equal(descent_steps(fields)[0, 29, 0], (0.0, 0.0))  # at the goal


def test_the_belief_weighs_every_goal_whose_way_starts_on_the_user_goals_side():
    for world, shared in (("sim3", True), ("sim4", False)):
        _, cm, aware = world_avoidance(world)
        x_o = (0.54, 0.1)  # in front of the wall, left of the centre line
        assert aware.weight({"box0": 0.5, "box1": 0.5}, x_o, 0) == pytest.approx(1.0 if shared else 0.5)
        assert aware.weight({"box0": 0.2, "box1": 0.8}, x_o, 0) == pytest.approx(1.0 if shared else 0.2)
        assert aware.weight(None, x_o, 0) == 0.0


def test_the_way_runs_along_the_wall_to_its_gap_at_the_users_speed():
    """Eq. G.4 in front of gen00's wall (its one gap on the right, y -0.49..-0.26, box0 far left): x^g starts at
    x_o, heads right towards the gap although box0 lies left, its points spaced |v_in| t_j apart along the way,
    on cells the gripper may occupy; held at the goal at the end of the way."""
    w, cm, aware = world_avoidance("gen00")
    x_o, speed = np.array([0.5, -0.1]), 0.1
    way = aware.way(0, x_o, SAMPLER.times, speed)
    np.testing.assert_allclose(way[0], x_o)
    assert np.all(np.diff(way[:, 1]) < 0), "along the wall to the right, to the gap"
    steps = np.hypot(*np.diff(way, axis=0).T)
    assert steps.sum() == pytest.approx(speed * SAMPLER.times[-1], abs=0.011)  # cell centres: within a cell
    assert np.all(steps <= speed * np.diff(SAMPLER.times) + 1e-9)
    assert np.all(cm.cost_at(way[1:]) < 253)
    box0 = np.array(next(g["position"][:2] for g in w["goals"] if g["id"] == "box0"))
    near = box0 + (0.01, 0.0)
    np.testing.assert_allclose(aware.way(0, near, SAMPLER.times, speed)[-1], box0, atol=0.011)
    closed = GoalAwareAvoidance(cm, ["box0"], [(0.66, 0.17)], SAMPLER)  # a goal inside the wall: no way
    assert closed.way(0, x_o, SAMPLER.times, speed) is None


def test_user_goal_is_the_goal_the_command_points_at_and_none_on_a_tie():
    goals = [(1.0, 0.5), (1.0, -0.5)]
    assert user_goal((0, 0), (1.0, 0.2), goals) == 0
    assert user_goal((0, 0), (1.0, -0.01), goals) == 1
    assert user_goal((0, 0), (1.0, 0.0), goals) == -1
    assert user_goal((0, 0), (0.0, 0.0), goals) == -1


def test_free_space_gives_exactly_the_hybrids_command():
    free = Costmap2D(np.zeros((200, 200), np.uint8), 0.01, (0.0, -1.0))
    aware = GoalAwareAvoidance(free, ["box0", "box1"], [(0.95, 0.25), (0.95, -0.25)], SAMPLER)
    for v_in in [(0.1, 0.0), (0.07, 0.03), (-0.013, 0.151), (0.0, -0.2)]:
        thesis = SAMPLER.evaluate(free, (0.4, 0.0), v_in)
        for belief in ({"box0": 0.99, "box1": 0.01}, {"box0": 0.01, "box1": 0.99}, None):
            chosen = aware.choose(thesis, belief)
            assert chosen is thesis
            np.testing.assert_allclose(chosen.velocity, v_in, atol=1e-12)


@pytest.mark.parametrize("world", ["sim3", "sim4", "sim1_central"])
def test_wherever_the_thesis_keeps_v_in_so_does_hybrid_goal(world):
    _, cm, aware = world_avoidance(world)
    rng = np.random.default_rng(3)
    kept = 0
    for _ in range(300):
        x = rng.uniform((0.40, -0.45), (0.62, 0.45))
        v_in = simulated_command(np.r_[x, 0], np.r_[aware.goals_xy[rng.integers(2)], 0], rng.integers(-2, 3))[:2]
        thesis = SAMPLER.evaluate(cm, x, v_in)
        if np.allclose(thesis.velocity, v_in, atol=1e-12):
            kept += 1
            assert aware.choose(thesis, {"box0": 0.99, "box1": 0.01}) is thesis
    assert kept > 50, "the sample must contain positions where the CA leaves the user alone"


def test_no_belief_ever_steers_into_the_side_the_user_did_not_choose():
    """sim4, in front of the central block, the user aiming at box0 (left, +y): whether the belief is 0.5/0.5,
    sure of box0 or sure of box1 (right), the CA never moves the gripper to the right; without a belief it
    answers what the thesis's CA does among the same candidates."""
    _, cm, aware = world_avoidance("sim4")
    box0 = np.r_[aware.goals_xy[0], 0]
    checked = 0
    for x in np.stack(np.meshgrid(np.linspace(0.48, 0.56, 5), np.linspace(-0.12, 0.12, 9)), -1).reshape(-1, 2):
        for error in range(-2, 3):
            v_in = simulated_command(np.r_[x, 0], box0, error)[:2]
            thesis = SAMPLER.evaluate(cm, x, v_in)
            if np.allclose(thesis.velocity, v_in) or user_goal(x, v_in, aware.goals_xy) != 0:
                continue
            checked += 1
            for belief in ({"box0": 0.5, "box1": 0.5}, {"box0": 0.99, "box1": 0.01}, {"box0": 0.01, "box1": 0.99}):
                assert aware.choose(thesis, belief).velocity[1] >= -1e-12, (x, error, belief)
    assert checked > 20


def closed_loop(world, goal, error, belief, seconds=12.0):
    """Kinematic gripper driven by the CA alone (no SC, no blend), the sim3/sim4 user re-aiming every 2 s."""
    w, cm, aware = world_avoidance(world)
    target = next(g["position"] for g in w["goals"] if g["id"] == goal)
    x, v_in = np.array(w["robot"]["gripper_start"][:2]), None
    for k in range(int(seconds * 60)):
        if k % 120 == 0:
            v_in = simulated_command(np.r_[x, 0], target, error)[:2]
        evaluation = SAMPLER.evaluate(cm, x, v_in)
        if belief is not None:
            evaluation = aware.choose(evaluation, belief)
        assert cm.cost_at([x])[0] < LETHAL, "never on an obstacle"
        x = x + evaluation.velocity / 60.0
        if np.hypot(*(x - target[:2])) < 0.03:
            return True
    return False


def test_sim3_outward_error_slides_to_the_passage_where_the_thesis_slides_away():
    assert not closed_loop("sim3", "box0", 2, None), "the thesis's CA slides along the wall away from the gap"
    assert closed_loop("sim3", "box0", 2, {"box0": 0.9, "box1": 0.1})


def test_sim4_aimed_through_the_central_block_goes_round_by_the_goals_passage():
    assert not closed_loop("sim4", "box1", -1, None), "the thesis's CA stops in front of the block"
    assert closed_loop("sim4", "box1", -1, {"box0": 0.1, "box1": 0.9})


@pytest.mark.parametrize("world, goal, error", [("gen00", "box0", 0), ("gen05", "box0", 2), ("gen12", "box1", -2)])
def test_a_gap_on_the_other_goals_side_is_reached_where_the_way_turns_back(world, goal, error):
    """The gap lies on the other goal's side: at its mouth the way turns away from the user's command by more
    than 120 deg. Progress against the literal command (session 5's G.4) let a stop win there; the way as the
    user's trajectory (eq. G.4-G.5) goes through. Without the goal term the thesis's CA does not reach it."""
    belief = {goal: 0.55, ({"box0", "box1"} - {goal}).pop(): 0.45}
    assert not closed_loop(world, goal, error, None, seconds=15.0)
    assert closed_loop(world, goal, error, belief, seconds=15.0)


# --- the volumetric CA's candidates (ca_mode volumetric): 3D cost, arm check; the goal term stays planar ---
VOLUMETRIC_KEYS = ("v_min", "v_max", "samples", "t_max", "t_samples", "arm_padding", "arm_time_stride", "arm_batch")
VSAMPLER = VolumetricSampler(
    c_scale=CA["c_scale"],
    u_scale=CA["u_scale"],
    escape_inscribed=CA["escape_inscribed"],
    **{k: CA["volumetric"][k] for k in VOLUMETRIC_KEYS},
)


def world_costmap_3d(world, resolution=0.01):
    """The world's box obstacles as lethal voxels over the map's whole height (z 0.02-0.50: nothing to pass over)."""
    origin = np.array([0.2, -0.65, 0.02])
    shape = (48, 130, 100)  # z, y, x
    ys = origin[1] + (np.arange(shape[1]) + 0.5) * resolution
    xs = origin[0] + (np.arange(shape[2]) + 0.5) * resolution
    lethal = np.zeros(shape, bool)
    for o in world["obstacles"]:
        assert o["shape"] == "box"
        (px, py, _), (sx, sy, _) = o["position"], o["size"]
        lethal |= ((np.abs(ys - py) <= sy / 2)[:, None] & (np.abs(xs - px) <= sx / 2)[None, :])[None]
    return Costmap3D.inflated(
        lethal, resolution, origin, CA["inscribed_radius"], CA["inflation_radius"], CA["cost_scaling_factor"]
    )


def closed_loop_3d(world, goal, error, belief, seconds=12.0, arm_offset=None):
    """closed_loop with the volumetric CA (the user in the plane, z held): (reached, ticks at which the arm check
    changed the goal-aware choice). With arm_offset a sphere that far from the gripper, moving as it does, is
    arm-checked: every command sent must keep it clear."""
    w, _, aware = world_avoidance(world)
    cm = world_costmap_3d(w)
    target = next(g["position"] for g in w["goals"] if g["id"] == goal)
    x = np.array(w["robot"]["gripper_start"], float)
    overruled = 0
    for k in range(int(seconds * 60)):
        if k % 120 == 0:
            v_in = simulated_command(np.r_[x[:2], 0], np.r_[target[:2], 0], error)
        arm = None if arm_offset is None else ArmMotion((x + arm_offset)[None], np.array([0.05]), np.eye(3)[None])
        evaluation = VSAMPLER.evaluate(cm, x, v_in, arm)
        if belief is not None:
            chosen = aware.choose(evaluation, belief, VSAMPLER.candidate_space(cm, arm, evaluation))  # as the node
            if arm is not None:
                assert chosen.best < 0 or VSAMPLER.arm_clear(cm, arm, chosen.velocity[None])[0], "arm swung in"
                fresh = aware.choose(evaluation, belief, VSAMPLER.candidate_space(cm, arm))  # every verdict anew
                assert fresh.best == chosen.best and np.array_equal(fresh.cost, chosen.cost)
                blind = aware.choose(evaluation, belief, VSAMPLER.candidate_space(cm))
                overruled += bool(blind.best >= 0 and not VSAMPLER.arm_clear(cm, arm, blind.velocity[None])[0])
            evaluation = chosen
        assert cm.cost_at_xyz(*x[:, None])[0] < LETHAL, "never on an obstacle"
        x = x + evaluation.velocity / 60.0
        if np.hypot(*(x[:2] - target[:2])) < 0.03:
            return True, overruled
    return False, overruled


def test_volumetric_free_space_gives_exactly_the_volumetric_hybrids_command():
    free = Costmap2D(np.zeros((200, 200), np.uint8), 0.01, (0.0, -1.0))
    free_3d = Costmap3D.inflated(
        np.zeros((48, 200, 200), bool),
        0.01,
        (0.0, -1.0, 0.02),
        CA["inscribed_radius"],
        CA["inflation_radius"],
        CA["cost_scaling_factor"],
    )
    aware = GoalAwareAvoidance(free, ["box0", "box1"], [(0.95, 0.25), (0.95, -0.25)], SAMPLER)
    for v_in in [(0.1, 0.0, 0.0), (0.07, 0.03, -0.02), (-0.013, 0.151, 0.05), (0.0, -0.2, 0.0)]:
        thesis = VSAMPLER.evaluate(free_3d, (0.4, 0.0, 0.15), v_in)
        for belief in ({"box0": 0.99, "box1": 0.01}, {"box0": 0.01, "box1": 0.99}, None):
            chosen = aware.choose(thesis, belief, VSAMPLER.candidate_space(free_3d))
            assert chosen is thesis
            np.testing.assert_allclose(chosen.velocity, v_in, atol=1e-12)


@pytest.mark.parametrize(
    "world, goal, error, belief, alone",
    [("sim3", "box0", 2, {"box0": 0.9, "box1": 0.1}, False), ("sim4", "box1", -1, {"box0": 0.1, "box1": 0.9}, True)],
)
def test_volumetric_goes_by_the_goals_passage_with_the_arm_checked(world, goal, error, belief, alone):
    assert closed_loop_3d(world, goal, error, None)[0] == alone  # sim3: the volumetric CA alone slides away too
    assert closed_loop_3d(world, goal, error, belief)[0]
    # a sphere 12 cm ahead of the gripper and 25 cm above it (the walls rise through the map's height) reaches
    # each wall first: the re-chosen commands are arm-checked (asserted at every tick), and the check changes them
    reached, overruled = closed_loop_3d(world, goal, error, belief, arm_offset=np.array([0.12, 0.0, 0.25]))
    assert reached and overruled > 20
