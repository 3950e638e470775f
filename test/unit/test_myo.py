"""MYO control, eq. 3.7-3.11, at hand-computed orientations; gesture state machine (thesis 3.3)."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hybrid_sa.inputs.myo_control import (
    MyoController,
    arm_orientation,
    euler_from_quaternion,
    quaternion_from_euler,
    quaternion_multiply,
    velocity_from_orientation,
)
from hybrid_sa.protocol.params import load_defaults

V = 0.15
T = math.radians(15.0)
S, C = math.sin(math.radians(10.0)), math.cos(math.radians(10.0))  # half of a 20° rotation
IDENTITY = (0.0, 0.0, 0.0, 1.0)


def about(axis, sign):
    """A ±20° rotation about x, y or z, written out: (sin 10°·axis, cos 10°)."""
    q = [0.0, 0.0, 0.0, C]
    q["xyz".index(axis)] = sign * S
    return q


@pytest.mark.parametrize("axis,angle", [("x", "roll"), ("y", "pitch"), ("z", "yaw")])
@pytest.mark.parametrize("sign", [1, -1])
def test_each_axis_both_signs(axis, angle, sign):
    v = velocity_from_orientation(about(axis, sign), T, V)
    expected = np.zeros(3)
    expected["xyz".index(axis)] = sign * V
    np.testing.assert_allclose(v, expected)


def test_below_threshold_is_zero_and_just_above_is_full_speed():
    for axis in "xyz":
        for deg, speed in ((10.0, 0.0), (14.9, 0.0), (15.1, V), (60.0, V)):
            half = math.radians(deg) / 2.0
            q = [0.0, 0.0, 0.0, math.cos(half)]
            q["xyz".index(axis)] = -math.sin(half)
            v = velocity_from_orientation(q, T, V)
            assert v["xyz".index(axis)] == pytest.approx(-speed), (axis, deg)
            assert np.count_nonzero(v) == (speed > 0)


@pytest.mark.parametrize("a,b", [(a, b) for a in (-1, 0, 1) for b in (-1, 0, 1) if (a, b) != (0, 0)])
def test_eight_planar_directions(a, b):
    # roll a·20° then pitch b·20° (fixed axes): q = q_y·q_x = (c_b s_a, s_b c_a, −s_b s_a, c_b c_a).
    sa, ca = math.sin(math.radians(10 * a)), math.cos(math.radians(10 * a))
    sb, cb = math.sin(math.radians(10 * b)), math.cos(math.radians(10 * b))
    q = (cb * sa, sb * ca, -sb * sa, cb * ca)
    v = velocity_from_orientation(q, T, V)
    np.testing.assert_allclose(v, (a * V, b * V, 0.0), atol=1e-12)
    direction = math.degrees(math.atan2(v[1], v[0])) % 360.0
    assert direction == pytest.approx(math.degrees(math.atan2(b, a)) % 360.0)  # axes and bisectors


def test_arm_orientation_is_relative_to_the_neutral_pose():
    # q_start = yaw 90°; q_in = (roll 20°)·q_start written out by hand.
    h = math.sqrt(0.5)
    q_start = (0.0, 0.0, h, h)
    q_in = (S * h, -S * h, C * h, C * h)
    q_arm = arm_orientation(q_in, q_start)
    np.testing.assert_allclose(np.abs(q_arm), (S, 0.0, 0.0, C), atol=1e-12)
    np.testing.assert_allclose(velocity_from_orientation(q_arm, T, V), (V, 0.0, 0.0))
    # The raw q_in would have read as a large yaw: the neutral pose matters.
    assert velocity_from_orientation(q_in, T, V)[2] == V


def test_axis_map_signs_and_none():
    v = velocity_from_orientation(about("y", 1), T, V, axis_map=("-pitch", "yaw", "roll"))
    np.testing.assert_allclose(v, (-V, 0.0, 0.0))
    v = velocity_from_orientation(about("z", -1), T, V, axis_map=("-pitch", "yaw", "none"))
    np.testing.assert_allclose(v, (0.0, -V, 0.0))
    with pytest.raises(ValueError):
        velocity_from_orientation(IDENTITY, T, V, axis_map=("roll", "pitch"))
    with pytest.raises(ValueError):
        velocity_from_orientation(IDENTITY, T, V, axis_map=("roll", "pitch", "heading"))


def test_config_axis_map_and_defaults_are_valid():
    cfg = load_defaults("myo_control")
    c = MyoController(
        math.radians(cfg["threshold_deg"]), cfg["speed"], cfg["axis_map"], cfg["planar"], cfg["stale_timeout"]
    )
    assert cfg["threshold_deg"] == 15.0 and cfg["speed"] == 0.15 and cfg["stale_timeout"] == 0.5
    c.on_orientation(IDENTITY, 0.0)
    c.on_orientation(about("z", 1), 0.1)  # yaw to the left
    assert c.command(0.1)[1] == V  # moves left (+y) with the shipped mapping


@given(st.lists(st.floats(-3.0, 3.0), min_size=6, max_size=6))
def test_arm_orientation_undoes_the_neutral_pose(angles):
    q_delta = quaternion_from_euler(*angles[:3])
    q_start = quaternion_from_euler(*angles[3:])
    q_arm = arm_orientation(quaternion_multiply(q_delta, q_start), q_start)
    assert min(np.abs(q_arm - q_delta).max(), np.abs(q_arm + q_delta).max()) < 1e-9
    v = velocity_from_orientation(q_arm, T, V)
    assert set(np.round(v / V).tolist()) <= {-1.0, 0.0, 1.0}


@given(st.floats(-3.1, 3.1), st.floats(-1.5, 1.5), st.floats(-3.1, 3.1))
def test_euler_round_trip(roll, pitch, yaw):
    np.testing.assert_allclose(
        euler_from_quaternion(quaternion_from_euler(roll, pitch, yaw)), (roll, pitch, yaw), atol=1e-9
    )


def controller(**kw):
    return MyoController(T, V, **kw)


def test_first_orientation_is_neutral_and_double_tap_re_zeroes():
    c = controller()
    assert np.all(c.command(0.0) == 0.0)  # nothing received yet
    c.on_orientation(about("x", 1), 0.0)  # the first orientation is q_start, even if tilted
    np.testing.assert_allclose(c.command(0.0), 0.0)
    c.on_orientation(IDENTITY, 0.1)  # back by −20° about x from the neutral pose
    np.testing.assert_allclose(c.command(0.1), (-V, 0.0, 0.0))

    assert c.on_gesture("DOUBLE_TAP", 0.2) == "stop"
    np.testing.assert_allclose(c.command(0.2), 0.0)
    c.on_orientation(about("y", 1), 0.3)  # moving while stopped: still zero
    np.testing.assert_allclose(c.command(0.3), 0.0)
    assert c.on_gesture("REST", 0.35) is None
    assert c.on_gesture("THUMB_TO_PINKY", 0.4) == "start"  # ros_myo's name of the double tap
    np.testing.assert_allclose(c.command(0.4), 0.0)  # the pitched arm is the new neutral pose
    c.on_orientation(IDENTITY, 0.5)  # −20° of pitch from the new neutral pose
    np.testing.assert_allclose(c.command(0.5), (0.0, -V, 0.0))


def test_restart_without_a_fresh_orientation_zeroes_at_the_next_one():
    c = controller()
    c.on_orientation(IDENTITY, 0.0)
    c.on_gesture("double_tap", 0.1)
    c.on_gesture("rest", 0.2)
    c.on_gesture("double_tap", 5.0)  # the last orientation is 5 s old
    assert c.q_start is None
    c.on_orientation(about("z", 1), 5.1)
    np.testing.assert_allclose(c.command(5.1), 0.0)
    c.on_orientation(IDENTITY, 5.2)
    np.testing.assert_allclose(c.command(5.2), (0.0, 0.0, -V))


def test_fist_is_edge_triggered_and_only_while_active():
    c = controller()
    c.on_orientation(IDENTITY, 0.0)
    assert c.on_gesture("FIST", 0.1) == "pick"
    assert c.on_gesture("FIST", 0.2) is None  # the driver repeats the current pose
    assert c.on_gesture("REST", 0.3) is None
    assert c.on_gesture("fist", 0.4) == "pick"
    c.on_gesture("DOUBLE_TAP", 0.5)  # stop
    assert c.on_gesture("FIST", 0.6) is None
    assert c.on_gesture("WAVE_IN", 0.7) is None


def test_stale_orientation_gives_zero_until_a_new_one():
    c = controller(stale_timeout=0.5)
    c.on_orientation(IDENTITY, 0.0)
    c.on_orientation(about("x", 1), 1.0)
    assert c.command(1.4)[0] == V
    np.testing.assert_allclose(c.command(1.6), 0.0)
    c.on_orientation(about("x", 1), 1.7)
    assert c.command(1.7)[0] == V


def test_planar_mode_has_no_z():
    c = controller(planar=True)
    c.on_orientation(IDENTITY, 0.0)
    c.on_orientation(quaternion_from_euler(0.4, 0.4, 0.4), 0.1)
    np.testing.assert_allclose(c.command(0.1), (V, V, 0.0))


@pytest.mark.parametrize("bad", [(math.nan, 0, 0, 1), (0, 0, 0, 0), (0, 0, 1), (math.inf, 0, 0, 1)])
def test_unusable_quaternions_are_ignored(bad):
    c = controller()
    c.on_orientation(IDENTITY, 0.0)
    c.on_orientation(about("x", 1), 0.1)
    assert c.on_orientation(bad, 0.2) is False
    assert c.command(0.2)[0] == V  # the last good orientation, until it goes stale
    np.testing.assert_allclose(c.command(0.7), 0.0)


def test_non_unit_quaternions_are_normalised():
    c = controller()
    c.on_orientation((0, 0, 0, 3.0), 0.0)
    c.on_orientation(3.0 * np.array(about("x", -1)), 0.1)
    np.testing.assert_allclose(c.command(0.1), (-V, 0.0, 0.0))
