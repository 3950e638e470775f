"""Hybrid arbitration of shared control and collision avoidance (thesis 2.4, eq. 2.29-2.32)."""

import math

import numpy as np

ZERO_EPS = 1e-9


def intervention_angle(v_in, v_ca, stop_angle=0.0):
    """Eq. 2.29: angle [0, π] between v_in and v_ca (linear parts, 3D or 2D).

    A zero v_in gives 0 (nothing to intervene on). A zero v_ca with a non-zero v_in gives stop_angle:
    0 by default (the plain reading of eq. 2.29); the blend node configures π, because the CA
    stopping a moving user is the strongest intervention there is and must not hand the robot to
    the shared control.
    """
    v_in = np.asarray(v_in, dtype=float)
    v_ca = np.asarray(v_ca, dtype=float)
    n_in, n_ca = math.sqrt(v_in @ v_in), math.sqrt(v_ca @ v_ca)  # math on the scalars: once per tick
    if n_in < ZERO_EPS:
        return 0.0
    if n_ca < ZERO_EPS:
        return float(stop_angle)
    return math.acos(min(1.0, max(-1.0, float(v_in @ v_ca) / (n_in * n_ca))))


def ca_weight(alpha, k, alpha_thresh, h):
    """Eq. 2.30: w_ca = 1 / (1 + exp(−k·(α/α_thresh − h))); w_sc = 1 − w_ca (eq. 2.32)."""
    z = -k * (alpha / alpha_thresh - h)
    return 0.5 * (1.0 - math.tanh(z / 2.0))  # the same sigmoid, without overflow for large |z|


def blend(v_sc, v_ca, w_ca):
    """Eq. 2.31-2.32: v_out = v_sc·w_sc + v_ca·w_ca with w_sc = 1 − w_ca."""
    return np.asarray(v_sc, dtype=float) * (1.0 - w_ca) + np.asarray(v_ca, dtype=float) * w_ca
