"""Baseline (42)'s law and adaptive gains against their closed forms (docs/theory.md#baseline-42).

At a frozen state the adaptation rates are constant, so after k calls the explicit-Euler gains
are b̂_i = k dt λ_i |s| |δ2|^(ξ2-1) (1, |q|, |q'|²)_i and the k-th control is the printed law with
them. The parameters are not the paper's where the paper's would hide a mistake (ξ2 = 2 makes
|δ2|^(ξ2-1) = |δ2|; equal λ would hide swapped rates; k1 = k2 = 1 would hide swapped gains).
"""

import numpy as np
import pytest

import gpnft
from gpnft.controllers import StepInput

DT = 1e-3
OVERRIDES = {
    "controllers.anftsm.xi1": 1.4,
    "controllers.anftsm.xi2": 1.8,
    "controllers.anftsm.k1": 0.7,
    "controllers.anftsm.k2": 1.3,
    "controllers.anftsm.lambda0": 0.3,
    "controllers.anftsm.lambda1": 0.05,
    "controllers.anftsm.lambda2": 0.02,
    "controllers.anftsm.k": [250.0, 40.0],
}


# (δ1, δ2): s far outside any boundary layer on both joints; or s = -0.87 (outside a layer of 0.5)
# on joint 1 and s = 0.13 (inside it) on joint 2
ERRORS = {"far": ([0.3, -0.4], [0.5, 0.6]), "layer": ([-0.3, 0.1], [-0.5, 0.05])}


def _state(errors="far"):
    x = StepInput(2)
    d1, d2 = ERRORS[errors]
    x.qr[:], x.qrd[:] = [0.1, -0.5], [-0.3, 0.1]
    x.q[:], x.qd[:] = x.qr + d1, x.qrd + d2
    x.qrdd[:] = [1.0, -2.0]
    x.H0[:] = [[2.0, 0.3], [0.3, 0.5]]
    x.bias0[:] = [5.0, 1.0]
    return x


def _sig(z, a):
    return np.abs(z) ** a * np.sign(z)


def _law(c, x, k_calls, layer=0.0):
    """(42) with the gains after k_calls explicit-Euler steps at this frozen state, in the reading of
    ``c.adaptive_exponent`` (|δ2|^(ξ2-1) or ^(ξ1-1)) and ``c.norms`` (|q|, |q'|² per joint or ‖q‖, ‖q'‖²)."""
    d1, d2 = x.q - x.qr, x.qd - x.qrd
    s = d1 + c.k1 * _sig(d1, c.xi2) + c.k2 * _sig(d2, c.xi1)
    xi = c.xi1 if c.adaptive_exponent == "xi1" else c.xi2
    aq, aqd2 = (np.abs(x.q), x.qd**2) if c.norms == "joint" else (np.full(2, np.linalg.norm(x.q)), np.full(2, x.qd @ x.qd))
    rate = np.abs(s) * np.abs(d2) ** (xi - 1)
    b0 = k_calls * DT * c.lambda0 * rate
    b1 = k_calls * DT * c.lambda1 * rate * aq
    b2 = k_calls * DT * c.lambda2 * rate * aqd2
    sw = np.clip(s / layer, -1, 1) if layer > 0 else np.sign(s)
    v = (
        x.qrdd
        - (1 / (c.xi1 * c.k2)) * (1 + c.xi2 * c.k1 * np.abs(d1) ** (c.xi2 - 1)) * _sig(d2, 2 - c.xi1)
        - (np.asarray(c.k) * s + (b0 + b1 * aq + b2 * aqd2 + c.varsigma) * sw)
    )
    return x.H0 @ v + x.bias0, s


@pytest.mark.parametrize("errors,layer", [("far", 0.0), ("far", 0.05), ("layer", 0.5)])
def test_anftsm_law_and_adaptive_gains_follow_their_closed_forms(errors, layer):
    sc = gpnft.load_scenario("arm", {**OVERRIDES, "controllers.anftsm.boundary_layer": layer})
    c = sc.controllers.anftsm
    ctrl = gpnft.make_controller("anftsm", sc)
    ctrl.reset(2, DT, np.full(2, -np.inf), np.full(2, np.inf))
    x, u = _state(errors), np.zeros(2)
    for k in range(301):
        ctrl.compute(x, u)
        if k in (0, 1, 50, 300):
            ref, s = _law(c, x, k, layer)
            np.testing.assert_allclose(ctrl.s, s, rtol=1e-13)
            np.testing.assert_allclose(u, ref, rtol=1e-12)
    if errors == "layer":
        assert abs(s[0]) > layer > abs(s[1])  # one joint saturated, one inside the layer
    # the adaptation moved u measurably between the first and the last call
    assert np.max(np.abs(_law(c, x, 300, layer)[0] - _law(c, x, 0, layer)[0])) > 1e-3


@pytest.mark.parametrize("exponent,norms", [("xi1", "joint"), ("xi2", "vector"), ("xi1", "vector")])
def test_anftsm_readings_follow_their_closed_forms(exponent, norms):
    """The readings of the adaptive laws (docs/theory.md#baseline-42): the Lyapunov exponent ξ1 - 1 and
    the vector norms, alone and together; each moves u away from the printed reading's."""
    readings = {"controllers.anftsm.adaptive_exponent": exponent, "controllers.anftsm.norms": norms}
    sc = gpnft.load_scenario("arm", {**OVERRIDES, **readings})
    printed = gpnft.load_scenario("arm", OVERRIDES).controllers.anftsm
    c = sc.controllers.anftsm
    assert (c.adaptive_exponent, c.norms) == (exponent, norms)
    ctrl = gpnft.make_controller("anftsm", sc)
    ctrl.reset(2, DT, np.full(2, -np.inf), np.full(2, np.inf))
    x, u = _state("far"), np.zeros(2)
    for k in range(301):
        ctrl.compute(x, u)
        if k in (0, 1, 50, 300):
            ref, s = _law(c, x, k)
            np.testing.assert_allclose(ctrl.s, s, rtol=1e-13)
            np.testing.assert_allclose(u, ref, rtol=1e-12)
    assert np.max(np.abs(_law(printed, x, 300)[0] - u)) > 1e-4


def test_anftsm_control_is_clipped_to_the_actuator_limits():
    """Joint 1 above its upper limit, joint 2 below its lower one: u is the law clipped to them."""
    sc = gpnft.load_scenario("arm", OVERRIDES)
    c = sc.controllers.anftsm
    x = _state("layer")
    ref, _ = _law(c, x, 0)
    hi, lo = np.array([ref[0] - 1.0, np.inf]), np.array([-np.inf, ref[1] + 1.0])
    ctrl = gpnft.make_controller("anftsm", sc)
    ctrl.reset(2, DT, lo, hi)
    u = np.zeros(2)
    ctrl.compute(x, u)
    np.testing.assert_allclose(u, [ref[0] - 1.0, ref[1] + 1.0], rtol=1e-12)
