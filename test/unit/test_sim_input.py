"""Simulated users (thesis 3.2, eq. 3.1-3.6) and their schedules."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hybrid_sa.inputs.sim_input import SimulatedUser, command_angle, goal_direction, max_error, simulated_command
from hybrid_sa.protocol.world import available_worlds, load_world

EPS = np.radians(7.0)


def test_goal_direction_points_from_gripper_to_goal():
    # eq. 3.1 as atan2(y_goal - y_grip, x_goal - x_grip): goal ahead-left of the gripper
    assert goal_direction([0.0, 0.0, 0.2], [1.0, 1.0, 0.0]) == pytest.approx(np.pi / 4)
    assert goal_direction([1.0, 1.0], [0.0, 0.0]) == pytest.approx(-3 * np.pi / 4)
    assert goal_direction([0.5, 0.0], [0.5, -1.0]) == pytest.approx(-np.pi / 2)


def test_zero_error_command_heads_straight_at_goal_at_base_speed_without_z():
    v = simulated_command([0.45, 0.0, 0.2], [0.95, 0.25, 0.03], 0, speed=0.1)
    d = np.array([0.5, 0.25])
    np.testing.assert_allclose(v[:2], 0.1 * d / np.linalg.norm(d), atol=1e-12)
    assert v[2] == 0.0
    assert np.linalg.norm(v) == pytest.approx(0.1)


@pytest.mark.parametrize("i", [-2, -1, 1, 2])
def test_error_index_rotates_the_command_by_i_epsilon_counter_clockwise(i):
    # goal straight ahead (+x): positive i turns towards +y (left), negative towards -y
    v = simulated_command([0.0, 0.0, 0.2], [1.0, 0.0, 0.0], i, epsilon=EPS, speed=0.1)
    assert np.arctan2(v[1], v[0]) == pytest.approx(i * EPS)
    assert np.sign(v[1]) == np.sign(i)
    assert command_angle(0.3, i) == pytest.approx(0.3 + i * EPS)


@given(
    gx=st.floats(-2, 2),
    gy=st.floats(-2, 2),
    px=st.floats(-2, 2),
    py=st.floats(-2, 2),
    i=st.integers(-2, 2),
    speed=st.floats(0.01, 0.5),
)
def test_command_norm_is_the_base_speed_and_angle_to_goal_is_i_epsilon(gx, gy, px, py, i, speed):
    goal, grip = np.array([gx, gy, 0.0]), np.array([px, py, 0.3])
    v = simulated_command(grip, goal, i, speed=speed)
    if np.linalg.norm(goal[:2] - grip[:2]) < 1e-6:
        return
    assert np.linalg.norm(v) == pytest.approx(speed)
    to_goal = (goal - grip)[:2]
    cos = v[:2] @ to_goal / (speed * np.linalg.norm(to_goal))
    assert np.arccos(np.clip(cos, -1, 1)) == pytest.approx(abs(i) * EPS, abs=1e-6)


def test_vectorised_over_positions_and_error_indices():
    grips = np.array([[0.45, 0.0, 0.2], [0.6, 0.1, 0.2], [0.8, -0.1, 0.1]])
    v = simulated_command(grips, [0.95, 0.25, 0.03], np.array([-2, 0, 2]))
    assert v.shape == (3, 3)
    for k in range(3):
        np.testing.assert_allclose(v[k], simulated_command(grips[k], [0.95, 0.25, 0.03], [-2, 0, 2][k]))


def test_on_top_of_the_goal_the_command_is_zero_not_nan():
    v = simulated_command([0.95, 0.25, 0.2], [0.95, 0.25, 0.03], 1)
    assert np.all(v == 0.0)


def test_eq_3_3_bound_holds_for_every_world_with_both_cubes():
    # the largest error 2*epsilon must not point the user at the other goal from the start
    worlds = [load_world(w) for w in available_worlds()]
    checked = 0
    for world in worlds:
        goals = {g["id"]: g["position"] for g in world["goals"]}
        if {"box0", "box1"} <= set(goals):
            bound = max_error(world["robot"]["gripper_start"], goals["box0"], goals["box1"])
            assert 2 * EPS < bound, "%s: 2*eps=%.1f deg >= eq. 3.3 bound %.1f deg" % (
                world["name"],
                np.degrees(2 * EPS),
                np.degrees(bound),
            )
            checked += 1
    assert checked >= 1
    # sim1_central by hand: symmetric cubes at +-atan2(dy, dx) from the start, bound atan2(dy, dx)
    w = load_world("sim1_central")
    g = {x["id"]: x["position"] for x in w["goals"]}
    d = g["box0"] - w["robot"]["gripper_start"]
    assert max_error(w["robot"]["gripper_start"], g["box0"], g["box1"]) == pytest.approx(np.arctan2(d[1], d[0]))


def test_max_error_wraps_angles_across_pi():
    # goals behind the gripper at +-170 deg are 20 deg apart, not 340
    a = [np.cos(np.radians(170)), np.sin(np.radians(170))]
    b = [np.cos(np.radians(-170)), np.sin(np.radians(-170))]
    assert np.degrees(max_error([0, 0], a, b)) == pytest.approx(10.0)


def _run(user, positions, dt=1.0 / 60.0):
    return np.array([user.step(k * dt, p) for k, p in enumerate(positions)])


def _drifting_positions(n):
    # a gripper that moves sideways, so a re-aim gives a different command
    return [np.array([0.45, -0.002 * k, 0.2]) for k in range(n)]


def test_sim_once_aims_once_and_holds():
    user = SimulatedUser([0.95, 0.25, 0.03], 1, "sim_once")
    cmds = _run(user, _drifting_positions(1200))
    assert user.aims == 1
    np.testing.assert_array_equal(cmds, np.repeat(cmds[:1], 1200, axis=0))
    np.testing.assert_allclose(cmds[0], simulated_command([0.45, 0, 0.2], [0.95, 0.25, 0.03], 1))


def test_sim_tick_reaims_every_tick():
    user = SimulatedUser([0.95, 0.25, 0.03], -1, "sim_tick")
    pos = _drifting_positions(1200)
    cmds = _run(user, pos)
    assert user.aims == 1200
    np.testing.assert_allclose(cmds, simulated_command(np.array(pos), [0.95, 0.25, 0.03], -1))


def test_sim_periodic_reaims_every_two_seconds_of_sim_time():
    user = SimulatedUser([0.95, -0.25, 0.03], 2, "sim_periodic", period=2.0)
    pos = _drifting_positions(1200)  # 20 s at 60 Hz
    cmds = _run(user, pos)
    assert user.aims == 10  # t = 0, 2, ..., 18 s: the first aim and nine updates (thesis: nine)
    changes = np.flatnonzero(np.any(cmds[1:] != cmds[:-1], axis=1)) + 1
    np.testing.assert_array_equal(changes, np.arange(120, 1200, 120))
    np.testing.assert_allclose(cmds[240], simulated_command(pos[240], [0.95, -0.25, 0.03], 2))


def test_time_going_backwards_restarts_the_schedule():
    user = SimulatedUser([0.95, 0.25, 0.03], 0, "sim_once")
    first = user.step(5.0, [0.45, 0.0, 0.2])
    user.step(6.0, [0.45, -0.3, 0.2])
    again = user.step(0.0, [0.45, -0.3, 0.2])  # simulation reset to t = 0 elsewhere
    assert user.aims == 1  # counted afresh since the restart
    np.testing.assert_allclose(again, simulated_command([0.45, -0.3, 0.2], [0.95, 0.25, 0.03], 0))
    assert not np.allclose(first, again)


def test_bad_schedule_parameters_are_rejected_with_a_clear_error():
    with pytest.raises(ValueError, match="mode"):
        SimulatedUser([1, 0, 0], 0, "sim_sometimes")
    with pytest.raises(ValueError, match="period"):
        SimulatedUser([1, 0, 0], 0, "sim_periodic", period=0.0)


def test_a_switching_user_re_aims_at_the_other_goal_halfway_and_keeps_to_it():
    box0, box1 = np.array([0.95, 0.25, 0.03]), np.array([0.95, -0.25, 0.03])
    user = SimulatedUser(box0, 0, "sim_periodic", period=2.0, switch_goal=box1)
    start = np.array([0.40, 0.0, 0.12])
    half = np.hypot(*(box0 - start)[:2]) / 2
    x, switched_at, closest = start.copy(), None, np.inf
    for k in range(900):
        v = user.step(k / 60.0, x)
        if switched_at is None and user.p_goal is user.switch_goal:
            switched_at = x.copy()
            np.testing.assert_allclose(v, simulated_command(x, box1, 0))  # at once, not at the next period
        x = x + v / 60.0
        closest = min(closest, np.hypot(*(box1 - x)[:2]))
    assert np.hypot(*(box0 - switched_at)[:2]) == pytest.approx(half, abs=0.002)
    assert closest < 0.01, "followed the new goal to it"
    user.reset()
    np.testing.assert_allclose(user.step(0.0, start), simulated_command(start, box0, 0))  # a new trial: box0 first


def test_z_control_aims_at_the_target_in_3d():
    """Eq. 3.6Z: the planar heading of eq. 3.1-3.4 and the elevation towards the target, at the base speed."""
    from hybrid_sa.inputs.sim_input import simulated_command_3d

    grip, target = np.array([0.4, 0.0, 0.04]), np.array([0.95, 0.25, 0.12])
    v = simulated_command_3d(grip, target, 0, EPS, 0.1)
    assert np.isclose(np.linalg.norm(v), 0.1)
    assert np.allclose(v / 0.1, (target - grip) / np.linalg.norm(target - grip))
    v1 = simulated_command_3d(grip, target, 1, EPS, 0.1)
    assert np.isclose(v1[2], v[2])  # the error turns the plane only
    assert np.isclose(np.arctan2(v1[1], v1[0]) - np.arctan2(v[1], v[0]), EPS)
    assert np.array_equal(simulated_command_3d(target, target, 0, EPS, 0.1), np.zeros(3))
    above = simulated_command_3d(target + [0, 0, 0.1], target, 2, EPS, 0.1)
    assert np.allclose(above, [0, 0, -0.1])  # straight down onto it
    user = SimulatedUser(target, 0, "sim_tick", EPS, 0.1, z_control=True)
    assert np.allclose(user.step(0.0, grip), v)
    assert SimulatedUser(target, 0, "sim_tick", EPS, 0.1).step(0.0, grip)[2] == 0.0  # default: no z
