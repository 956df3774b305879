"""Non-singular fixed-time terminal sliding mode control, law (25) (docs/theory.md#surface, #law-25).

With ``estimator=None`` this is the paper's "u_wGPR" (mu = 0, K_GP = K_c); with an estimator of d
(gpnft/controllers/estimators.py) it is law (25) with mu = d̂ and K_GP = clip(K_c + k_var var, K_max):
GP-NFTTSM with the GP's mean and variance, TDE, the ESO, the ESO on the GP's residual.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from ..config.checks import check as _check
from ..config.checks import nonneg, positive
from ..config.rules import check_rules
from ..config.sections import controller_section
from ..kernels import law25
from .base import Controller, StepInput, clip_by_max_min
from .estimators import Estimator, StepGP, as_estimator
from .registry import ALL_ESTIMATORS, Law, register_law

TINY = np.finfo(float).tiny


@controller_section("nfttsm", required=True)
@dataclass(frozen=True)
class NFTTSMConfig:
    """Parameters of the control law (25) (docs/theory.md#law-25)."""

    alpha: float
    beta: float
    p: float
    e: float
    r: float
    rho1: float
    rho2: float
    rho3: float
    rho4: float
    rho5: float
    rho6: float
    eps: float = field(metadata=_check(positive))
    K_c: list[float] = field(metadata=_check(nonneg))
    k_var: float = field(default=0.0, metadata=_check(nonneg))
    K_max: list[float] = field(default_factory=lambda: [1.0e9], metadata=_check(positive))
    D_bar: float = 0.0
    theta: float = 0.5  # θ in (0, 1) of the fixed-time bound T_max (docs/theory.md#bound; gpnft/sim/bound.py)
    psi: float = 0.5  # ψ in (0, 1) of the same bound

    def check(self, source: str) -> None:
        """The exponent and gain conditions of the surface and law (docs/theory.md#law-25)."""
        c = self
        rules = [
            ("alpha", lambda: c.alpha > 0, "must be > 0"),
            ("beta", lambda: c.beta > 0, "must be > 0"),
            ("r", lambda: c.r > 1, "must be > 1"),
            ("rho2", lambda: c.rho2 > 1, "must be > 1"),
            ("e", lambda: c.e * c.r > 1, "must satisfy e*r > 1"),
            ("p", lambda: 1 / c.rho2 < c.p * c.r < 1, "must satisfy 1/rho2 < p*r < 1"),
            ("rho4", lambda: c.rho4 > 1, "must be > 1"),
            ("rho1", lambda: 0 < c.rho1 and c.rho4 * c.rho1 < 1, "must satisfy 0 < rho1 and rho4*rho1 < 1"),
            ("rho3", lambda: 1 < c.rho3 * c.rho4 < c.rho4, "must satisfy 1 < rho3*rho4 < rho4"),
            ("rho5", lambda: c.rho5 > 0, "must be > 0"),
            ("rho6", lambda: c.rho6 > 0, "must be > 0"),
            ("theta", lambda: 0 < c.theta < 1, "must be in (0, 1)"),
            ("psi", lambda: 0 < c.psi < 1, "must be in (0, 1)"),
        ]
        check_rules(rules, "controllers.nfttsm", source, "docs/theory.md#law-25")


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

    def __init__(self, cfg: NFTTSMConfig, estimator: Estimator | StepGP | None = None, name: str | None = None):
        """``estimator``: an Estimator of d, or a GP model (wrapped in GPEstimate), or None (no compensation)."""
        self.cfg = cfg
        self.estimator = as_estimator(estimator)
        self.has_estimate = estimator is not None
        if name:
            self.name = name

    def reset(self, n, dt, u_low, u_high):
        super().reset(n, dt, u_low, u_high)
        c = self.cfg
        self.K_c = np.asarray(c.K_c, dtype=float)
        self.K_max = np.asarray(c.K_max, dtype=float)
        self.K = self.K_c.copy()
        self.mu[:] = 0.0
        self.var[:] = 0.0
        if self.estimator is not None:
            self.estimator.prepare(n, dt, self.u_low, self.u_high)
        self._law = _LawBuffers(c, n, self.u_low, self.u_high)
        self._compiled = _compiled_law(c, n, self.u_low, self.u_high)

    def compute(self, x: StepInput, u: np.ndarray) -> None:
        """Law (25) into u: three compiled calls and one BLAS product (gpnft/kernels/law25.py), or where
        numba is absent the NumPy path of :meth:`compute_numpy`."""
        k = self._compiled
        if k is None:
            self.compute_numpy(x, u)
            return
        surface, command, clip, C, W = k
        est = self.estimator
        surface(x.data, C, W, self.s)
        if est is not None:
            est.predict_step(x, self.mu, self.var)
        command(C, W, self.s, self.K, self.mu, self.var, est is not None)
        v = W[law25.V]
        _dot(x.H0, v, u)
        if clip is not None:
            clip(u, C)
        else:
            np.clip(u, self.u_low, self.u_high, out=u)
        if est is not None:
            est.after_step(x, u, v)

    def compute_numpy(self, x: StepInput, u: np.ndarray) -> None:
        """Law (25) into u: 37 numpy calls on the contiguous views of :class:`_LawBuffers` (rows of the
        same operation stacked into one call; every element sees the same operations, in the same
        order, as the one-row-at-a-time form in :func:`surface_terms`)."""
        L = self._law
        (D, AD, SG, P, P0, P1, P2, P3, FB, a1s, A, A2, inv, Ak, Akm1, as1, as2,
         W, W0, W1, W2, sg1, sg2, RR, v, w, sgs, tmp) = L.views  # fmt: skip
        ab, pe, floor, kk, r56m, r4, kvar, i2 = L.consts
        s, K = self.s, self.K
        _sub(x.pos_vel, x.ref_pos_vel, D)  # δ1 = q - q_d, δ2 = q' - q_d'
        _abs(D, AD)
        _sign(D, SG)
        for b, e, o in L.pow1:
            _pow(b, e, o)  # |δ1|^p, |δ2|^ρ2, |δ1|^e, |δ2|^(2-ρ2)
        _mul(P, ab, P)  # α|δ1|^p, |δ2|^ρ2, β|δ1|^e, |δ2|^(2-ρ2)  (x 1.0 is exact)
        _max(AD, floor, out=FB)  # max(|δ1|, tiny), max(|δ2|, eps)
        _add(P0, P2, A)  # A = α|δ1|^p + β|δ1|^e
        A2[:] = A
        for b, e, o in L.pow2:
            _pow(b, e, o)  # max(|δ2|, eps)^(1-ρ2) (= Δ2^-1 per axis), A^k, A^(k-1)
        _mul(P, pe, P)  # p α|δ1|^p, ., e β|δ1|^e, .
        _add(P0, P2, RR)
        _div(RR, a1s, RR)
        _mul(RR, Akm1, RR)
        _mul(RR, kk, RR)  # (R̄+R) = k A^(k-1) (p α|δ1|^p + e β|δ1|^e) / |δ1|; exactly 0 at δ1 = 0
        _mul(P1, sg2, s)
        _mul(Ak, sg1, tmp)  # r(δ1) δ1 = sign(δ1) A^k, k = r ρ2
        _add(s, tmp, s)  # s = r(δ1) δ1 + sig^ρ2(δ2)
        _mul(P3, sg2, W2)
        _mul(W2, RR, W2)  # sig^(2-ρ2)(δ2) (R̄+R)
        _abs(s, as1)
        as2[:] = as1
        for b, e, o in L.pow3:
            _pow(b, e, o)  # |s|^ρ1, |s|^ρ3
        _mul(W, r56m, W)  # ρ5|s|^ρ1, ρ6|s|^ρ3, -(1/ρ2)(R̄+R) sig^(2-ρ2)(δ2)
        _add(W2, x.qrdd, v)  # u_eq bracket: -(1/ρ2)(R̄+R) sig^(2-ρ2)(δ2) + q_d'' (- μ below)
        if self.estimator is not None:
            self.estimator.predict_step(x, self.mu, self.var)
            _sub(v, self.mu, v)
            _mul(self.var, kvar, K)
            _add(K, self.K_c, K)
            _min(K, self.K_max, out=K)  # K_GP = min(K_c + k_var var, K_max)
        # u_sw bracket: (1/ρ2) Δ2^-1 [sig^ρ4(ρ5 sig^ρ1(s) + ρ6 sig^ρ3(s)) + K s]
        _add(W0, W1, w)
        _pow(w, r4, w)
        _sign(s, sgs)
        _mul(w, sgs, w)
        _mul(K, s, tmp)
        _add(w, tmp, w)
        _mul(w, inv, w)
        _mul(w, i2, w)
        _sub(v, w, v)
        _dot(x.H0, v, u)
        if L.clip_by_max_min:
            _max(u, self.u_low, out=u)
            _min(u, self.u_high, out=u)
        else:
            np.clip(u, self.u_low, self.u_high, out=u)
        if self.estimator is not None:
            self.estimator.after_step(x, u, v)  # u = H0 v: v is the commanded nominal acceleration

    def params(self) -> dict:
        est = self.estimator.name if self.estimator is not None else "none"
        return {"law": "NFTTSM (25)", **asdict(self.cfg), "estimator": est, "compensated": self.estimator is not None}


# np.power with a scalar exponent of 2, 0.5 or -1 computes x*x, sqrt(x) or 1/x on NumPy 2.4 (2.0 calls
# pow), which can differ in the last bit from pow(): such rows are never stacked into one array-exponent call
FAST_EXPONENTS = (2.0, 0.5, -1.0)
_sub, _abs, _sign, _pow, _mul, _add, _div = np.subtract, np.absolute, np.sign, np.power, np.multiply, np.add, np.divide
_dot, _max, _min = np.dot, np.maximum, np.minimum


def power_rows(base: np.ndarray, exps: tuple[float, ...], out: np.ndarray) -> list[tuple]:
    """(base, exponent, out) calls giving out[i] = base[i] ** exps[i] exactly as np.power(base[i], exps[i])
    with a scalar exponent would: one call with an exponent array, or one per row (0-d exponents)."""
    n = base.shape[1]
    if n > 1 and not any(e in FAST_EXPONENTS for e in exps):
        return [(base, _rows(exps, n), out)]
    return [(base[i], np.array(float(e)), out[i]) for i, e in enumerate(exps)]


def _rows(values, n: int) -> np.ndarray:
    return np.repeat(np.asarray(values, dtype=float)[:, None], n, axis=1)


def _compiled_law(c: NFTTSMConfig, n: int, u_low: np.ndarray, u_high: np.ndarray) -> tuple | None:
    """(surface, command, clip or None, C, W) of gpnft/kernels/law25.py, compiled and called once on
    scratch arrays (so no step pays for compilation), or None when kernels are off."""
    surface, command, clip = law25.surface.get(), law25.command.get(), law25.clip.get()
    if surface is None:
        return None
    C, W = law25.constants(c, n, u_low, u_high), np.zeros((3, n))
    scratch, one = StepInput(n), np.zeros(n)
    surface(scratch.data, C, W, one)
    command(C, W, one, one.copy(), one, one, True)
    by_max_min = clip_by_max_min(u_low, u_high)
    if by_max_min:
        clip(one, C)
    W[:] = 0.0
    return surface, command, clip if by_max_min else None, C, W


class _LawBuffers:
    """The preallocated arrays of law (25) for n axes: stacked rows, their views and constant rows."""

    def __init__(self, c: NFTTSMConfig, n: int, u_low: np.ndarray, u_high: np.ndarray):
        k = c.r * c.rho2
        z = np.zeros
        D, AD, SG = z((2, n)), z((2, n)), z((2, n))  # δ1 δ2; |δ1| |δ2|; sign(δ1) sign(δ2)
        P = z((4, n))  # |δ1|^p, |δ2|^ρ2, |δ1|^e, |δ2|^(2-ρ2), then scaled in place
        Y = z((4, n))  # max(|δ1|, tiny), max(|δ2|, eps), A, A
        Z = z((3, n))  # max(|δ2|, eps)^(1-ρ2), A^k, A^(k-1)
        S2 = z((2, n))  # |s| twice
        W = z((3, n))  # |s|^ρ1, |s|^ρ3, sig^(2-ρ2)(δ2)(R̄+R), then scaled in place
        RR, v, w, sgs, tmp = (z(n) for _ in range(5))
        self.pow1 = power_rows(AD, (c.p, c.rho2), P[:2]) + power_rows(AD, (c.e, 2.0 - c.rho2), P[2:])
        self.pow2 = power_rows(Y[1:], (1.0 - c.rho2, k, k - 1.0), Z)
        self.pow3 = power_rows(S2, (c.rho1, c.rho3), W[:2])
        self.consts = (
            _rows((c.alpha, 1.0, c.beta, 1.0), n), _rows((c.p, 1.0, c.e, 1.0), n), _rows((TINY, c.eps), n),
            np.full(n, k), _rows((c.rho5, c.rho6, -1.0 / c.rho2), n), np.array(c.rho4), np.full(n, c.k_var),
            np.full(n, 1.0 / c.rho2),
        )  # fmt: skip
        self.views = (
            D, AD, SG, P, P[0], P[1], P[2], P[3], Y[:2], Y[0], Y[2], Y[3], Z[0], Z[1], Z[2], S2[0], S2[1],
            W, W[0], W[1], W[2], SG[0], SG[1], RR, v, w, sgs, tmp,
        )  # fmt: skip
        self.clip_by_max_min = clip_by_max_min(u_low, u_high)


register_law(
    Law("nfttsm", "(25)", "nfttsm", NFTTSM, {"alpha+beta": ("alpha", "beta")}, ALL_ESTIMATORS,
        "non-singular fixed-time terminal sliding mode, K_GP = clip(K_c + k_var var, K_max)")
)  # fmt: skip
