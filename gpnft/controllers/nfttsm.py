"""Non-singular fixed-time terminal sliding mode control, law (25) (SPEC sections 2-3).

With ``compensator=None`` this is the paper's "u_wGPR" (mu = 0, K_GP = K_c); with an estimator of d
(gpnft/controllers/estimators.py) it is law (25) with mu = d̂ and K_GP = clip(K_c + k_var var, K_max):
GP-NFTTSM with the GP's mean and variance, TDE, the ESO, the ESO on the GP's residual.
"""

from __future__ import annotations

from dataclasses import asdict

import numpy as np

from ..config import NFTTSMConfig
from .base import Controller, StepInput
from .estimators import Estimator, as_estimator

TINY = np.finfo(float).tiny


def surface_terms(c: NFTTSMConfig, d1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """r(δ1) δ1 and its derivative (R̄ + R) per axis, for arrays of any shape (allocating)."""
    a = np.abs(d1)
    A = c.alpha * a**c.p + c.beta * a**c.e
    k = c.r * c.rho2
    rd = np.sign(d1) * A**k
    a_safe = np.maximum(a, TINY)
    dA = (c.p * c.alpha * a**c.p + c.e * c.beta * a**c.e) / a_safe
    return rd, k * A ** (k - 1.0) * dA


def surface(c: NFTTSMConfig, d1: np.ndarray, d2: np.ndarray) -> np.ndarray:
    """s = r(δ1) δ1 + sig^ρ2(δ2)."""
    rd, _ = surface_terms(c, d1)
    return rd + np.sign(d2) * np.abs(d2) ** c.rho2


class NFTTSM(Controller):
    name = "nfttsm"

    def __init__(self, cfg: NFTTSMConfig, compensator: Estimator | object | None = None, name: str | None = None):
        """``compensator``: an Estimator, or a GP model (wrapped), or None (no compensation)."""
        self.cfg = cfg
        self.compensator = self.estimator = as_estimator(compensator)
        self.has_estimate = compensator is not None
        if name:
            self.name = name

    def reset(self, n, dt, u_low, u_high):
        super().reset(n, dt, u_low, u_high)
        c = self.cfg
        self.K_c = np.asarray(c.K_c, dtype=float)
        self.K_max = np.asarray(c.K_max, dtype=float)
        self.K = self.K_c.copy()
        names = "d1 d2 a1 t1 t2 A rd RR sg b2 sg2 v w inv tmp".split()
        self._b = {k: np.zeros(n) for k in names}
        self.mu[:] = 0.0
        self.var[:] = 0.0
        if self.compensator is not None:
            self.compensator.prepare(n, dt, self.u_low, self.u_high)

    def compute(self, x: StepInput, u: np.ndarray) -> None:
        c, b = self.cfg, self._b
        d1, d2, a1, t1, t2, A = b["d1"], b["d2"], b["a1"], b["t1"], b["t2"], b["A"]
        rd, RR, sg, b2, sg2, v, w, inv, tmp = (b[k] for k in ("rd", "RR", "sg", "b2", "sg2", "v", "w", "inv", "tmp"))
        k = c.r * c.rho2
        np.subtract(x.q, x.qr, out=d1)
        np.subtract(x.qd, x.qrd, out=d2)
        # r(δ1) δ1 = sign(δ1) A^(r ρ2), A = α|δ1|^p + β|δ1|^e
        np.abs(d1, out=a1)
        np.power(a1, c.p, out=t1)
        t1 *= c.alpha
        np.power(a1, c.e, out=t2)
        t2 *= c.beta
        np.add(t1, t2, out=A)
        np.power(A, k, out=rd)
        np.sign(d1, out=sg)
        rd *= sg
        # (R̄+R) = k A^(k-1) (p α|δ1|^p + e β|δ1|^e) / |δ1|; exactly 0 at δ1 = 0 (0/tiny = 0)
        t1 *= c.p
        t2 *= c.e
        np.add(t1, t2, out=RR)
        np.maximum(a1, TINY, out=a1)
        RR /= a1
        np.power(A, k - 1.0, out=tmp)
        RR *= tmp
        RR *= k
        # s = r δ1 + sig^ρ2(δ2)
        np.abs(d2, out=b2)
        np.sign(d2, out=sg2)
        s = self.s
        np.power(b2, c.rho2, out=s)
        s *= sg2
        s += rd
        # u_eq bracket: -(1/ρ2)(R̄+R) sig^(2-ρ2)(δ2) + q_d'' - μ
        np.power(b2, 2.0 - c.rho2, out=tmp)
        tmp *= sg2
        tmp *= RR
        np.multiply(tmp, -1.0 / c.rho2, out=v)
        v += x.qrdd
        if self.compensator is not None:
            self.compensator.predict_step(x, self.mu, self.var)
            v -= self.mu
            np.multiply(self.var, c.k_var, out=self.K)
            self.K += self.K_c
            np.minimum(self.K, self.K_max, out=self.K)
        # u_sw bracket: -(1/ρ2) Δ2^-1 [sig^ρ4(ρ5 sig^ρ1(s) + ρ6 sig^ρ3(s)) + K s]
        np.abs(s, out=tmp)
        np.power(tmp, c.rho1, out=w)
        w *= c.rho5
        np.power(tmp, c.rho3, out=tmp)
        tmp *= c.rho6
        w += tmp
        np.power(w, c.rho4, out=w)
        np.sign(s, out=tmp)
        w *= tmp
        np.multiply(self.K, s, out=tmp)
        w += tmp
        np.maximum(b2, c.eps, out=inv)
        np.power(inv, 1.0 - c.rho2, out=inv)
        w *= inv
        w *= 1.0 / c.rho2
        v -= w
        np.dot(x.H0, v, out=u)
        np.clip(u, self.u_low, self.u_high, out=u)
        if self.compensator is not None:
            self.compensator.after_step(x, u, v)  # u = H0 v: v is the commanded nominal acceleration

    def params(self) -> dict:
        est = self.compensator.name if self.compensator is not None else "none"
        return {"law": "NFTTSM (25)", **asdict(self.cfg), "estimator": est, "compensated": self.compensator is not None}
