"""Baseline (42): adaptive non-singular fast terminal sliding mode (docs/theory.md#baseline-42).

    s = δ1 + k1 sig^ξ2(δ1) + k2 sig^ξ1(δ2)
    u = H0 q_d'' + C0 q' + g0 - H0 (1/(ξ1 k2)) (1 + ξ2 k1 |δ1|^(ξ2-1)) sig^(2-ξ1)(δ2)
        - H0 [k s + (b̂0 + b̂1 |q| + b̂2 |q'|² + ς) sgn(s)]
    b̂0' = λ0 |s| |δ2|^(ξ2-1),  b̂1' = λ1 |s| |δ2|^(ξ2-1) |q|,  b̂2' = λ2 |s| |δ2|^(ξ2-1) |q'|²

sgn is sign(s) as printed, or sat(s/φ) with a boundary layer φ = ``boundary_layer`` > 0.
Readings (docs/theory.md#baseline-42): ``adaptive_exponent: xi1`` puts |δ2|^(ξ1-1) in the adaptive
laws in place of the printed |δ2|^(ξ2-1); ``norms: vector`` reads |q| and |q'|² as the Euclidean
norms ‖q‖ and ‖q'‖² (one value for every joint) in place of per-joint values.
The adaptive gains are integrated with explicit Euler; their rates are >= 0 by construction.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Literal

import numpy as np

from ..config.checks import check as _check
from ..config.checks import nonneg, positive
from ..config.rules import check_rules
from ..config.sections import controller_section
from .base import Controller, StepInput
from .registry import Law, register_law


@controller_section("anftsm")
@dataclass(frozen=True)
class ANFTSMConfig:
    """Baseline (42): adaptive non-singular fast terminal sliding mode."""

    xi1: float
    xi2: float
    varsigma: float = field(metadata=_check(nonneg))
    k1: float = field(metadata=_check(positive))
    k2: float = field(metadata=_check(positive))
    k: list[float] = field(metadata=_check(nonneg))
    lambda0: float = field(metadata=_check(nonneg))
    lambda1: float = field(metadata=_check(nonneg))
    lambda2: float = field(metadata=_check(nonneg))
    boundary_layer: float = field(default=0.0, metadata=_check(nonneg))
    eps: float = field(default=0.01, metadata=_check(positive))
    # readings of the adaptive laws (docs/theory.md#baseline-42): the exponent of |δ2| in them, "xi2"
    # (|δ2|^(ξ2-1), as printed) or "xi1" (|δ2|^(ξ1-1), the Lyapunov derivative's); and |q|, |q'|², "joint"
    # (per joint) or "vector" (the Euclidean norms ‖q‖, ‖q'‖², the same for every joint)
    adaptive_exponent: Literal["xi2", "xi1"] = "xi2"
    norms: Literal["joint", "vector"] = "joint"

    def check(self, source: str) -> None:
        rules = [
            ("xi1", lambda: 1 < self.xi1 < 2, "must satisfy 1 < xi1 < 2"),
            ("xi2", lambda: self.xi2 > self.xi1, "must satisfy xi2 > xi1"),
        ]
        check_rules(rules, "controllers.anftsm", source, "fast terminal surface")


class ANFTSM(Controller):
    name = "anftsm"

    def __init__(self, cfg: ANFTSMConfig):
        self.cfg = cfg

    def reset(self, n, dt, u_low, u_high):
        super().reset(n, dt, u_low, u_high)
        self.k = np.asarray(self.cfg.k, float)
        self.b0 = np.zeros(n)
        self.b1 = np.zeros(n)
        self.b2 = np.zeros(n)
        self._b = {k: np.zeros(n) for k in "d1 d2 a1 a2 sg1 sg2 v tmp gain sw aq aqd2 rate".split()}
        c = self.cfg
        self._adapt_exp = (c.xi1 if c.adaptive_exponent == "xi1" else c.xi2) - 1.0
        self._vector_norms = c.norms == "vector"

    def compute(self, x: StepInput, u: np.ndarray) -> None:
        c, b = self.cfg, self._b
        d1, d2, a1, a2, sg1, sg2, v, tmp = (b[k] for k in ("d1", "d2", "a1", "a2", "sg1", "sg2", "v", "tmp"))
        gain, sw, aq, aqd2, rate = (b[k] for k in ("gain", "sw", "aq", "aqd2", "rate"))
        np.subtract(x.q, x.qr, out=d1)
        np.subtract(x.qd, x.qrd, out=d2)
        np.abs(d1, out=a1)
        np.abs(d2, out=a2)
        np.sign(d1, out=sg1)
        np.sign(d2, out=sg2)
        s = self.s
        np.power(a1, c.xi2, out=s)
        s *= sg1
        s *= c.k1
        np.power(a2, c.xi1, out=tmp)
        tmp *= sg2
        tmp *= c.k2
        s += tmp
        s += d1
        # v = q_d'' - (1/(ξ1 k2)) (1 + ξ2 k1 |δ1|^(ξ2-1)) sig^(2-ξ1)(δ2) - [k s + gain sgn(s)]
        np.power(a1, c.xi2 - 1.0, out=v)
        v *= c.xi2 * c.k1
        v += 1.0
        np.power(a2, 2.0 - c.xi1, out=tmp)
        tmp *= sg2
        v *= tmp
        v *= -1.0 / (c.xi1 * c.k2)
        v += x.qrdd
        np.abs(x.q, out=aq)
        np.multiply(x.qd, x.qd, out=aqd2)
        if self._vector_norms:  # ‖q‖ and ‖q'‖² on every joint
            aq[:] = np.sqrt(np.dot(x.q, x.q))
            aqd2[:] = np.dot(x.qd, x.qd)
        np.multiply(self.b1, aq, out=gain)
        gain += self.b0
        np.multiply(self.b2, aqd2, out=tmp)
        gain += tmp
        gain += c.varsigma
        if c.boundary_layer > 0:
            np.multiply(s, 1.0 / c.boundary_layer, out=sw)
            np.clip(sw, -1.0, 1.0, out=sw)
        else:
            np.sign(s, out=sw)
        sw *= gain
        np.multiply(self.k, s, out=tmp)
        sw += tmp
        v -= sw
        np.dot(x.H0, v, out=u)
        u += x.bias0
        np.clip(u, self.u_low, self.u_high, out=u)
        # adaptation: rate = dt |s| |δ2|^(ξ2-1) (or ^(ξ1-1): adaptive_exponent)
        np.abs(s, out=rate)
        np.power(a2, self._adapt_exp, out=tmp)
        rate *= tmp
        rate *= self.dt
        np.multiply(rate, c.lambda0, out=tmp)
        self.b0 += tmp
        np.multiply(rate, aq, out=tmp)
        tmp *= c.lambda1
        self.b1 += tmp
        np.multiply(rate, aqd2, out=tmp)
        tmp *= c.lambda2
        self.b2 += tmp

    def params(self) -> dict:
        return {"law": "ANFTSM (42)", **asdict(self.cfg)}


register_law(
    Law("anftsm", "(42)", "anftsm", lambda cfg, est, name: ANFTSM(cfg), {"k": ("k",)}, ("none",),
        "adaptive non-singular fast terminal sliding mode")
)  # fmt: skip
