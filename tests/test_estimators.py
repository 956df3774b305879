"""The ESO on the GP's residual against closed forms (gpnft/controllers/estimators.py).

The plant is the double integrator q'' = a + d per axis stepped by explicit Euler, the scheme the
observer itself integrates with, so the observer error obeys ε_k+1 = (I + dt A) ε_k exactly and its
closed form holds to round-off: with all poles of A at -ω, I + dt A = λ I + N with λ = 1 - ω dt and
N = dt (A + ω I) nilpotent, so for ε_0 = (0, 0, r)

    ε3_k = r [λ^k + k λ^(k-1) ω dt + k (k-1)/2 λ^(k-2) (ω dt)²],

the discrete image of ε3(t) = r e^(-ωt) (1 + ωt + (ωt)²/2).
"""

from __future__ import annotations

import numpy as np
import pytest

from gpnft.controllers.base import StepInput
from gpnft.controllers.estimators import ESOEstimate, GPEstimate, StepGP

DT = 1e-3
N = 2
INF = np.full(N, np.inf)


class KnownMean(StepGP):
    """A stand-in GP model (the per-step protocol) whose mean is a given function of time (n,) and whose variance is 0.25."""

    method = "known-mean"

    def __init__(self, f):
        self.f = f

    def prepare(self, n):
        self.n = n

    def predict_step(self, x, mean_out, var_out):
        mean_out[:] = self.f(x.t)
        var_out[:] = 0.25


def run_loop(est, d_of_t, a_of_t, steps):
    """Step the Euler double integrator under the estimator; return d̂ (steps, n) and the true d."""
    x = StepInput(N)
    x.H0[:] = np.eye(N)
    q, qd = np.array([0.3, -0.2]), np.array([0.1, 0.4])
    mu, var = np.zeros(N), np.zeros(N)
    est.prepare(N, DT, -INF, INF)
    out, truth = np.zeros((steps, N)), np.zeros((steps, N))
    for k in range(steps):
        x.t = k * DT
        x.q[:], x.qd[:] = q, qd
        est.predict_step(x, mu, var)
        a = a_of_t(x.t)
        est.after_step(x, a, a)  # u = H0 a with H0 = I, no limits
        out[k], truth[k] = mu, d_of_t(x.t)
        q, qd = q + DT * qd, qd + DT * (a + truth[k])
    return out, truth


def a_input(t):
    return np.array([np.sin(3 * t), 2.0 * np.cos(t)])


def test_exact_gp_leaves_no_residual():
    """μ_GP = d exactly: the observer stays on the state, z3 = 0 and d̂ = d at every step."""

    def d(t):
        return np.array([5.0 * np.sin(2 * t) + 1.0, -3.0 + t])

    est = ESOEstimate(60.0, gp=GPEstimate(KnownMean(d)))
    out, truth = run_loop(est, d, a_input, 3000)
    np.testing.assert_allclose(est.eso.z3, 0.0, atol=1e-12)
    np.testing.assert_allclose(out, truth, rtol=0, atol=1e-9)


@pytest.mark.parametrize("w", [20.0, 60.0, 200.0])
def test_constant_residual_converges_at_the_designed_bandwidth(w):
    """d = μ_GP + r with r constant: ε3 = r - z3 follows the triple-pole closed form of ω."""
    r = np.array([4.0, -1.5])

    def mu(t):
        return np.array([np.cos(t), 0.5 * t])

    est = ESOEstimate(w, gp=GPEstimate(KnownMean(mu)))
    steps = 2000
    out, truth = run_loop(est, lambda t: mu(t) + r, a_input, steps)
    lam, wd = 1.0 - w * DT, w * DT
    k = np.arange(steps)[:, None]
    # ε3 at the start of step k (d̂_k is read before the k-th update)
    closed = r * (lam**k + k * lam ** (k - 1.0) * wd + k * (k - 1) / 2 * lam ** (k - 2.0) * wd**2)
    np.testing.assert_allclose(truth - out, closed, rtol=1e-9, atol=1e-9)  # round-off of 2000 steps on O(1) values


def test_plain_eso_is_the_residual_eso_with_zero_mean():
    """The ESO alone equals the ESO on the residual of a GP whose mean is 0 (same floats)."""

    def d(t):
        return np.array([2.0 * np.sin(5 * t), 1.0])

    plain, _ = run_loop(ESOEstimate(60.0), d, a_input, 500)
    resid, _ = run_loop(ESOEstimate(60.0, gp=GPEstimate(KnownMean(lambda t: np.zeros(N)))), d, a_input, 500)
    np.testing.assert_array_equal(plain, resid)


def test_variance_is_the_gps():
    est = ESOEstimate(60.0, gp=GPEstimate(KnownMean(lambda t: np.zeros(N))))
    est.prepare(N, DT, -INF, INF)
    x, mu, var = StepInput(N), np.zeros(N), np.zeros(N)
    x.H0[:] = np.eye(N)
    est.predict_step(x, mu, var)
    np.testing.assert_array_equal(var, 0.25)
