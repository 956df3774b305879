"""Baseline (41): NTSM surface with an extended state observer (docs/theory.md#baseline-41).

    s = δ1 + (1/σ) sig^γ(δ2)
    u = -H0 [ z3 + (σ/γ) sig^(2-γ)(δ2) + (σ/γ) |δ2|^(1-γ) (K1 s + K2 tanh(s/ρ) + ξ sign(s)) - q_d'' ]

which makes s' = -(K1 s + K2 tanh(s/ρ) + ξ sign(s)) + (γ/σ)|δ2|^(γ-1) (d - z3). With
``switching_factor: printed`` the factor (σ/γ)|δ2|^(1-γ) of the bracket is the print's (γ/σ)|δ2|^(γ-1)
instead (computed as (γ/σ)² |δ2|^(γ-1) inside the common σ/γ, the compiled path's order). The printed
law's ξ is not defined in the paper; here it is an optional extra switching gain (0 = off).
|δ2| is floored at ``eps`` inside |δ2|^(1-γ), as for (25). z3 is the printed law's estimate of d;
any estimator of gpnft/controllers/estimators.py may stand in its place (d̂ = ``mu``). The law has no
K_GP term: an estimator's variance is recorded, not used (docs/controllers.md).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Literal

import numpy as np

from ..config.checks import check as _check
from ..config.checks import nonneg, positive
from ..config.rules import check_rules
from ..config.sections import controller_section
from ..kernels import law25, law41
from .base import Controller, StepInput, clip_by_max_min
from .estimators import ESOEstimate, Estimator
from .registry import ALL_ESTIMATORS, Law, register_law


@controller_section("eso_ntsm")
@dataclass(frozen=True)
class ESONTSMConfig:
    """Baseline (41): NTSM surface with a third-order extended state observer."""

    sigma: float = field(metadata=_check(positive))
    gamma: float = field(metadata=_check(positive))
    K1: list[float] = field(metadata=_check(nonneg))
    K2: list[float] = field(metadata=_check(nonneg))
    rho: float = field(metadata=_check(positive))
    observer_bandwidth: float = field(metadata=_check(positive))
    xi: float = field(default=0.0, metadata=_check(nonneg))
    eps: float = field(default=0.01, metadata=_check(positive))
    # reading of the switching factor (docs/theory.md#baseline-41): "derived" (σ/γ)|δ2|^(1-γ), the one
    # that gives s' = -K1 s - K2 tanh(s/ρ); "printed" (γ/σ)|δ2|^(γ-1), as the damaged print reads
    switching_factor: Literal["derived", "printed"] = "derived"

    def check(self, source: str) -> None:
        rule = ("gamma", lambda: 1 < self.gamma < 2, "must satisfy 1 < gamma < 2")
        check_rules([rule], "controllers.eso_ntsm", source, "NTSM surface")


class ESONTSM(Controller):
    name = "eso-ntsm"

    def __init__(self, cfg: ESONTSMConfig, estimator: Estimator | None = None, name: str | None = None):
        """``estimator`` of d (default: the printed law's ESO at ``cfg.observer_bandwidth``)."""
        self.cfg = cfg
        self.estimator = estimator if estimator is not None else ESOEstimate(cfg.observer_bandwidth)
        self.has_estimate = self.estimator.name != "none"
        if name:
            self.name = name

    def reset(self, n, dt, u_low, u_high):
        super().reset(n, dt, u_low, u_high)
        self.K1 = np.asarray(self.cfg.K1, float)
        self.K2 = np.asarray(self.cfg.K2, float)
        self.estimator.prepare(n, dt, self.u_low, self.u_high)
        self._b = {k: np.zeros(n) for k in "d1 d2 a2 sg v tmp a".split()}
        self.mu[:] = 0.0
        self.var[:] = 0.0
        self._compiled = _compiled_law(self.cfg, n, self.u_low, self.u_high, dt)

    def compute(self, x: StepInput, u: np.ndarray) -> None:
        """Law (41) in two compiled calls around u = H0 v (gpnft/kernels/law41.py), or where numba is
        absent :meth:`compute_numpy`."""
        k = self._compiled
        if k is None:
            self.compute_numpy(x, u)
            return
        command, finish, C, v, a = k
        self.estimator.predict_step(x, self.mu, self.var)
        command(x.data, C, self.mu, self.s, v)
        _dot(x.H0, v, u)
        finish(C, u, v, a)
        self.estimator.after_step(x, u, a)

    def compute_numpy(self, x: StepInput, u: np.ndarray) -> None:
        c, b = self.cfg, self._b
        d1, d2, a2, sg, v, tmp, a = (b[k] for k in ("d1", "d2", "a2", "sg", "v", "tmp", "a"))
        self.estimator.predict_step(x, self.mu, self.var)
        np.subtract(x.q, x.qr, out=d1)
        np.subtract(x.qd, x.qrd, out=d2)
        np.abs(d2, out=a2)
        np.sign(d2, out=sg)
        s = self.s
        _pow(a2, c.gamma, out=s)
        s *= sg
        s *= 1.0 / c.sigma
        s += d1
        # switching part: (σ/γ) max(|δ2|, eps)^(1-γ) (K1 s + K2 tanh(s/ρ) + ξ sign(s))
        np.multiply(s, 1.0 / c.rho, out=tmp)
        _tanh(tmp, out=tmp)
        tmp *= self.K2
        np.multiply(self.K1, s, out=v)
        v += tmp
        if c.xi:
            np.sign(s, out=tmp)
            tmp *= c.xi
            v += tmp
        np.maximum(a2, c.eps, out=tmp)
        printed = c.switching_factor == "printed"
        _pow(tmp, c.gamma - 1.0 if printed else 1.0 - c.gamma, out=tmp)
        v *= tmp
        if printed:
            v *= (c.gamma / c.sigma) ** 2
        # + (σ/γ) sig^(2-γ)(δ2)
        _pow(a2, 2.0 - c.gamma, out=tmp)
        tmp *= sg
        v += tmp
        v *= c.sigma / c.gamma
        v += self.mu
        v -= x.qrdd
        _dot(x.H0, v, u)
        np.negative(u, out=u)
        np.clip(u, self.u_low, self.u_high, out=u)
        np.negative(v, out=a)  # u = H0 a before the clip
        self.estimator.after_step(x, u, a)

    def params(self) -> dict:
        law = "ESO-NTSM (41)" if self.estimator.name == "eso" else "NTSM (41)"
        return {"law": law, "estimator": self.estimator.name, **asdict(self.cfg)}


_pow, _tanh, _dot = np.power, np.tanh, np.dot  # module names, so a test can give both paths the same libm


def _compiled_law(c: ESONTSMConfig, n: int, u_low: np.ndarray, u_high: np.ndarray, dt: float) -> tuple | None:
    """(command, finish, C, v, a) of gpnft/kernels/law41.py, compiled and called once on scratch arrays,
    or None when kernels are off or a limit is a signed zero (np.clip differs there: the NumPy path runs)."""
    command, finish = law41.command.get(), law41.finish.get()
    if command is None or not clip_by_max_min(u_low, u_high):
        return None
    C = law41.constants(c, n, u_low, u_high, dt, law25.numpy_fast_powers())
    v, a, scratch, one = np.zeros(n), np.zeros(n), StepInput(n), np.zeros(n)
    command(scratch.data, C, one, one.copy(), v)
    finish(C, one, v, a)
    return command, finish, C, v, a


def _law41(cfg: ESONTSMConfig, est: Estimator | None, name: str) -> ESONTSM:
    from .estimators import NoEstimate

    return ESONTSM(cfg, est if est is not None else NoEstimate(), name)


register_law(
    Law("ntsm41", "(41)", "eso_ntsm", _law41, {"K": ("K1", "K2"), "sigma": ("sigma",)}, ALL_ESTIMATORS,
        "NTSM surface, the compensation d̂ inside the equivalent control")
)  # fmt: skip
