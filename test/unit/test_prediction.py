"""Goal prediction (eq. 2.15-2.23, 2.33): Huber cost, belief update, target selection, cap, properties."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hybrid_sa.control.prediction import (
    GoalPredictor,
    HuberCost,
    cap_probabilities,
    goal_problems,
    pad_targets,
    target_distances,
)

COST = HuberCost(linear=2.25, delta=0.07, constant=0.2, apply_time=0.1)
# sim1's cubes (top-face targets) and the gripper start
BOX0 = np.array([0.95, 0.25, 0.09])
BOX1 = np.array([0.95, -0.25, 0.09])


def test_value_near_branch_by_hand():
    # 0.035² · 2.25 / (2 · 0.07) + 0.2 · 0.035
    assert COST.value(0.035) == pytest.approx(0.0196875 + 0.007)
    assert COST.value(0.0) == 0.0


def test_value_far_branch_by_hand():
    # 2.45 · 0.5 − 2.25 · 0.07 / 2
    assert COST.value(0.5) == pytest.approx(1.225 - 0.07875)


def test_value_and_cost_continuous_at_delta_and_cost_is_dv_dd():
    eps = 1e-9
    assert COST.value(0.07 - eps) == pytest.approx(COST.value(0.07 + eps), abs=1e-8)
    assert COST.cost(0.07 - eps) == pytest.approx(COST.cost(0.07 + eps), abs=1e-6)
    for d in (0.01, 0.05, 0.069, 0.071, 0.3, 2.0):
        h = 1e-7
        assert (COST.value(d + h) - COST.value(d - h)) / (2 * h) == pytest.approx(COST.cost(d), rel=1e-5)


def test_cost_branches_by_hand():
    assert COST.cost(0.5) == pytest.approx(2.45)
    assert COST.cost(0.035) == pytest.approx(2.25 * 0.5 + 0.2)


def test_qvalue_by_hand_far_and_near():
    assert COST.qvalue(0.5, 0.49) == pytest.approx(0.1 * 2.45 + 2.45 * 0.49 - 0.07875)
    near = 0.1 * (2.25 * 0.05 / 0.07 + 0.2) + (0.04**2 * 2.25 / 0.14 + 0.2 * 0.04)
    assert COST.qvalue(0.05, 0.04) == pytest.approx(near)


def test_cost_is_vectorised():
    d = np.array([0.0, 0.035, 0.07, 0.5])
    np.testing.assert_allclose(COST.value(d), [COST.value(x) for x in d])


def test_invalid_cost_parameters_rejected():
    with pytest.raises(ValueError):
        HuberCost(delta=0.0)
    with pytest.raises(ValueError):
        HuberCost(apply_time=-1.0)


def test_one_update_by_hand():
    pred = GoalPredictor([[(1.0, 0, 0)], [(-1.0, 0, 0)]], COST)
    p = pred.update(np.zeros(3), np.array([0.1, 0, 0]))
    # far from both: V − Q = 2.45·(d − d') − 0.1·2.45, with d' = 0.99 and 1.01
    log_odds = 2.45 * 0.01 - (-2.45 * 0.01)
    assert p[0] == pytest.approx(1.0 / (1.0 + math.exp(-log_odds)))
    assert p.sum() == pytest.approx(1.0)


def test_multi_target_value_at_x_and_qvalue_of_the_best_target_at_x_next():
    # at x the second target is nearer (0.45 < 0.5); after u, the first one is (0.4 < 0.461)
    pred = GoalPredictor([[(0.5, 0, 0), (0, 0.45, 0)]], COST)
    values, qvalues = pred.values_and_qvalues(np.zeros(3), np.array([1.0, 0, 0]))
    assert values[0] == pytest.approx(COST.value(0.45))
    assert qvalues[0] == pytest.approx(0.1 * COST.cost(0.5) + COST.value(0.4))


def test_goals_with_different_target_counts():
    pred = GoalPredictor([[BOX0], [BOX1, BOX1 + (0.05, 0, 0), BOX1 - (0.05, 0, 0)]], COST)
    assert pred.targets.shape == (2, 3, 3)
    np.testing.assert_array_equal(pred.best_targets(BOX1 + (0.06, 0, 0)), [0, 1])
    p = pred.update(np.array([0.45, 0, 0.2]), np.array([0.1, 0, 0]))
    assert np.all(np.isfinite(p)) and p.sum() == pytest.approx(1.0)


def test_w_sc_zero_leaves_belief_unchanged_and_w_sc_scales_the_update():
    pred = GoalPredictor([[BOX0], [BOX1]], COST)
    x, u = np.array([0.45, 0.0, 0.2]), np.array([0.08, -0.05, 0.0])
    pred.update(x, u)
    before = pred.probabilities.copy()
    np.testing.assert_allclose(pred.update(x, u, w_sc=0.0), before, rtol=0, atol=1e-15)

    full, half = GoalPredictor([[BOX0], [BOX1]], COST), GoalPredictor([[BOX0], [BOX1]], COST)
    full.update(x, u, 1.0)
    half.update(x, u, 0.5)

    def odds(pr):
        return pr.log_probabilities[1] - pr.log_probabilities[0]

    assert odds(half) == pytest.approx(0.5 * odds(full))
    assert odds(full) > 0  # u heads right, to box1


def test_cap_spreads_excess_evenly():
    log_p = np.log([0.995, 0.004, 0.001])
    np.testing.assert_allclose(np.exp(cap_probabilities(log_p, 0.99)), [0.99, 0.0065, 0.0035])
    below = np.log([0.9, 0.06, 0.04])
    np.testing.assert_array_equal(cap_probabilities(below, 0.99), below)
    single = np.array([0.0])
    np.testing.assert_array_equal(cap_probabilities(single, 0.99), single)


def simulate(pred, start, target, ticks, speed=0.1, dt=1.0 / 60.0):
    """A user heading straight for target at speed (no assistance); the belief after each tick."""
    x = np.array(start, dtype=float)
    history = []
    for _ in range(ticks):
        u = target - x
        u = speed * u / max(np.linalg.norm(u), 1e-9)
        history.append(pred.update(x, u))
        x = x + u * dt
    return np.array(history)


@pytest.mark.parametrize("start", [(0.45, 0.0, 0.2), (0.3, 0.3, 0.3), (0.6, -0.4, 0.15), (0.7, 0.05, 0.4)])
@pytest.mark.parametrize("goal", [0, 1])
def test_belief_converges_to_the_goal_the_user_heads_for(start, goal):
    pred = GoalPredictor([[BOX0], [BOX1]], COST)
    history = simulate(pred, start, (BOX0, BOX1)[goal], ticks=300)
    assert history[-1, goal] > 0.9
    assert history[-1, goal] <= 0.99 + 1e-12


def test_belief_stays_uniform_for_a_command_between_symmetric_goals():
    pred = GoalPredictor([[BOX0], [BOX1]], COST)
    x = np.array([0.45, 0.0, 0.2])
    for _ in range(300):
        p = pred.update(x, np.array([0.1, 0.0, 0.0]))
        x = x + np.array([0.1, 0.0, 0.0]) / 60.0
    np.testing.assert_allclose(p, [0.5, 0.5], atol=1e-9)


def test_reset_gives_uniform():
    pred = GoalPredictor([[BOX0], [BOX1], [BOX1 + 0.1]], COST)
    simulate(pred, (0.45, 0, 0.2), BOX1, 50)
    pred.reset()
    np.testing.assert_allclose(pred.probabilities, [1 / 3] * 3)


def test_target_distances_shapes():
    targets = pad_targets([[(1.0, 0, 0)], [(0, 2.0, 0), (0, 0, 3.0)]])
    d = target_distances(targets, np.zeros(3))
    np.testing.assert_allclose(d, [[1.0, np.inf], [2.0, 3.0]])
    assert target_distances(targets, np.zeros((2, 3))).shape == (2, 2, 2)


def test_goal_without_targets_rejected_by_pad_targets():
    with pytest.raises(ValueError):
        pad_targets([[(1.0, 0, 0)], []])


def test_goal_problems_name_the_goal():
    pose = np.array([0, 0, 0, 0, 0, 0, 1.0])
    nan_pose = pose.copy()
    nan_pose[0] = np.nan
    problems = goal_problems(
        ["a", "b", "a", "c", "d", ""],
        [pose, pose, pose, nan_pose, pose, pose],
        [[pose], [], [pose], [pose], [nan_pose], [pose]],
    )
    assert problems[0] is None
    assert "'b'" in problems[1] and "no targets" in problems[1]
    assert "duplicate" in problems[2] and "'a'" in problems[2]
    assert "'c'" in problems[3] and "pose" in problems[3]
    assert "'d'" in problems[4] and "target" in problems[4]
    assert "empty id" in problems[5]


finite = st.floats(-1.0, 1.0, allow_nan=False)
vec3 = st.tuples(finite, finite, finite)


@settings(max_examples=150, deadline=None)
@given(
    goals=st.lists(st.lists(vec3, min_size=1, max_size=4), min_size=1, max_size=6),
    steps=st.lists(st.tuples(vec3, vec3, st.floats(0.0, 1.0)), min_size=1, max_size=30),
    max_prob=st.floats(0.5, 0.999),
)
def test_probabilities_sum_to_one_and_stay_below_cap(goals, steps, max_prob):
    pred = GoalPredictor(goals, COST, max_prob=max_prob)
    for x, u, w in steps:
        p = pred.update(np.array(x), np.array(u), w)
        assert np.all(np.isfinite(p)) and np.all(p >= 0.0)
        assert p.sum() == pytest.approx(1.0, abs=1e-9)
        if len(goals) > 1:
            assert p.max() <= max_prob + 1e-9
