"""Assistance (thesis 2.2): −∇Q per target, best target, probability mix, gains, profiles, eq. 2.24."""

import numpy as np
import pytest

from hybrid_sa.control.assistance import AssistancePolicy, SharedControl, select_profile, threshold_reached
from hybrid_sa.control.prediction import GoalPredictor, HuberCost, target_geometry
from hybrid_sa.protocol.param_schema import Params
from hybrid_sa.protocol.params import node_defaults
from hybrid_sa.protocol.validation import CLAMP_MARGIN, clamp_speed, velocity_problem

COST = HuberCost(linear=2.25, delta=0.07, constant=0.2, apply_time=0.1)
BOX0 = np.array([0.95, 0.25, 0.09])
BOX1 = np.array([0.95, -0.25, 0.09])
X0 = np.array([0.45, 0.0, 0.2])


def one_target(d, m_far=1.0, m_close=1.0):
    """Assistance with u = 0 from a point at distance d (along −x) of a single target at the origin."""
    policy = AssistancePolicy([[(0.0, 0, 0)]], COST, m_far=m_far, m_close=m_close, robot_cost_multiplier=40.0)
    return policy.action(np.array([-d, 0, 0]), np.zeros(3), [1.0])


def test_far_magnitude_and_direction_by_hand():
    a = one_target(1.0, m_far=3.0)
    np.testing.assert_allclose(a, [3.0 * 2.45 / 40.0, 0, 0])


def test_near_magnitude_by_hand_uses_m_close():
    a = one_target(0.05, m_far=3.0, m_close=5.0)
    np.testing.assert_allclose(a, [5.0 * (0.2 + 2.25 * 0.05 / 0.07) / 40.0, 0, 0])


def test_fades_below_two_centimetres_and_is_zero_at_the_target():
    a = one_target(0.01)
    np.testing.assert_allclose(a, [(0.2 + 2.25 * 0.01 / 0.07) / 40.0 * 0.5, 0, 0])
    np.testing.assert_array_equal(one_target(0.0), np.zeros(3))


def test_evaluated_at_the_next_position():
    policy = AssistancePolicy([[(0.0, 0, 0)]], COST)
    # x is 1 m away but u brings x' within δ: the near branch applies
    a = policy.action(np.array([-1.0, 0, 0]), np.array([9.5, 0, 0]), [1.0])
    np.testing.assert_allclose(a, [(0.2 + 2.25 * 0.05 / 0.07) / 40.0, 0, 0])


def test_grows_near_the_goal_with_m_close():
    far, near = one_target(0.0701, 2.0, 8.0), one_target(0.0699, 2.0, 8.0)
    assert np.linalg.norm(near) > 3.0 * np.linalg.norm(far)


def test_points_to_the_likely_goal():
    policy = AssistancePolicy([[BOX0], [BOX1]], COST)
    for p, goal in (([0.9, 0.1], BOX0), ([0.1, 0.9], BOX1)):
        a = policy.action(X0, np.zeros(3), p)
        to_likely, to_other = goal - X0, (BOX0 + BOX1 - goal) - X0
        assert a @ to_likely / np.linalg.norm(to_likely) > a @ to_other / np.linalg.norm(to_other)
        assert np.sign(a[1]) == np.sign(goal[1])


def test_symmetric_mix_has_no_sideways_component():
    policy = AssistancePolicy([[BOX0], [BOX1]], COST)
    a = policy.action(X0, np.zeros(3), [0.5, 0.5])
    assert a[1] == pytest.approx(0.0, abs=1e-15)
    assert a[0] > 0.0


def test_mix_is_the_probability_weighted_mean_of_the_goals():
    both = AssistancePolicy([[BOX0], [BOX1]], COST)
    only0, only1 = AssistancePolicy([[BOX0]], COST), AssistancePolicy([[BOX1]], COST)
    u = np.array([0.05, 0.01, 0.0])
    np.testing.assert_allclose(
        both.action(X0, u, [0.3, 0.7]), 0.3 * only0.action(X0, u, [1.0]) + 0.7 * only1.action(X0, u, [1.0])
    )


def test_best_target_of_a_goal_is_the_nearest_at_the_next_position():
    near, far = np.array([0.5, 0.0, 0.0]), np.array([-0.8, 0.0, 0.0])
    policy = AssistancePolicy([[far, near]], COST)
    a = policy.action(np.zeros(3), np.zeros(3), [1.0])
    assert a[0] > 0.0
    # a fast command towards the far target makes it the best at x'
    a = policy.action(np.zeros(3), np.array([-6.0, 0, 0]), [1.0])
    assert a[0] < 0.0


def test_shared_geometry_gives_the_same_results():
    goals = [[BOX0, BOX0 + 0.03], [BOX1]]
    pred, fresh, policy = GoalPredictor(goals, COST), GoalPredictor(goals, COST), AssistancePolicy(goals, COST)
    u = np.array([0.1, -0.03, 0.0])
    geometry = target_geometry(pred.targets, X0, u, COST.apply_time)
    np.testing.assert_array_equal(pred.update(X0, u, 0.7, geometry), fresh.update(X0, u, 0.7))
    np.testing.assert_array_equal(policy.action(X0, u, [0.2, 0.8], geometry), policy.action(X0, u, [0.2, 0.8]))


def test_assisted_velocity_is_u_plus_a():
    policy = AssistancePolicy([[BOX0], [BOX1]], COST)
    u = np.array([0.1, -0.02, 0.0])
    np.testing.assert_allclose(policy.assisted_velocity(X0, u, [0.4, 0.6]), u + policy.action(X0, u, [0.4, 0.6]))


def test_assistance_with_prediction_reaches_the_goal():
    goals = [[BOX0], [BOX1]]
    pred, policy = GoalPredictor(goals, COST), AssistancePolicy(goals, COST)
    x = X0.copy()
    for _ in range(600):
        u = 0.1 * (BOX1 - x) / max(np.linalg.norm(BOX1 - x), 0.1)
        x = x + policy.assisted_velocity(x, u, pred.update(x, u)) / 60.0
    assert np.linalg.norm(x - BOX1) < 0.01
    assert pred.probabilities[1] > 0.9


def test_threshold_eq_2_24():
    assert threshold_reached([0.8, 0.2], 0.5)
    assert threshold_reached([0.75, 0.25], 0.5)
    assert not threshold_reached([0.7, 0.3], 0.5)
    assert not threshold_reached([0.6, 0.1, 0.3], 0.5)
    assert threshold_reached([0.05, 0.9, 0.05], 0.5)
    assert threshold_reached([1.0], 0.5)
    assert not threshold_reached([], 0.5)


def test_clamp_speed():
    clamped = clamp_speed(np.array([3.0, 4.0, 0.0]), 0.5)
    np.testing.assert_allclose(clamped, np.array([0.3, 0.4, 0.0]) * (1 - CLAMP_MARGIN))
    assert velocity_problem(clamped, 0.5) is None  # below the check it serves
    for v in np.random.default_rng(3).normal(size=(1000, 3)):  # never at the edge (issue 13: 1.8 %)
        assert velocity_problem(clamp_speed(v, 0.5), 0.5) is None
    v = np.array([0.1, 0.0, 0.0])
    np.testing.assert_array_equal(clamp_speed(v, 0.5), v)


def test_config_profiles_match_design():
    attracted = select_profile(node_defaults("sc", profile="always_attracted"))
    assert (attracted.linear, attracted.delta, attracted.constant) == (2.25, 0.07, 0.2)
    assert attracted.attracted is True
    not_attracted = select_profile(node_defaults("sc", profile="not_attracted"))
    assert (not_attracted.linear, not_attracted.delta, not_attracted.constant) == (1.5, 0.10, 0.1)
    assert (not_attracted.m_far, not_attracted.m_close, not_attracted.attracted) == (2.0, 8.0, False)
    assert not_attracted.m_far < not_attracted.m_close
    assert not_attracted.max_prob == 0.99 and not_attracted.robot_cost_multiplier == 40.0
    assert "profiles" not in not_attracted


def test_unknown_or_incomplete_profile_rejected():
    with pytest.raises(ValueError, match="unknown"):
        select_profile(node_defaults("sc").replace(profile="sometimes"))
    with pytest.raises(ValueError, match="lacks"):
        select_profile(Params({"profile": "p", "profiles": {"p": Params({"linear": 1.0})}}))


def shared(profile, **overrides):
    params = select_profile(node_defaults("sc", profile=profile, **overrides))
    return SharedControl([[BOX0], [BOX1]], params)


def test_always_attracted_acts_on_the_last_command_when_u_is_zero():
    sc = shared("always_attracted")
    v0 = sc.step(X0, np.zeros(3))  # before any command: the goals' pull alone
    np.testing.assert_allclose(v0, sc.policy.action(X0, np.zeros(3), [0.5, 0.5]))
    u = np.array([0.1, -0.05, 0.0])
    sc.step(X0, u)
    p = sc.predictor.probabilities
    v = sc.step(X0, np.zeros(3))
    np.testing.assert_allclose(v, sc.policy.assisted_velocity(X0, u, sc.predictor.probabilities))
    assert sc.predictor.probabilities[1] > p[1]  # the held command keeps informing the belief
    sc.drop_command()
    v = sc.step(X0, np.zeros(3))
    np.testing.assert_allclose(v, sc.policy.action(X0, np.zeros(3), sc.predictor.probabilities))


def test_not_attracted_gives_zero_without_a_command():
    sc = shared("not_attracted")
    u = np.array([0.1, -0.05, 0.0])
    v = sc.step(X0, u)
    assert np.linalg.norm(v - u) > 0.0
    np.testing.assert_array_equal(sc.step(X0, np.zeros(3)), np.zeros(3))


def test_shared_control_clamps_to_max_speed():
    sc = shared("not_attracted", max_speed=0.12)
    v = sc.step(BOX1 + (-0.09, 0, 0), np.array([0.1, 0.0, 0.0]))  # within δ: m_close = 8
    assert np.linalg.norm(v) == pytest.approx(0.12 * (1 - CLAMP_MARGIN))  # just below the limit


def test_pick_once_per_trial_by_threshold_or_request():
    off = shared("always_attracted", threshold_enabled=False)
    on = shared("always_attracted", threshold_enabled=True, p_thresh=0.5)
    x = X0.copy()
    for _ in range(300):
        u = 0.1 * (BOX1 - x) / np.linalg.norm(BOX1 - x)
        off.step(x, u)
        on.step(x, u)
        x = x + u / 60.0
    assert threshold_reached(on.predictor.probabilities, 0.5)
    assert off.pick(x) is None  # threshold disabled
    assert on.pick(x) == (1, 0, "threshold eq. 2.24")
    assert on.pick(x) is None and on.pick(x, requested=True) is None  # once per trial
    assert off.pick(x, requested=True) == (1, 0, "user pick")
    off.reset()
    np.testing.assert_allclose(off.predictor.probabilities, [0.5, 0.5])
    assert off.pick(x, requested=True) == (0, 0, "user pick")  # uniform: argmax is the first goal


def test_pick_chooses_the_best_target_of_the_most_probable_goal():
    params = select_profile(node_defaults("sc", profile="always_attracted"))
    sc = SharedControl([[BOX0], [BOX1 + (0.1, 0, 0), BOX1]], params)
    x = X0.copy()
    for _ in range(200):
        u = 0.1 * (BOX1 - x) / np.linalg.norm(BOX1 - x)
        sc.step(x, u)
        x = x + u / 60.0
    assert sc.pick(x, requested=True) == (1, 1, "user pick")
