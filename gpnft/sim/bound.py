"""The fixed-time bound of law (25), Theorems 1-2 and (26) (docs/theory.md#bound).

With τ1 = 2^((1+ρ1ρ4)/(2ρ4)) ρ5, τ2 = 2^((1+ρ3ρ4)/(2ρ4)) ρ6 and θ, ψ in (0, 1):

    T1 = 2 n^(ρ4-1) / ((τ1 θ)^ρ4 (1 - ρ1ρ4)) + 2 n^(ρ4-1) / ((τ2 θ)^ρ4 (ρ3ρ4 - 1))
    T2 = 2 n^(r-1) / (2^((1+pr)/2) ψ α^r θ (1 - pr)) + 2 n^(r-1) / (2^((1+er)/2) ψ β^r θ (er - 1))

T1 bounds the reaching time of s, T2 the sliding time of δ1, both independent of the initial
state. The assumption behind them: the compensation residual d - μ stays bounded (the paper's
Lemma 1, |d - μ| <= ϑ Σ^(1/2) with probability η), so s reaches a neighbourhood Ω_s of 0 and δ1
a neighbourhood Ω_δ1 whose size grows with that residual, and the actuators never saturate.
T_max therefore bounds when |δ1| enters Ω_δ1, not when it falls below an arbitrary threshold:
a measured Tp (last time |δ1| > metrics.position_threshold) is comparable with it only where the
threshold lies outside Ω_δ1 (Tp = "never" is reported as not within the bound).
"""

from __future__ import annotations

import math

from ..controllers.nfttsm import NFTTSMConfig

LAW_25 = "NFTTSM (25)"


def fixed_time_bound(c: NFTTSMConfig, n: int, theta: float | None = None, psi: float | None = None) -> dict:
    """T1, T2, T_max (s) for the law (25) parameters c on n axes (θ, ψ default to c.theta, c.psi)."""
    th = c.theta if theta is None else theta
    ps = c.psi if psi is None else psi
    tau1 = 2.0 ** ((1.0 + c.rho1 * c.rho4) / (2.0 * c.rho4)) * c.rho5
    tau2 = 2.0 ** ((1.0 + c.rho3 * c.rho4) / (2.0 * c.rho4)) * c.rho6
    a = 2.0 * n ** (c.rho4 - 1.0)
    T1 = a / ((tau1 * th) ** c.rho4 * (1.0 - c.rho1 * c.rho4)) + a / ((tau2 * th) ** c.rho4 * (c.rho3 * c.rho4 - 1.0))
    b = 2.0 * n ** (c.r - 1.0)
    pr, er = c.p * c.r, c.e * c.r
    T2 = b / (2.0 ** ((1.0 + pr) / 2.0) * ps * c.alpha**c.r * th * (1.0 - pr)) + b / (
        2.0 ** ((1.0 + er) / 2.0) * ps * c.beta**c.r * th * (er - 1.0)
    )
    return {"theta": th, "psi": ps, "tau1": tau1, "tau2": tau2, "T1": T1, "T2": T2, "T_max": T1 + T2}


def psi_for(c: NFTTSMConfig, n: int, T_target: float, theta: float) -> float | None:
    """The ψ that makes T_max = T_target at this θ (T2 is proportional to 1/ψ), or None outside (0, 1)."""
    b = fixed_time_bound(c, n, theta, 1.0)
    rest = T_target - b["T1"]
    if rest <= 0:
        return None
    psi = b["T2"] / rest
    return psi if 0.0 < psi < 1.0 else None


def equal_theta_psi(c: NFTTSMConfig, n: int, T_target: float) -> float | None:
    """The θ = ψ in (0, 1) that gives T_max = T_target (T_max falls monotonically in θ = ψ), by bisection."""
    lo, hi = 1e-9, 1.0 - 1e-12
    if fixed_time_bound(c, n, hi, hi)["T_max"] > T_target:
        return None
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if fixed_time_bound(c, n, mid, mid)["T_max"] > T_target:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def bound_check(metrics: dict, c: NFTTSMConfig, n: int) -> dict:
    """Whether a run's Tp (max over axes) stays below T_max.

    ``within`` is True if Tp <= T_max, False if Tp > T_max or the error is still above the
    threshold at the end of a run at least T_max long, and None (undetermined) if the error is
    still above it at the end of a run shorter than T_max. Works on a metrics dict
    (gpnft/sim/metrics.py), so Monte Carlo and sweep code can call it on results that crossed a
    process boundary.
    """
    b = fixed_time_bound(c, n)
    tps = [a["Tp"] for a in metrics["axes"].values()]
    tp = None if any(v is None or math.isnan(v) for v in tps) else max(tps)
    if tp is not None:
        within = tp <= b["T_max"]
    else:
        within = False if metrics["duration"] >= b["T_max"] else None
    return {**b, "Tp_max": tp, "within": within}


def verdict(within: bool | None) -> str:
    """'yes', 'no' or 'undetermined' (the run ended before T_max with the error still above threshold)."""
    return "undetermined" if within is None else ("yes" if within else "no")
