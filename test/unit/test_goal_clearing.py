"""Clear squares bound to the held goals (hybrid_sa.goal_clearing)."""
import numpy as np
import pytest

from hybrid_sa.goal_clearing import GoalClearing

GOALS = {"box0": ((0.95, 0.25), 0.07), "box1": ((0.95, -0.25), 0.07)}


def test_the_goal_detectors_squares_are_applied_and_a_large_one_over_an_obstacle_is_not():
    c = GoalClearing(margin=0.03)
    c.set_goals(GOALS)
    assert c.offer((0.95, 0.25), 0.07 + 2 * 0.03) == (True, "box0")
    assert c.offer((0.95, 0.25), 0.13) == (False, "box0")       # a repeat changes nothing
    assert c.offer((0.72, 0.0), 0.30) == (False, None)           # sim1's prism
    assert c.offer((0.95, 0.25), 0.30) == (False, None)          # around a goal but far larger
    assert len(c.applied) == 1 and c.covers((0.95, 0.25)) and not c.covers((0.72, 0.0))


def test_the_limit_is_the_footprint_at_any_yaw_plus_the_margin():
    c = GoalClearing(margin=0.03)
    c.set_goals({"g": ((0.0, 0.0), 0.07)})
    half = 0.07 / np.sqrt(2) + 0.03
    assert c.offer((0.0, 0.0), 2 * half)[0]
    assert not c.offer((0.0, 0.0), 2 * half + 0.002)[0]
    assert not c.offer((0.01, 0.0), 2 * half)[0]                  # shifted out of the limit


def test_squares_before_their_goals_wait_and_changed_goals_drop_the_old_squares():
    c = GoalClearing(margin=0.03)
    assert c.offer((0.95, 0.25), 0.13) == (False, None)          # no goals yet: pending
    assert c.applied == []
    c.set_goals(GOALS)
    assert len(c.applied) == 1 and c.covers((0.95, 0.25))
    assert c.set_goals({"box0": ((0.5, 0.5), 0.07)}) == 1        # box0 moved: its old square goes
    assert c.applied == []
    c.offer((0.5, 0.5), 0.13)
    c.reset()
    assert c.goals is None and c.applied == []


def test_pending_squares_are_bounded():
    c = GoalClearing(margin=0.03, max_pending=3)
    for i in range(10):
        c.offer((i, 0.0), 0.1)
    c.set_goals({"g%d" % i: ((i, 0.0), 0.07) for i in range(10)})
    assert sorted(round(float(center[0])) for center, _ in c.applied) == [7, 8, 9]


def test_a_negative_margin_is_refused():
    with pytest.raises(ValueError):
        GoalClearing(margin=-0.01)
