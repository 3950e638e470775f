"""The simulated operator (hybrid_sa.inputs.sim_operator) in closed loop with the real MYO core
(hybrid_sa.inputs.myo_control.MyoController, config/myo_control.yaml) and a kinematic stand-in for the robot: the gripper
moves by the MYO's v_in each 60 Hz tick, the operator sees it and puts out the IMU at 50 Hz."""

import math

import numpy as np
import pytest

from hybrid_sa.inputs.myo_control import MyoController, arm_orientation, euler_from_quaternion
from hybrid_sa.inputs.sim_operator import SimulatedOperator, footprints, segment_hits_box, via_point
from hybrid_sa.protocol.param_schema import ParameterError
from hybrid_sa.protocol.params import config_path, load_defaults, load_yaml
from hybrid_sa.protocol.world import load_world

MYO = load_defaults("myo_control")
START = np.array([0.40, 0.0, 0.12])
TARGET = np.array([0.95, 0.25, 0.12])  # box0's pick target in the MYO worlds


def profile(name, **override):
    return dict(load_yaml(config_path("operators", name + ".yaml")), **override)


def closed_loop(op, start=START, duration=60.0, planar=False, tick=1 / 60.0, imu_period=1 / 50.0, start_active=True):
    """Runs operator + MYO core + kinematic gripper; returns times, positions, v_in, IMU samples, gestures."""
    myo = MyoController(
        math.radians(MYO["threshold_deg"]),
        MYO["speed"],
        MYO["axis_map"],
        planar,
        MYO["stale_timeout"],
        start_active=start_active,
    )
    p, t, next_imu = np.array(start, dtype=float), 0.0, 0.0
    ts, ps, vs, imu, gestures = [], [], [], [], []
    while t < duration:
        op.observe(t, p)
        while next_imu <= t + 1e-9:
            q, g = op.step(next_imu)
            myo.on_orientation(q, next_imu)
            imu.append((next_imu, q))
            if g:
                gestures.append((next_imu, g))
                if myo.on_gesture(g, next_imu) == "pick":
                    return np.array(ts), np.array(ps), np.array(vs), imu, gestures
            next_imu += imu_period
        v = myo.command(t)
        ts.append(t), ps.append(p.copy()), vs.append(v)
        p = p + v * tick
        t += tick
    return np.array(ts), np.array(ps), np.array(vs), imu, gestures


@pytest.mark.parametrize("name", ["steady", "slow", "erratic"])
def test_every_profile_reaches_the_goal_in_an_open_world_and_fists_where_it_believes_it_is(name):
    prof = profile(name)
    op = SimulatedOperator(prof, TARGET, axis_map=MYO["axis_map"], seed=3)
    t, p, v, _, gestures = closed_loop(op)
    assert gestures and gestures[-1][1] == "FIST", gestures
    assert gestures[-1][0] < prof["give_up_s"]  # it fisted because it was there, not giving up
    believed = np.linalg.norm(p[-1] + op.misjudged - TARGET)
    assert believed < prof["satisfied_radius_m"] + 0.01
    # where it really is: off by its misjudgement of the gripper's position (3.6.1's early ends)
    assert np.linalg.norm(p[-1] - TARGET) < prof["satisfied_radius_m"] + np.linalg.norm(op.misjudged) + 0.01


def test_a_steady_operator_gets_within_the_3_cm_of_3_6_2():
    for seed in range(4):
        op = SimulatedOperator(profile("steady"), TARGET, axis_map=MYO["axis_map"], seed=seed)
        _, p, _, _, _ = closed_loop(op)
        assert np.min(np.linalg.norm(p - TARGET, axis=1)) < 0.03, seed


def test_it_reacts_only_after_its_delay():
    prof = profile("steady", tremor_deg=0.0)
    op = SimulatedOperator(prof, TARGET, axis_map=MYO["axis_map"], seed=1)
    t, _, v, imu, _ = closed_loop(op, duration=2.0)
    q0 = imu[0][1]
    still = [ts for ts, q in imu if np.allclose(q, q0, atol=1e-9)]
    assert max(still) >= prof["reaction_delay_s"] - 0.02 - 1e-9
    moving = np.flatnonzero(np.linalg.norm(v, axis=1) > 0)
    assert t[moving[0]] > prof["reaction_delay_s"]


def arm_angles(imu):
    """Arm roll, pitch, yaw relative to the first sample (eq. 3.7), per IMU sample."""
    return np.array([euler_from_quaternion(arm_orientation(q, imu[0][1])) for _, q in imu])


def test_arm_speed_is_limited_and_it_overshoots_then_corrects():
    prof = profile("erratic", tremor_deg=0.0, aim_error_deg=0.0, perception_error_m=0.0)
    op = SimulatedOperator(prof, TARGET, axis_map=MYO["axis_map"], seed=2)
    _, p, _, imu, _ = closed_loop(op, duration=30.0)
    angles = arm_angles(imu)
    rate = np.abs(np.diff(angles, axis=0)) / 0.02
    assert np.degrees(rate.max()) <= prof["max_arm_speed_deg_s"] + 1e-6
    assert np.degrees(np.abs(angles).max()) > prof["max_deflection_deg"] * 1.05  # under-damped: past the wanted tilt
    # it passes the target along y, then comes back (a correction)
    y_err = p[:, 1] - TARGET[1]
    assert y_err.max() > 0.0 and abs(y_err[-1]) < y_err.max()


def test_tremor_shows_in_the_imu_at_its_amplitude():
    prof = profile("erratic")
    op = SimulatedOperator(prof, TARGET, axis_map=MYO["axis_map"], seed=5)
    _, _, _, imu, _ = closed_loop(op, duration=0.2)  # before it reacts: tremor only
    amplitude = np.degrees(np.abs(arm_angles(imu)).max())
    assert 0.5 * prof["tremor_deg"] < amplitude <= 2.0 * prof["tremor_deg"] + 1e-6


def test_same_seed_same_session_other_seed_other_session():
    runs = [
        closed_loop(SimulatedOperator(profile("erratic"), TARGET, axis_map=MYO["axis_map"], seed=s), duration=8.0)[1]
        for s in (7, 7, 8)
    ]
    np.testing.assert_array_equal(runs[0], runs[1])
    assert not np.array_equal(runs[0], runs[2])


def test_a_slow_operator_takes_longer_than_a_steady_one():
    times = {
        name: np.mean(
            [
                closed_loop(SimulatedOperator(profile(name), TARGET, axis_map=MYO["axis_map"], seed=s))[0][-1]
                for s in range(3)
            ]
        )
        for name in ("steady", "slow")
    }
    assert times["slow"] > times["steady"]


def test_it_goes_around_an_obstacle_it_sees():
    world = load_world("myo1")
    op = SimulatedOperator.from_world(
        profile("steady"),
        world,
        "box0",
        load_defaults("trial_supervisor")["pick_offset"],
        axis_map=MYO["axis_map"],
        seed=4,
    )
    _, p, _, _, gestures = closed_loop(op)
    assert gestures[-1][1] == "FIST"
    assert np.linalg.norm(p[-1] - TARGET) < 0.05
    for lo, hi in footprints(world, 0.0):  # the obstacle itself, not grown
        inside = np.all((p[:, :2] > lo) & (p[:, :2] < hi), axis=1)
        assert not inside.any(), "the gripper went through the obstacle"


def test_planar_operator_commands_no_z_and_3d_one_corrects_height():
    op = SimulatedOperator(profile("steady"), TARGET, axis_map=MYO["axis_map"], planar=True, seed=1)
    _, _, v, _, _ = closed_loop(op, planar=True, duration=10.0)
    assert np.all(v[:, 2] == 0.0)
    op = SimulatedOperator(
        profile("steady", aim_error_deg=0.0, perception_error_m=0.0), TARGET, axis_map=MYO["axis_map"], seed=1
    )
    _, p, _, _, _ = closed_loop(op, start=START + [0, 0, 0.10])
    assert abs(p[-1, 2] - TARGET[2]) < 0.03


def test_double_tap_starts_a_waiting_myo_and_gives_up_with_a_fist():
    prof = profile("steady", give_up_s=3.0)
    op = SimulatedOperator(prof, TARGET + [5.0, 0, 0], axis_map=MYO["axis_map"], seed=1, start_double_tap=True)
    _, _, _, _, gestures = closed_loop(op, duration=10.0, start_active=False)
    names = [g for _, g in gestures]
    assert names == ["DOUBLE_TAP", "REST", "FIST"]
    assert gestures[0][0] == pytest.approx(prof["reaction_delay_s"], abs=0.021)
    assert gestures[-1][0] == pytest.approx(3.0, abs=0.021)


def test_via_point_is_the_goal_when_free_and_a_corner_when_blocked():
    box = [(np.array([0.6, -0.1]), np.array([0.7, 0.1]))]
    assert segment_hits_box(np.array([0.4, 0.0]), np.array([0.9, 0.0]), *box[0])
    assert not segment_hits_box(np.array([0.4, 0.2]), np.array([0.9, 0.2]), *box[0])
    np.testing.assert_array_equal(via_point([0.4, 0.2, 0], [0.9, 0.2, 0], box), [0.9, 0.2])
    c = via_point([0.4, 0.02, 0], [0.9, 0.05, 0], box)
    assert c[1] > 0.1 and 0.59 <= c[0] <= 0.6  # the near corner on the left, the shorter side
    out = via_point([0.62, -0.08, 0], [0.9, -0.3, 0], box)  # inside, nearest the -y side: out that way
    assert out[0] == pytest.approx(0.62) and out[1] < -0.1


def test_a_bad_profile_is_named():
    with pytest.raises(ParameterError) as e:
        SimulatedOperator(profile("steady", reaction_delay_s=-1.0), TARGET)
    assert "reaction_delay_s = -1.0" in str(e.value)
    with pytest.raises(ParameterError) as e:
        SimulatedOperator(dict(profile("steady"), reaction_dealy_s=0.2), TARGET)
    assert "reaction_dealy_s" in str(e.value)


def test_every_shipped_profile_validates_and_every_parameter_says_what_it_means():
    from hybrid_sa.inputs.sim_operator import available_profiles, load_profile
    from hybrid_sa.protocol.param_schema import OPERATOR_PROFILE

    assert available_profiles() == ["erratic", "slow", "steady"]
    for name in available_profiles():
        assert set(load_profile(name)) == set(OPERATOR_PROFILE.fields)
    assert all(spec.meaning for spec in OPERATOR_PROFILE.fields.values())
    with pytest.raises(ValueError, match="profiles: erratic, slow, steady"):
        load_profile("calm")


def test_away_from_the_goal_a_short_way_still_gets_a_tilt_past_the_threshold():
    box = (np.array([0.60, -0.08]) - 0.10, np.array([0.72, 0.16]) + 0.10)  # myo1's block, grown by 10 cm
    op = SimulatedOperator(
        profile("steady", perception_error_m=0.0, aim_error_deg=0.0),
        TARGET - [0, 0.5, 0],
        [box],
        axis_map=MYO["axis_map"],
        seed=0,
    )
    op.observe(0.0, np.array([0.5015, -0.152, 0.12]))  # just inside the clearance, where a run stalled
    tilt = op.wanted_deflection(1.0)
    assert np.degrees(np.abs(tilt).max()) >= MYO["threshold_deg"]
