"""NFTTSM (25): surface derivative, singular points, Theorem 1, and the closed-loop s dynamics."""

import numpy as np
import pytest

from gpnft.controllers import NFTTSM, StepInput
from gpnft.controllers.nfttsm import surface, surface_terms


def sig(z: np.ndarray, a: float) -> np.ndarray:
    """sig^a(z) = |z|^a sign(z), element-wise (allocating; for tests and analysis)."""
    return np.abs(z) ** a * np.sign(z)


def test_surface_derivative_matches_finite_differences(arm):
    c = arm.controllers.nfttsm
    d1 = np.concatenate([np.linspace(-2, -1e-3, 40), np.linspace(1e-3, 2, 40)])
    h = 1e-6
    rd_p, _ = surface_terms(c, d1 + h)
    rd_m, _ = surface_terms(c, d1 - h)
    _, RR = surface_terms(c, d1)
    np.testing.assert_allclose(RR, (rd_p - rd_m) / (2 * h), rtol=1e-6)


def test_surface_definition(arm):
    """r(δ1) δ1 = sign(δ1) (α|δ1|^p + β|δ1|^e)^(r ρ2)."""
    c = arm.controllers.nfttsm
    d1 = np.array([-0.7, 0.2, 1.5])
    rd, _ = surface_terms(c, d1)
    A = c.alpha * np.abs(d1) ** c.p + c.beta * np.abs(d1) ** c.e
    np.testing.assert_allclose(rd, np.sign(d1) * A ** (c.r * c.rho2), rtol=1e-14)


def _controller(c, n=2):
    ctrl = NFTTSM(c)
    ctrl.reset(n, 1e-3, np.full(n, -np.inf), np.full(n, np.inf))
    return ctrl


def _input(q, qd, qr=None, qrd=None, qrdd=None, H0=None):
    n = len(q)
    x = StepInput(n)
    x.q[:], x.qd[:] = q, qd
    x.qr[:] = 0 if qr is None else qr
    x.qrd[:] = 0 if qrd is None else qrd
    x.qrdd[:] = 0 if qrdd is None else qrdd
    x.H0[:] = np.eye(n) if H0 is None else H0
    return x


@pytest.mark.parametrize("q,qd", [([0.0, 0.3], [0.2, 0.0]), ([0.0, 0.0], [0.0, 0.0]), ([1e-300, -0.5], [0.0, 1e-12])])
def test_finite_output_at_singular_points(arm, q, qd):
    ctrl = _controller(arm.controllers.nfttsm)
    u = np.zeros(2)
    ctrl.compute(_input(np.array(q), np.array(qd)), u)
    assert np.all(np.isfinite(u)) and np.all(np.isfinite(ctrl.s))
    _, RR = surface_terms(arm.controllers.nfttsm, np.array([0.0]))
    assert RR[0] == 0.0


def test_compute_matches_allocating_surface(arm):
    c = arm.controllers.nfttsm
    ctrl = _controller(c)
    rng = np.random.default_rng(3)
    u = np.zeros(2)
    for _ in range(20):
        q, qd = rng.normal(size=2), rng.normal(size=2)
        ctrl.compute(_input(q, qd), u)
        np.testing.assert_allclose(ctrl.s, surface(c, q, qd), rtol=1e-12, atol=1e-14)


def test_on_surface_delta1_follows_theorem1(arm):
    """With δ2 = -sig^r(α sig^p(δ1) + β sig^e(δ1)) the state is on s = 0 (Theorem 1)."""
    c = arm.controllers.nfttsm
    d1 = np.linspace(-1.5, 1.5, 31)
    d2 = -sig(c.alpha * sig(d1, c.p) + c.beta * sig(d1, c.e), c.r)
    np.testing.assert_allclose(surface(c, d1, d2), 0.0, atol=1e-12)


def test_closed_loop_s_dynamics_with_exact_model(arm):
    """On q'' = H0^-1 u + d with μ = d, (25) gives s' = -[sig^ρ4(ρ5 sig^ρ1 s + ρ6 sig^ρ3 s) + K s]."""
    c = arm.controllers.nfttsm
    ctrl = _controller(c)
    rng = np.random.default_rng(4)
    H0 = np.array([[2.0, 0.3], [0.3, 0.5]])
    for _ in range(20):
        q, qd = rng.uniform(-1, 1, 2), rng.uniform(0.1, 1, 2) * rng.choice([-1, 1], 2)  # |δ2| > ϵ
        qrdd = rng.normal(size=2)
        u = np.zeros(2)
        ctrl.compute(_input(q, qd, qrdd=qrdd, H0=H0), u)
        s = ctrl.s.copy()
        qdd = np.linalg.solve(H0, u)  # d = μ = 0: exact compensation
        d2dot = qdd - qrdd
        _, RR = surface_terms(c, q)
        sdot = RR * qd + c.rho2 * np.abs(qd) ** (c.rho2 - 1) * d2dot
        expected = -(sig(c.rho5 * sig(s, c.rho1) + c.rho6 * sig(s, c.rho3), c.rho4) + np.asarray(c.K_c) * s)
        np.testing.assert_allclose(sdot, expected, rtol=1e-9, atol=1e-12)


def test_double_integrator_converges_within_fixed_time_bound(arm):
    """Exact model, no disturbance: every error reaches 1e-3 well inside T_max (docs/theory.md#bound)."""
    c = arm.controllers.nfttsm
    ctrl = _controller(c)
    dt, steps = 1e-4, 60000
    q, qd = np.array([1.0, -0.8]), np.array([0.0, 0.5])
    u = np.zeros(2)
    x = _input(q, qd)
    for _ in range(steps):
        x.q[:], x.qd[:] = q, qd
        ctrl.compute(x, u)
        qd = qd + dt * u
        q = q + dt * qd
    n, th, ps = 2, 0.5, 0.5
    tau1 = 2 ** ((1 + c.rho1 * c.rho4) / (2 * c.rho4)) * c.rho5
    tau2 = 2 ** ((1 + c.rho3 * c.rho4) / (2 * c.rho4)) * c.rho6
    T1 = 2 * n ** (c.rho4 - 1) / ((tau1 * th) ** c.rho4 * (1 - c.rho1 * c.rho4)) + 2 * n ** (c.rho4 - 1) / (
        (tau2 * th) ** c.rho4 * (c.rho3 * c.rho4 - 1)
    )
    pr, er = c.p * c.r, c.e * c.r
    T2 = 2 * n ** (c.r - 1) / (2 ** ((1 + pr) / 2) * ps * c.alpha**c.r * th * (1 - pr)) + 2 * n ** (c.r - 1) / (
        2 ** ((1 + er) / 2) * ps * c.beta**c.r * th * (er - 1)
    )
    assert dt * steps < T1 + T2  # the simulated horizon is inside the bound
    assert np.all(np.abs(q) < 1e-3) and np.all(np.abs(qd) < 1e-2)


def test_saturation_is_respected(rdv):
    c = rdv.controllers.nfttsm
    ctrl = NFTTSM(c)
    ctrl.reset(3, 0.01, np.full(3, -60.0), np.full(3, 60.0))
    u = np.zeros(3)
    ctrl.compute(_input(np.array([80.0, 60.0, 50.0]), np.zeros(3), H0=300 * np.eye(3)), u)
    np.testing.assert_array_equal(u, [-60.0, -60.0, -60.0])
