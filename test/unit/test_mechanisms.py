"""Failure mechanisms from a trial's series: where it ended and what the nodes did (hybrid_sa.campaigns.mechanisms)."""

import numpy as np
import pytest

from hybrid_sa.campaigns.mechanisms import failure_mechanism, mechanism_counts, mechanisms

TARGET_BOX1 = np.array([0.95, -0.25, 0.12])  # sim3's box1 with pick_offset 0.05


def series(x, y, z, n=600, **extra):
    t = np.arange(n) / 60.0
    out = {
        "t": t,
        "x": np.asarray(x, float) * np.ones(n),
        "y": np.asarray(y, float) * np.ones(n),
        "z": np.asarray(z, float) * np.ones(n),
    }
    out.update(extra)
    return out


def path(points, n=600):
    """Piecewise-linear x, y, z through points over n ticks."""
    points = np.asarray(points, float)
    s = np.linspace(0, len(points) - 1, n)
    return [np.interp(s, np.arange(len(points)), points[:, k]) for k in range(3)]


ROW = {"trial_id": "t", "world": "sim3", "goal": "box1", "arch": "hybrid", "success": 0}


@pytest.mark.parametrize(
    "points, mechanism",
    [
        (
            [(0.40, 0.0, 0.12), (0.55, 0.0, 0.12), (0.55, 0.0, 0.12)],
            "stopped in front",
        ),  # halts before the wall (x 0.63)
        ([(0.40, 0.0, 0.04), (0.95, -0.25, 0.04)], "z short"),  # above box1's centre, 8 cm low
        ([(0.40, 0.0, 0.04), (0.95, -0.25, 0.08), (1.10, -0.32, 0.12)], "overshot"),
        ([(0.40, 0.0, 0.04), (0.95, -0.20, 0.10), (1.15, -0.30, 0.12)], "overshot"),  # 5 cm beside it, then past
        ([(0.40, 0.0, 0.12), (0.95, 0.20, 0.12)], "wrong goal"),  # ends near box0
        ([(0.40, 0.0, 0.12), (0.68, 0.0, 0.12)], "between obstacles"),  # in the passage
        ([(0.40, 0.0, 0.12), (0.85, -0.10, 0.12)], "past, too slow"),
    ],
)
def test_a_failed_trial_is_classed_by_where_it_ended(points, mechanism):
    x, y, z = path(points)
    found = failure_mechanism(ROW, series(x, y, z), pick_offset=0.05, success_radius=0.02)
    assert found["mechanism"] == mechanism
    assert found["z_error_m"] == pytest.approx(z[-1] - TARGET_BOX1[2])


def test_sliding_in_front_is_not_stopping():
    t = np.arange(600) / 60.0
    x, y, z = 0.55 + 0 * t, 0.1 * np.sin(t), 0.12 + 0 * t  # back and forth along the wall
    assert failure_mechanism(ROW, series(x, y, z), 0.05, 0.02)["mechanism"] == "moving in front"


def test_the_nodes_numbers_come_from_the_series():
    n = 600
    v_in = np.full(n, 0.1)
    v_ca = np.where(np.arange(n) < 150, 0.0, 0.1)  # a quarter of the ticks stopped
    s = series(
        0.55,
        0.0,
        0.12,
        n,
        v_in_x=v_in,
        v_in_y=0 * v_in,
        v_ca_x=v_ca,
        v_ca_y=0 * v_ca,
        w_ca=np.where(np.arange(n) < 300, 1.0, 0.0),
        alpha=np.full(n, 0.5),
    )
    found = failure_mechanism(ROW, s, 0.05, 0.02)
    assert found["ca_stop_share"] == pytest.approx(0.25)
    assert found["w_ca_mean"] == pytest.approx(0.5) and found["w_ca_high"] == pytest.approx(0.5)
    assert found["v_in_speed"] == pytest.approx(0.1) and found["v_ca_speed"] == pytest.approx(0.075)
    assert np.isnan(found["v_sc_speed"])  # SC's column absent: not measured


def test_counts_name_every_failed_trial():
    x, y, z = path([(0.40, 0.0, 0.12), (0.55, 0.0, 0.12), (0.55, 0.0, 0.12)])
    rows = [dict(ROW, trial_id="a"), dict(ROW, trial_id="b"), dict(ROW, trial_id="c", success=1)]
    found = mechanisms(rows, {"a": series(x, y, z)}, 0.05, 0.02)
    assert list(found) == ["a"]
    assert mechanism_counts(rows, found) == "1 stopped in front, 1 without series"
    assert mechanism_counts([rows[2]], found) == "none failed"
