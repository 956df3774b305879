"""The stacked NFTTSM law (37 numpy calls) gives the same bits as law (25) written one operation on
one (n,) array at a time (the form before: kept here verbatim as the reference), for any exponents,
including numpy's scalar fast paths (2, 0.5, -1), 1 to 7 axes, zero errors, limits at 0 and a GP-like
estimate of d."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gpnft.controllers import NFTTSM, StepInput
from gpnft.controllers.estimators import StepGP

TINY = np.finfo(float).tiny


def reference_law(c, x, mu, var, K_c, K_max, lo, hi):
    """u and s of law (25), one numpy operation per line (the code before the stacked form)."""
    n = len(x.q)
    d1, d2, a1, t1, t2, A, rd, RR, sg, b2, sg2, v, w, inv, tmp, s, u = (np.zeros(n) for _ in range(17))
    k = c.r * c.rho2
    np.subtract(x.q, x.qr, out=d1)
    np.subtract(x.qd, x.qrd, out=d2)
    np.abs(d1, out=a1)
    np.power(a1, c.p, out=t1)
    t1 *= c.alpha
    np.power(a1, c.e, out=t2)
    t2 *= c.beta
    np.add(t1, t2, out=A)
    np.power(A, k, out=rd)
    np.sign(d1, out=sg)
    rd *= sg
    t1 *= c.p
    t2 *= c.e
    np.add(t1, t2, out=RR)
    np.maximum(a1, TINY, out=a1)
    RR /= a1
    np.power(A, k - 1.0, out=tmp)
    RR *= tmp
    RR *= k
    np.abs(d2, out=b2)
    np.sign(d2, out=sg2)
    np.power(b2, c.rho2, out=s)
    s *= sg2
    s += rd
    np.power(b2, 2.0 - c.rho2, out=tmp)
    tmp *= sg2
    tmp *= RR
    np.multiply(tmp, -1.0 / c.rho2, out=v)
    v += x.qrdd
    K = K_c.copy()
    if mu is not None:
        v -= mu
        np.multiply(var, c.k_var, out=K)
        K += K_c
        np.minimum(K, K_max, out=K)
    np.abs(s, out=tmp)
    np.power(tmp, c.rho1, out=w)
    w *= c.rho5
    np.power(tmp, c.rho3, out=tmp)
    tmp *= c.rho6
    w += tmp
    np.power(w, c.rho4, out=w)
    np.sign(s, out=tmp)
    w *= tmp
    np.multiply(K, s, out=tmp)
    w += tmp
    np.maximum(b2, c.eps, out=inv)
    np.power(inv, 1.0 - c.rho2, out=inv)
    w *= inv
    w *= 1.0 / c.rho2
    v -= w
    np.dot(x.H0, v, out=u)
    np.clip(u, lo, hi, out=u)
    return u, s


class _Known(StepGP):
    """A GP model writing given estimates (mean and variance per axis)."""

    method = "known"

    def __init__(self):
        self.mu = self.var = None

    def prepare(self, n):
        pass

    def predict_step(self, x, mean_out, var_out):
        mean_out[:] = self.mu
        var_out[:] = self.var


CASES = {
    "shipped": {},
    "rho2 1.5 (2 - rho2 = 0.5)": {"rho2": 1.5},
    "k = 2": {"r": 2.0 / 1.2},
    "k = 0.5, k - 1 = -0.5": {"r": 0.5 / 1.2},
    "p 0.5, rho4 1.5": {"p": 0.5, "rho4": 1.5},
    "rho1 0.5, rho3 2": {"rho1": 0.5, "rho3": 2.0},
}


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # k < 1 makes A^(k-1) infinite at δ1 = 0: NaN in both forms
@pytest.mark.parametrize("n", [1, 2, 7])
@pytest.mark.parametrize("case", list(CASES))
def test_stacked_law_equals_the_one_row_law_bit_for_bit(arm, case, n):
    c = dataclasses.replace(arm.controllers.nfttsm, K_c=[5.0] * n, K_max=[20.0] * n, **CASES[case])
    rng = np.random.default_rng(n)
    comp = _Known()
    for compensated in (False, True):
        for limits in ("none", "finite", "zero"):
            lo, hi = {"none": (-np.inf, np.inf), "finite": (-3.0, 3.0), "zero": (0.0, 3.0)}[limits]
            lo, hi = np.full(n, lo), np.full(n, hi)
            ctrl = NFTTSM(c, estimator=comp if compensated else None)
            ctrl.reset(n, 1e-3, lo, hi)
            x, u = StepInput(n), np.zeros(n)
            for it in range(120):
                scale = 10.0 ** rng.uniform(-9, 1)
                for f in (x.q, x.qd, x.qr, x.qrd, x.qrdd):
                    f[:] = rng.normal(size=n) * scale
                if it % 5 == 0:
                    x.q[:] = x.qr  # δ1 = 0 exactly
                if it % 7 == 0:
                    x.qd[:] = x.qrd  # δ2 = 0 exactly
                H = rng.normal(size=(n, n))
                x.H0[:] = H @ H.T + n * np.eye(n)
                comp.mu, comp.var = rng.normal(size=n), rng.uniform(0, 4, size=n)
                ctrl.compute_numpy(x, u)  # the compiled law: tests/test_kernels.py
                want_u, want_s = reference_law(c, x, comp.mu if compensated else None, comp.var, ctrl.K_c, ctrl.K_max, lo, hi)
                assert np.array_equal(u, want_u, equal_nan=True) and np.array_equal(ctrl.s, want_s, equal_nan=True), (
                    case,
                    n,
                    compensated,
                    limits,
                    it,
                )
                assert not np.array_equal(u, np.zeros(n)) or limits == "zero"
