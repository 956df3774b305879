"""Baseline (41): NTSM surface with an extended state observer (docs/theory.md#baseline-41).

    s = δ1 + (1/σ) sig^γ(δ2)
    u = -H0 [ z3 + (σ/γ) sig^(2-γ)(δ2) + (σ/γ) |δ2|^(1-γ) (K1 s + K2 tanh(s/ρ) + ξ sign(s)) - q_d'' ]

which makes s' = -(K1 s + K2 tanh(s/ρ) + ξ sign(s)) + (γ/σ)|δ2|^(γ-1) (d - z3). The printed
law's ξ is not defined in the paper; here it is an optional extra switching gain (0 = off).
|δ2| is floored at ``eps`` inside |δ2|^(1-γ), as for (25).
"""

from __future__ import annotations

from dataclasses import asdict

import numpy as np

from ..config import ESONTSMConfig
from .base import Controller, StepInput
from .eso import ESO


class ESONTSM(Controller):
    name = "eso-ntsm"
    has_estimate = True

    def __init__(self, cfg: ESONTSMConfig):
        self.cfg = cfg

    def reset(self, n, dt, u_low, u_high):
        super().reset(n, dt, u_low, u_high)
        self.K1 = np.asarray(self.cfg.K1, float)
        self.K2 = np.asarray(self.cfg.K2, float)
        self.eso = ESO(n, self.cfg.observer_bandwidth, dt)
        self._b = {k: np.zeros(n) for k in "d1 d2 a2 sg v tmp bu".split()}
        self._sat = np.zeros(n, dtype=bool)
        self._sat2 = np.zeros(n, dtype=bool)
        self.var[:] = 0.0

    def compute(self, x: StepInput, u: np.ndarray) -> None:
        c, b = self.cfg, self._b
        d1, d2, a2, sg, v, tmp, bu = (b[k] for k in ("d1", "d2", "a2", "sg", "v", "tmp", "bu"))
        if not self.eso.started:
            self.eso.start(x.q, x.qd)
        np.subtract(x.q, x.qr, out=d1)
        np.subtract(x.qd, x.qrd, out=d2)
        np.abs(d2, out=a2)
        np.sign(d2, out=sg)
        s = self.s
        np.power(a2, c.gamma, out=s)
        s *= sg
        s *= 1.0 / c.sigma
        s += d1
        # switching part: (σ/γ) max(|δ2|, eps)^(1-γ) (K1 s + K2 tanh(s/ρ) + ξ sign(s))
        np.multiply(s, 1.0 / c.rho, out=tmp)
        np.tanh(tmp, out=tmp)
        tmp *= self.K2
        np.multiply(self.K1, s, out=v)
        v += tmp
        if c.xi:
            np.sign(s, out=tmp)
            tmp *= c.xi
            v += tmp
        np.maximum(a2, c.eps, out=tmp)
        np.power(tmp, 1.0 - c.gamma, out=tmp)
        v *= tmp
        # + (σ/γ) sig^(2-γ)(δ2)
        np.power(a2, 2.0 - c.gamma, out=tmp)
        tmp *= sg
        v += tmp
        v *= c.sigma / c.gamma
        v += self.eso.z3
        v -= x.qrdd
        np.dot(x.H0, v, out=u)
        np.negative(u, out=u)
        np.copyto(self.mu, self.eso.z3)
        np.clip(u, self.u_low, self.u_high, out=u)
        # the observer's input term b = H0^-1 u_applied (= -v unless the actuators saturated)
        np.less_equal(u, self.u_low, out=self._sat)
        np.greater_equal(u, self.u_high, out=self._sat2)
        self._sat |= self._sat2
        if self._sat.any():
            bu[:] = np.linalg.solve(x.H0, u)
        else:
            np.negative(v, out=bu)
        self.eso.update(x.q, bu)

    def params(self) -> dict:
        return {"law": "ESO-NTSM (41)", **asdict(self.cfg)}
