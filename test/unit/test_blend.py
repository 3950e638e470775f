"""Hybrid blend (eq. 2.29-2.32): intervention angle, sigmoid weight, weighted sum."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from hybrid_sa.control.blend import blend, ca_weight, intervention_angle
from hybrid_sa.protocol.params import load_defaults

BLEND = load_defaults("blend")
K, THRESH, H = BLEND["k"], BLEND["alpha_thresh"], BLEND["h"]

vectors = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).map(np.array)


def test_intervention_angle_eq_2_29():
    assert intervention_angle((1, 0, 0), (2, 0, 0)) == 0.0
    assert math.isclose(intervention_angle((1, 0, 0), (0, 0.5, 0)), math.pi / 2)
    assert math.isclose(intervention_angle((1, 0, 0), (-1, 0, 0)), math.pi)
    assert math.isclose(intervention_angle((1, 1, 0), (1, 0, 0)), math.pi / 4)
    assert math.isclose(intervention_angle((0.1, 0, 0.1), (0, 0.1, 0.1)), math.pi / 3)  # 3D, z included


def test_intervention_angle_with_a_zero_vector():
    assert intervention_angle((0, 0, 0), (1, 0, 0)) == 0.0  # zero on either side -> 0
    assert intervention_angle((1, 0, 0), (0, 0, 0)) == 0.0
    assert intervention_angle((0, 0, 0), (0, 0, 0), stop_angle=math.pi) == 0.0  # nothing to intervene on
    assert intervention_angle((1, 0, 0), (0, 0, 0), stop_angle=math.pi) == math.pi  # the CA stops a moving user


def test_ca_weight_eq_2_30():
    assert math.isclose(ca_weight(H * THRESH, K, THRESH, H), 0.5)
    assert math.isclose(ca_weight(0.3, 4.0, 0.6, 0.25), 1 / (1 + math.exp(-4.0 * (0.5 - 0.25))))
    assert ca_weight(THRESH, K, THRESH, H) > 0.99  # ~1 above the threshold with the default k
    assert ca_weight(math.pi, K, THRESH, H) > 0.9999
    assert ca_weight(0.0, K, THRESH, H) < 0.01  # no intervention: the shared control drives
    assert ca_weight(1e6, 1e3, 1.0, 0.5) == 1.0 and ca_weight(-1e6, 1e3, 1.0, 0.5) == 0.0  # no overflow


def test_ca_weight_is_monotone_in_alpha():
    alphas = np.linspace(0.0, math.pi, 500)
    w = np.array([ca_weight(a, K, THRESH, H) for a in alphas])
    assert np.all(np.diff(w) >= 0.0) and 0.0 < w[0] and w[-1] <= 1.0
    unsaturated = w[1:] < 1.0 - 1e-9  # strictly increasing until it is 1 to double precision
    assert np.all(np.diff(w)[unsaturated] > 0.0) and unsaturated.sum() > 250


def test_blend_eq_2_31_2_32():
    v_sc, v_ca = np.array([0.1, 0.0, 0.0]), np.array([0.0, 0.1, 0.02])
    np.testing.assert_allclose(blend(v_sc, v_ca, 0.0), v_sc)
    np.testing.assert_allclose(blend(v_sc, v_ca, 1.0), v_ca)
    np.testing.assert_allclose(blend(v_sc, v_ca, 0.25), [0.075, 0.025, 0.005])


@settings(max_examples=300, deadline=None)
@given(vectors, vectors, st.floats(0.0, math.pi))
def test_property_blend_is_a_convex_combination_bounded_by_its_inputs(v_sc, v_ca, alpha):
    w_ca = ca_weight(alpha, K, THRESH, H)
    assert 0.0 <= w_ca <= 1.0
    v_out = blend(v_sc, v_ca, w_ca)
    np.testing.assert_allclose(v_out, (1 - w_ca) * v_sc + w_ca * v_ca, atol=1e-15)
    assert np.linalg.norm(v_out) <= max(np.linalg.norm(v_sc), np.linalg.norm(v_ca)) + 1e-12


@settings(max_examples=300, deadline=None)
@given(vectors, vectors)
def test_property_angle_in_range_and_symmetric(a, b):
    alpha = intervention_angle(a, b)
    assert 0.0 <= alpha <= math.pi
    if np.linalg.norm(a) > 1e-6 and np.linalg.norm(b) > 1e-6:
        assert math.isclose(alpha, intervention_angle(b, a), abs_tol=1e-9)
        assert math.isclose(intervention_angle(a, 3.0 * b), alpha, abs_tol=1e-7)  # scale-free
