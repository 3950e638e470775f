"""Clear squares bound to the held goals (hybrid_sa.control.goal_clearing)."""

import os

import numpy as np
import pytest
import rosbag

from hybrid_sa.control.costmap import LETHAL, Costmap2D
from hybrid_sa.control.goal_clearing import GoalClearing
from hybrid_sa.protocol.params import CONFIG_DIR
from hybrid_sa.protocol.world import load_world

GOALS = {"box0": ((0.95, 0.25), 0.07), "box1": ((0.95, -0.25), 0.07)}


def test_the_goal_detectors_squares_are_applied_and_a_large_one_over_an_obstacle_is_not():
    c = GoalClearing(margin=0.03)
    c.set_goals(GOALS)
    assert c.offer((0.95, 0.25), 0.07 + 2 * 0.03) == (True, "box0")
    assert c.offer((0.95, 0.25), 0.13) == (False, "box0")  # a repeat changes nothing
    assert c.offer((0.72, 0.0), 0.30) == (False, None)  # sim1's prism
    assert c.offer((0.95, 0.25), 0.30) == (False, None)  # around a goal but far larger
    assert len(c.applied) == 1 and c.covers((0.95, 0.25)) and not c.covers((0.72, 0.0))


def test_the_limit_is_the_footprint_at_any_yaw_plus_the_margin():
    c = GoalClearing(margin=0.03)
    c.set_goals({"g": ((0.0, 0.0), 0.07)})
    half = 0.07 / np.sqrt(2) + 0.03
    assert c.offer((0.0, 0.0), 2 * half)[0]
    assert not c.offer((0.0, 0.0), 2 * half + 0.002)[0]
    assert not c.offer((0.01, 0.0), 2 * half)[0]  # shifted out of the limit


def test_squares_before_their_goals_wait_and_changed_goals_drop_the_old_squares():
    c = GoalClearing(margin=0.03)
    assert c.offer((0.95, 0.25), 0.13) == (False, None)  # no goals yet: pending
    assert c.applied == []
    c.set_goals(GOALS)
    assert len(c.applied) == 1 and c.covers((0.95, 0.25))
    assert c.set_goals({"box0": ((0.5, 0.5), 0.07)}) == 1  # box0 moved: its old square goes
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


def grid(shape=(60, 60), resolution=0.01):
    """Cell centres of a map with its origin at (0.5, -0.3): x 0.5..1.1, y -0.3..0.3."""
    ys, xs = np.mgrid[0 : shape[0], 0 : shape[1]]
    return np.stack([0.5 + (xs + 0.5) * resolution, -0.3 + (ys + 0.5) * resolution], axis=-1)


def box(centers, center, half):
    return np.all(np.abs(centers - np.asarray(center)) <= half, axis=-1)


def test_a_square_frees_its_goals_cells_but_never_an_obstacle_reaching_beyond_the_goals_footprint():
    centers = grid()
    cube = box(centers, (0.95, 0.25), 0.035)  # a 7 cm goal cube
    prism = box(centers, (0.68, 0.0), 0.07)  # a 14 cm obstacle
    c = GoalClearing(margin=0.03)
    c.set_goals({"box0": ((0.95, 0.25), 0.07), "rogue": ((0.68, 0.0), 0.07)})  # a goal claimed on the prism
    assert c.offer((0.95, 0.25), 0.13)[0] and c.offer((0.68, 0.0), 0.13)[0]
    free, kept = c.free_mask(cube | prism, centers, 0.01)
    assert free[cube].all()  # the cube is explained by its goal
    assert not free[prism].any()  # the prism is not
    assert kept == np.count_nonzero(prism & box(centers, (0.68, 0.0), 0.065))
    # the square's free (non-lethal) cells around the prism are freed, nothing outside the squares
    assert free[box(centers, (0.68, 0.0), 0.065) & ~prism].all()
    assert not free[~box(centers, (0.95, 0.25), 0.065) & ~box(centers, (0.68, 0.0), 0.065)].any()


def test_an_obstacle_touching_a_goal_keeps_both_lethal():
    centers = grid()
    cube = box(centers, (0.95, 0.25), 0.035)
    wall = box(centers, (0.95, 0.15), np.array([0.1, 0.066]))  # reaches the cube's edge
    c = GoalClearing(margin=0.03)
    c.set_goals({"box0": ((0.95, 0.25), 0.07)})
    c.offer((0.95, 0.25), 0.13)
    free, kept = c.free_mask(cube | wall, centers, 0.01)
    assert not free[cube | wall].any() and kept > 0


def test_on_the_shipped_sim1_map_the_cubes_are_freed_and_a_goal_claimed_on_the_prism_frees_nothing_lethal():
    with rosbag.Bag(os.path.join(CONFIG_DIR, "recordings", "hybrid_sim1_central_box0.bag")) as bag:
        msg = next(m for _, m, _ in bag.read_messages(topics=["/octomap/projected_map"]))
    info = msg.info
    cm = Costmap2D.from_occupancy(
        np.reshape(msg.data, (info.height, info.width)),
        info.resolution,
        (info.origin.position.x, info.origin.position.y),
    )
    world = load_world("sim1_central")
    prism = world["obstacles"][0]["position"][:2]
    goals = {g["id"]: (g["position"][:2], g["size"]) for g in world["goals"]}
    c = GoalClearing(margin=0.03)
    c.set_goals(dict(goals, rogue=(prism, 0.07)))
    for xy, _ in list(goals.values()) + [(prism, 0)]:
        assert c.offer(xy, 0.07 + 2 * 0.03)[0]
    lethal = cm.costs == LETHAL
    free, kept = c.free_mask(lethal, cm.cell_centers(), cm.resolution)
    near = {name: np.linalg.norm(cm.cell_centers() - xy, axis=-1) <= 0.05 for name, (xy, _) in goals.items()}
    for name, cells in near.items():
        assert lethal[cells].any() and free[cells & lethal].all(), name  # each cube is freed
    at_prism = np.linalg.norm(cm.cell_centers() - prism, axis=-1) <= 0.06
    assert (
        lethal[at_prism].sum() > 100
        and not free[at_prism & lethal].any()
        and kept == np.sum(lethal & np.all(np.abs(cm.cell_centers() - prism) <= 0.065, axis=-1))
    )
