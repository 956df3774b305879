"""Baseline (41) and its observer against their equations, step by step (docs/theory.md#baseline-41).

Four calls at chosen states: the law with the observer's current estimate z3, the floor ϵ on
|δ2| inside |δ2|^(1-γ), the ξ sign(s) term and the actuator limit, and the observer's explicit-Euler
update (poles at -ω) with the input term b = H0^-1 u of the control actually applied; z3 is what
the controller reports as its estimate μ. The parameters are not the paper's where the paper's
would hide a mistake (ξ = 0 switches its term off; K1 = K2 would hide swapped gains).
"""

import numpy as np
import pytest

import gpnft
from gpnft.controllers import StepInput

DT = 1e-3
OVERRIDES = {
    "controllers.eso_ntsm.xi": 0.7,
    "controllers.eso_ntsm.K1": [150.0, 40.0],
    "controllers.eso_ntsm.K2": [30.0, 90.0],
    "controllers.eso_ntsm.eps": 0.05,
    "controllers.eso_ntsm.observer_bandwidth": 25.0,
}
# (q, q', q_r, q_r', q_r''): j2 of the second state has |δ2| = 0.01 < ϵ, the floor applies
STATES = [
    ([0.4, -0.9], [0.2, 0.7], [0.1, -0.5], [-0.3, 0.1], [1.0, -2.0]),
    ([0.41, -0.88], [0.25, 0.11], [0.1, -0.5], [-0.3, 0.1], [1.0, -2.0]),
    ([0.43, -0.87], [0.3, -0.2], [0.12, -0.49], [-0.2, 0.1], [0.5, -1.0]),
    ([0.44, -0.86], [0.1, -0.4], [0.13, -0.48], [-0.1, 0.1], [0.0, -1.0]),
]
H0 = np.array([[2.0, 0.3], [0.3, 0.5]])


def _sig(z, a):
    return np.abs(z) ** a * np.sign(z)


def _law(c, q, qd, qr, qrd, qrdd, z3):
    d1, d2 = q - qr, qd - qrd
    s = d1 + _sig(d2, c.gamma) / c.sigma
    sw = np.asarray(c.K1) * s + np.asarray(c.K2) * np.tanh(s / c.rho) + c.xi * np.sign(s)
    a2 = np.maximum(np.abs(d2), c.eps)
    if c.switching_factor == "printed":
        factor = (c.gamma / c.sigma) * a2 ** (c.gamma - 1)
    else:
        factor = (c.sigma / c.gamma) * a2 ** (1 - c.gamma)
    inner = z3 + (c.sigma / c.gamma) * _sig(d2, 2 - c.gamma) + factor * sw
    return -H0 @ (inner - qrdd), s


# actuator limits: none; joint 1 only at its lower limit; joint 2 only at its upper one (u_1 < -60,
# u_2 > 60 at every state below), so each saturation flag alone decides the observer's input
LIMITS = {
    "none": (np.full(2, -np.inf), np.full(2, np.inf)),
    "low": (np.array([-60.0, -np.inf]), np.full(2, np.inf)),
    "high": (np.full(2, -np.inf), np.array([np.inf, 60.0])),
}
# the printed factor's control is smaller (u_1 from -57 to -20, u_2 from -21 to 8): limits it crosses
LIMITS_PRINTED = {
    "none": LIMITS["none"],
    "low": (np.array([-15.0, -np.inf]), np.full(2, np.inf)),
    "high": (np.full(2, -np.inf), np.array([np.inf, 0.5])),
}


@pytest.mark.parametrize("factor", ["derived", "printed"])
@pytest.mark.parametrize("limit", list(LIMITS))
def test_eso_ntsm_law_and_observer_follow_their_equations(limit, factor):
    """Both readings of the switching factor (docs/theory.md#baseline-41): (σ/γ)|δ2|^(1-γ) and the print's (γ/σ)|δ2|^(γ-1)."""
    sc = gpnft.load_scenario("arm", {**OVERRIDES, "controllers.eso_ntsm.switching_factor": factor})
    assert sc.controllers.eso_ntsm.switching_factor == factor
    c = sc.controllers.eso_ntsm
    w = c.observer_bandwidth
    ctrl = gpnft.make_controller("eso-ntsm", sc)
    lo, hi = (LIMITS_PRINTED if factor == "printed" else LIMITS)[limit]
    ctrl.reset(2, DT, lo, hi)
    x, u = StepInput(2), np.zeros(2)
    x.H0[:] = H0
    z1 = z2 = z3 = None
    clipped = False
    for q, qd, qr, qrd, qrdd in (tuple(np.array(a, float) for a in st) for st in STATES):
        x.q[:], x.qd[:], x.qr[:], x.qrd[:], x.qrdd[:] = q, qd, qr, qrd, qrdd
        if z1 is None:  # the observer starts on the first measured state, z3 = 0
            z1, z2, z3 = q.copy(), qd.copy(), np.zeros(2)
        ctrl.compute(x, u)
        ref, s = _law(c, q, qd, qr, qrd, qrdd, z3)
        clipped |= bool(np.any((ref < lo) | (ref > hi)))
        ref = np.clip(ref, lo, hi)
        np.testing.assert_allclose(ctrl.s, s, rtol=1e-13)
        np.testing.assert_allclose(ctrl.mu, z3, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(u, ref, rtol=1e-12)
        # observer update with the measured q and b = H0^-1 u of the applied control
        b = np.linalg.solve(H0, ref)
        e = q - z1
        z1, z2, z3 = z1 + DT * (z2 + 3 * w * e), z2 + DT * (z3 + b + 3 * w**2 * e), z3 + DT * w**3 * e
    assert np.max(np.abs(z3)) > 1e-3  # the observer moved: its update was checked, not only its start
    assert clipped == (limit != "none")  # with a limit, the saturated branch of b was exercised
