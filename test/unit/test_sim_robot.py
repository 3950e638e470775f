"""The simulated UR10 + gripper in real PyBullet (DIRECT): Jacobian tracking pointing down, limits,
workspace clipping, contacts, determinism and a friction grasp that lifts the cube."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation
from test_sim_world import CHAPTER3

from hybrid_sa.protocol.params import node_defaults
from hybrid_sa.protocol.world import goal_target
from hybrid_sa.sim.robot import DOWN, clip_to_workspace, dls_joint_velocity, limit_joint_velocity
from hybrid_sa.sim.simulation import Simulation

PARAMS = node_defaults("ur_control")
finite = st.floats(-10, 10, allow_nan=False)


@pytest.fixture(scope="module")
def sim():
    s = Simulation("sim1_central", PARAMS)
    yield s
    s.close()


@pytest.fixture
def fresh(sim):
    sim.load("sim1_central")
    return sim


def tilt_deg(quaternion):
    return math.degrees((Rotation.from_quat(quaternion) * Rotation.from_matrix(DOWN).inv()).magnitude())


def run(sim, v, ticks):
    poses = [sim.gripper_pose()]
    for _ in range(ticks):
        sim.tick(v)
        poses.append(sim.gripper_pose())
    return poses


# -- pure pieces
def test_dls_is_the_pseudo_inverse_away_from_singularities():
    rng = np.random.default_rng(1)
    jac = rng.normal(size=(6, 6)) + 3 * np.eye(6)
    twist = rng.normal(size=6)
    np.testing.assert_allclose(jac @ dls_joint_velocity(jac, twist, 0.05, 0.05), twist, atol=1e-9)


def test_dls_stays_bounded_at_a_singularity():
    jac = np.diag([1.0, 1.0, 1.0, 1.0, 1.0, 1e-9])
    qdot = dls_joint_velocity(jac, np.ones(6), damping=0.05, threshold=0.05)
    assert np.all(np.isfinite(qdot)) and np.max(np.abs(qdot)) < 1.0 / 0.05


@given(st.lists(finite, min_size=6, max_size=6), st.lists(st.floats(-3, 3), min_size=6, max_size=6))
def test_joint_limits_hold(qdot, q):
    qdot, q = np.array(qdot), np.array(q)
    lower, upper, vmax, dt = -np.full(6, 3.0), np.full(6, 3.0), np.full(6, 1.5), 1 / 60
    out = limit_joint_velocity(qdot, q, lower, upper, vmax, dt)
    assert np.all(np.abs(out) <= vmax + 1e-9)
    assert np.all(q + out * dt <= upper + 1e-9) and np.all(q + out * dt >= lower - 1e-9)


@given(st.lists(finite, min_size=3, max_size=3), st.lists(st.floats(-1, 2), min_size=3, max_size=3))
def test_workspace_clip_never_leaves_and_never_blocks_inward_motion(v, x):
    v, x = np.array(v), np.array(x)
    lo, hi, dt = np.array([0.25, -0.6, 0.04]), np.array([1.15, 0.6, 0.8]), 1 / 60
    out = clip_to_workspace(v, x, lo, hi, dt)
    inside = (x >= lo) & (x <= hi)
    nxt = x + out * dt
    assert np.all((nxt[inside] >= lo[inside] - 1e-9) & (nxt[inside] <= hi[inside] + 1e-9))
    toward = np.where(x < lo, v > 0, np.where(x > hi, v < 0, False))
    np.testing.assert_array_equal(out[toward], v[toward])


# -- the robot in PyBullet
@pytest.mark.parametrize("axis", [0, 1, 2])
def test_one_second_at_10_cm_per_s_moves_10_cm_pointing_down(fresh, axis):
    v = np.zeros(3)
    v[axis] = 0.1
    poses = run(fresh, v, 60)
    moved = poses[-1][0] - poses[0][0]
    assert moved[axis] == pytest.approx(0.10, abs=0.005)
    assert np.linalg.norm(np.delete(moved, axis)) < 0.002
    assert max(tilt_deg(q) for _, q in poses) < 2.0


def test_workspace_box_stops_the_gripper(fresh):
    lo, hi = fresh.workspace
    x = run(fresh, (0.0, 0.4, -0.3), 180)[-1][0]
    assert x[1] == pytest.approx(hi[1], abs=0.003)
    assert x[2] == pytest.approx(lo[2], abs=0.003)


def test_joint_speeds_stay_bounded_when_driven_past_the_reach(fresh):
    """Without the workspace box: out to full stretch (a singularity) and beyond, damping bounds q̇."""
    robot = fresh.robot
    fresh.place((0.5, -0.45, 0.3))
    for _ in range(240):
        robot.track(np.array([0.45, 0.0, 0.0]), fresh.dt)
        for _ in range(PARAMS.substeps):
            fresh.tick_physics()
        _, q, qd = robot.joint_states()
        assert np.all(np.isfinite(q))
        assert np.all(np.abs(qd[:6]) <= robot.max_joint_speed * 1.05)
    assert np.linalg.norm(fresh.gripper_pose()[0][:2]) > 1.2  # it did get out there


def test_driving_into_the_obstacle_reports_contacts(fresh):
    bodies = set()
    for _ in range(150):
        fresh.tick((0.15, 0.0, 0.0))
        bodies |= {body for _, body, _ in fresh.contacts()}
    assert "prism0" in bodies
    assert "table" not in bodies


def test_ghost_obstacles_let_the_arm_through_and_report_every_overlap(fresh):
    """Thesis protocol: the same drive that the prism stops passes through it, overlapping it for many ticks."""
    blocked = run(fresh, (0.15, 0.0, 0.0), 150)[-1][0]
    ghost = Simulation("sim1_central", PARAMS.replace(obstacles="ghost"))
    try:
        overlapping = 0
        for _ in range(150):
            ghost.tick((0.15, 0.0, 0.0))
            touched = {(link, body) for link, body, _ in ghost.contacts()}
            overlapping += any(body == "prism0" for _, body in touched)
            assert not any(body == "table" for _, body in touched)
        passed = ghost.gripper_pose()[0]
    finally:
        ghost.close()
    assert blocked[0] < 0.68 - 0.07  # stopped in front of the prism (centre 0.68, r 0.07)
    assert passed[0] == pytest.approx(0.40 + 0.15 * 2.5, abs=0.01)  # went on as if it were not there
    assert overlapping > 30  # 0.25 m of prism and gripper at 0.15 m/s: ~100 ticks


def test_unknown_obstacle_mode_is_refused():
    with pytest.raises(ValueError, match="obstacles"):
        Simulation("sim1_central", PARAMS.replace(obstacles="soft"))


def test_start_z_replaces_only_the_height_of_the_start(sim):
    low = Simulation("sim1_central", PARAMS.replace(start_z=0.04))
    try:
        start = low.gripper_pose()[0]
    finally:
        low.close()
    assert np.allclose(start, np.r_[sim.world["robot"]["gripper_start"][:2], 0.04], atol=1e-5)


def test_contact_with_a_cube_is_named(fresh):
    fresh.place((0.95, -0.20, 0.17))  # a finger right above the cube
    links, bodies = set(), set()
    for _ in range(90):
        fresh.tick((0.0, 0.0, -0.1))
        for link, body, _ in fresh.contacts():
            links.add(link)
            bodies.add(body)
    assert "box1" in bodies
    assert any(link.startswith("gripper_finger") for link in links)


def test_same_commands_same_trajectory(sim):
    def trajectory():
        sim.load("sim1_central")
        return np.array([p for v in ((0.1, 0.05, 0.0), (0.0, -0.1, 0.02), (0.2, 0.0, 0.0)) for p, _ in run(sim, v, 60)])

    np.testing.assert_array_equal(trajectory(), trajectory())


@pytest.mark.parametrize("goal_index", [0, 1])
def test_pick_lifts_the_cube_by_friction(fresh, goal_index):
    goal = fresh.world["goals"][goal_index]
    assert fresh.start_pick(goal["id"], goal_target(goal, 0.05)) is None
    assert fresh.start_pick(goal["id"], goal_target(goal, 0.05)) is not None  # one at a time
    result = None
    for _ in range(1500):
        fresh.tick(np.zeros(3))
        result = result or fresh.pick_result()
    assert result is not None and result[1], result
    cube = fresh.scene.pose(goal["id"])[0]
    assert cube[2] > goal["position"][2] + 0.08
    assert fresh.contacts() == [] or all(body != goal["id"] for _, body, _ in fresh.contacts())
    # still held while the user moves the gripper
    run(fresh, (-0.1, 0.0, 0.0), 60)
    assert fresh.scene.pose(goal["id"])[0][2] > goal["position"][2] + 0.07


def test_a_cube_that_slips_is_a_failed_pick():
    """Fingers too weak to hold the cube: it stays on the table and the pick reports failure."""
    weak = PARAMS.replace(arm=PARAMS.arm.replace(finger_force=0.05))
    sim = Simulation("sim1_central", weak)
    try:
        goal = sim.world["goals"][0]
        assert sim.start_pick(goal["id"], goal_target(goal, 0.05)) is None
        result = None
        for _ in range(1500):
            sim.tick(np.zeros(3))
            result = result or sim.pick_result()
        assert result is not None and not result[1] and "not held" in result[2], result
        assert sim.scene.pose(goal["id"])[0][2] < goal["position"][2] + 0.01
    finally:
        sim.close()


def test_pick_of_an_unknown_goal_or_a_nan_target_is_refused(fresh):
    assert "unknown goal" in fresh.start_pick("box7", (0.9, 0.0, 0.1))
    assert "non-finite" in fresh.start_pick("box0", (0.9, math.nan, 0.1))
    assert fresh.pick is None


@pytest.mark.parametrize("name", CHAPTER3)
def test_every_world_builds_and_its_poses_are_reachable(sim, name):
    sim.load(name)
    assert np.allclose(sim.gripper_pose()[0], sim.world["robot"]["gripper_start"], atol=1e-5)
    run(sim, np.zeros(3), 30)
    assert sim.contacts() == []  # nothing touches the robot at the start
    for goal in sim.world["goals"]:  # the grasp poses are within reach
        sim.place(goal["position"])
        assert tilt_deg(sim.gripper_pose()[1]) < 0.1
    sim.place(sim.world["robot"]["park"])


@pytest.mark.parametrize("pattern", ["straight", "reversal", "square"])
def test_the_gripper_never_runs_faster_than_max_speed_plus_5_percent_at_0_49_m_s_commands(fresh, pattern):
    """Issue 13: the pull onto the reference made the gripper reach 0.6 m/s under a 0.5 m/s limit."""
    directions = {
        "straight": [(1, 0, 0)] * 4,
        "reversal": [(1, 0, 0), (-1, 0, 0)] * 2,
        "square": [(1, 0, 0), (0, 1, 0), (-1, 0, 0), (0, -1, 0)],
    }[pattern]
    poses = []
    for d in directions:
        poses += run(fresh, 0.49 * np.array(d, dtype=float), 20)
    positions = np.array([x for x, _ in poses])
    speeds = np.linalg.norm(np.diff(positions, axis=0), axis=1) / fresh.dt
    assert speeds.max() > 0.4  # it did move at about the commanded speed
    assert speeds.max() <= PARAMS.max_speed * 1.05
