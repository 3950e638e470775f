"""IMU recordings: the CSV format, its checks, and the shipped synthetic session through eq. 3.7-3.11."""

import math

import numpy as np
import pytest

from hybrid_sa.inputs.imu_recording import Sample, read_recording, synthetic_recording, write_recording
from hybrid_sa.inputs.myo_control import MyoController
from hybrid_sa.protocol.params import config_path, load_defaults


def test_round_trip(tmp_path):
    path = tmp_path / "rec.csv"
    samples = [Sample(0.0, (0, 0, 0, 1)), Sample(0.02, (0, 0, 0.6, 0.8), "FIST"), Sample(0.5, None, "rest")]
    write_recording(path, samples, comment="two lines\nof comment")
    back = read_recording(path)
    assert [s.t for s in back] == [0.0, 0.02, 0.5]
    np.testing.assert_allclose(back[1].q, (0, 0, 0.6, 0.8))
    assert back[2].q is None and back[2].gesture == "REST" and back[0].gesture is None


@pytest.mark.parametrize(
    "body,message",
    [
        ("t,qx,qy,qz,qw\n0,0,0,0,1\n", "header"),
        ("t,qx,qy,qz,qw,gesture\n0,0,0,0,1,\n1,0,0,0\n", "line 4"),
        ("t,qx,qy,qz,qw,gesture\n1,0,0,0,1,\n0.5,0,0,0,1,\n", "backwards"),
        ("t,qx,qy,qz,qw,gesture\n0,0,0,0,0,\n", "zero norm"),
        ("t,qx,qy,qz,qw,gesture\n0,nan,0,0,1,\n", "not finite"),
        ("t,qx,qy,qz,qw,gesture\n0,a,0,0,1,\n", "line 3"),
        ("t,qx,qy,qz,qw,gesture\n0,,,,,\n", "needs a quaternion"),
    ],
)
def test_malformed_recordings_name_the_problem(tmp_path, body, message):
    path = tmp_path / "bad.csv"
    path.write_text("# comment\n" + body)
    with pytest.raises(ValueError, match=message):
        read_recording(path)


def test_synthetic_recording_holds_each_rotation_relative_to_neutral():
    samples = synthetic_recording(
        [(0.1, (0, 0, 0), None), (0.1, None, "FIST"), (0.1, (0, 0, 90), None)], rate=50.0, neutral_rpy_deg=(0, 0, 90)
    )
    assert [s.t for s in samples] == pytest.approx([0, 0.02, 0.04, 0.06, 0.08, 0.1, 0.2, 0.22, 0.24, 0.26, 0.28])
    np.testing.assert_allclose(samples[0].q, (0, 0, math.sqrt(0.5), math.sqrt(0.5)))
    assert samples[5].q is None and samples[5].gesture == "FIST"
    np.testing.assert_allclose(np.abs(samples[-1].q), (0, 0, 1, 0), atol=1e-12)  # yaw 180°


def replay_offline(samples, cfg, until, dt=1.0 / 60.0):
    """The shipped recording through MyoController at the tick rate: (tick times, commands, picks)."""
    c = MyoController(
        math.radians(cfg["threshold_deg"]),
        cfg["speed"],
        cfg["axis_map"],
        cfg["planar"],
        cfg["stale_timeout"],
        cfg["start_active"],
    )
    times, commands, picks, i = [], [], [], 0
    for t in np.arange(0.0, until, dt):
        while i < len(samples) and samples[i].t <= t:
            s = samples[i]
            if s.q is not None:
                c.on_orientation(s.q, s.t)
            if s.gesture and c.on_gesture(s.gesture, s.t) == "pick":
                picks.append(s.t)
            i += 1
        times.append(t)
        commands.append(c.command(t))
    return np.array(times), np.array(commands), picks


def test_shipped_recording_commands_what_its_header_says():
    cfg = load_defaults("myo_control")
    times, v, picks = replay_offline(read_recording(config_path("recordings", "myo_demo.csv")), cfg, 9.0)
    s = cfg["speed"]
    expected = [
        ((0.05, 0.95), (0, 0, 0)),
        ((1.05, 1.95), (0, s, 0)),
        ((2.05, 2.95), (s, 0, 0)),
        ((3.05, 3.95), (0, 0, s)),
        ((4.05, 4.95), (0, 0, 0)),
        ((5.05, 6.45), (0, -s, 0)),
        ((6.55, 6.95), (0, 0, 0)),
        ((7.05, 7.95), (-s, 0, -s)),
        ((8.05, 8.95), (0, 0, 0)),
    ]
    for (start, end), vel in expected:
        window = (times >= start) & (times <= end)
        np.testing.assert_allclose(v[window], np.tile(vel, (window.sum(), 1)), err_msg="%.2f-%.2f s" % (start, end))
    assert picks == [4.0]
