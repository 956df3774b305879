"""Law (25) per axis in two compiled calls (docs/theory.md#law-25), the GP's estimate between them.

``surface`` computes, from the step's :class:`~gpnft.controllers.base.StepInput` block ``data``
(q, q', q''_{k-1}, H0, q_d, q_d', q_d'', C0 q' + g0; flat), the sliding variable s and the parts
of the command that do not depend on the estimate: the equivalent-control bracket
v = -(1/ρ2)(R̄+R) sig^(2-ρ2)(δ2) + q_d'', the switching term's sig^ρ4(ρ5 sig^ρ1(s) + ρ6 sig^ρ3(s))
and Δ2^-1 = max(|δ2|, ε)^(1-ρ2). ``command`` then subtracts d̂ = μ, forms K_GP = min(K_c + k_var σ²,
K_max) and v -= (1/ρ2) Δ2^-1 [sig^ρ4(...) + K s]; the caller computes u = H0 v (BLAS, as the
NumPy path) and ``clip`` keeps u within the actuator limits.

Every element sees the operations of ``NFTTSM.compute``'s NumPy path in the same order, with
NumPy's semantics for sign, maximum and minimum and, where this NumPy has them
(:func:`numpy_fast_powers`), its fast paths for exponents 2, 0.5 and -1 (x*x, sqrt(x), 1/x). The
one difference is pow itself: the compiled code calls the C library's, NumPy calls its own SIMD one
where the CPU has AVX-512 (SVML); the two differ in the last bit for a few per cent of arguments, and
on CPUs without AVX-512 they are the same function.
"""

from __future__ import annotations

import math
from functools import cache

import numpy as np

from .jit import device, kernel

# rows of the constants array C (each (n,), one value per axis)
(ALPHA, BETA, P, E, RHO2, TWO_M_RHO2, ONE_M_RHO2, KEXP, KEXP_M1, RHO1, RHO3, RHO5, RHO6, M_INV_RHO2, RHO4,
 INV_RHO2, KVAR, KC, KMAX, FLOOR1, FLOOR2, ULOW, UHIGH, FAST_POW) = range(24)  # fmt: skip
ROWS = 24
# rows of the work array W (3, n): v, the switching term's sig^ρ4(...) part, Δ2^-1
V, SWITCH, INV_DELTA2 = range(3)


def constants(c, n: int, u_low: np.ndarray, u_high: np.ndarray) -> np.ndarray:
    """C (ROWS, n) of an NFTTSMConfig ``c`` (the same Python floats the NumPy path uses)."""
    k = c.r * c.rho2
    tiny = np.finfo(float).tiny
    rows = {
        ALPHA: c.alpha, BETA: c.beta, P: c.p, E: c.e, RHO2: c.rho2, TWO_M_RHO2: 2.0 - c.rho2,
        ONE_M_RHO2: 1.0 - c.rho2, KEXP: k, KEXP_M1: k - 1.0, RHO1: c.rho1, RHO3: c.rho3, RHO5: c.rho5,
        RHO6: c.rho6, M_INV_RHO2: -1.0 / c.rho2, RHO4: c.rho4, INV_RHO2: 1.0 / c.rho2, KVAR: c.k_var,
        KC: c.K_c, KMAX: c.K_max, FLOOR1: tiny, FLOOR2: c.eps, ULOW: u_low, UHIGH: u_high,
        FAST_POW: float(numpy_fast_powers()),
    }  # fmt: skip
    C = np.zeros((ROWS, n))
    for r, value in rows.items():
        C[r] = value
    return C


@cache
def numpy_fast_powers() -> bool:
    """Whether this NumPy's ``power`` with a 0-d exponent of 2, 0.5 or -1 computes x*x, sqrt(x) or 1/x
    (NumPy 2.4 does, 2.0 calls pow): probed once on 4096 numbers, so the kernel does the same."""
    x = np.random.default_rng(0).random(4096) * 3.0 + 1e-3
    return bool(
        np.array_equal(np.power(x, np.array(2.0)), x * x)
        and np.array_equal(np.power(x, np.array(0.5)), np.sqrt(x))
        and np.array_equal(np.power(x, np.array(-1.0)), 1.0 / x)
    )


@device
def _pw(x, e, fast):
    if fast != 0.0:
        if e == 2.0:
            return x * x
        if e == 0.5:
            return math.sqrt(x) if x >= 0.0 else math.nan
        if e == -1.0:
            return 1.0 / x
    return x**e


@device
def _sign(x):
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0 if x == 0.0 else x


@device
def _maximum(a, b):
    return a if (a >= b or a != a) else b


@device
def _minimum(a, b):
    return a if (a <= b or a != a) else b


@device
def tracking_errors(data, n, i):
    """(δ1, δ2) = (q_i - q_d,i, q'_i - q_d',i) from the StepInput block ``data`` of n axes."""
    ref = 3 * n + n * n  # [q, q', q''_{k-1}, H0 (n x n), q_d, q_d', q_d'', ...]
    return data[i] - data[ref + i], data[n + i] - data[ref + n + i]


@device
def reference_acceleration(data, n, i):
    """q_d''_i from the StepInput block ``data`` of n axes (the layout of :func:`tracking_errors`)."""
    return data[3 * n + n * n + 2 * n + i]


@kernel
def surface(data, C, W, s):
    """s (n,) and W (3, n) = [v without μ, sig^ρ4(...) part of the switching term, Δ2^-1] from ``data``."""
    n = s.shape[0]
    for i in range(n):
        fast = C[FAST_POW, i]
        d1, d2 = tracking_errors(data, n, i)
        a1 = abs(d1)
        a2 = abs(d2)
        sg1 = _sign(d1)
        sg2 = _sign(d2)
        p0 = _pw(a1, C[P, i], fast) * C[ALPHA, i]
        p1 = _pw(a2, C[RHO2, i], fast)
        p2 = _pw(a1, C[E, i], fast) * C[BETA, i]
        p3 = _pw(a2, C[TWO_M_RHO2, i], fast)
        a1s = _maximum(a1, C[FLOOR1, i])
        a2s = _maximum(a2, C[FLOOR2, i])
        A = p0 + p2
        inv = _pw(a2s, C[ONE_M_RHO2, i], fast)
        Ak = _pw(A, C[KEXP, i], fast)
        Akm1 = _pw(A, C[KEXP_M1, i], fast)
        rr = (((p0 * C[P, i] + p2 * C[E, i]) / a1s) * Akm1) * C[KEXP, i]
        si = p1 * sg2 + Ak * sg1
        w2 = ((p3 * sg2) * rr) * C[M_INV_RHO2, i]
        a_s = abs(si)
        w0 = _pw(a_s, C[RHO1, i], fast) * C[RHO5, i]
        w1 = _pw(a_s, C[RHO3, i], fast) * C[RHO6, i]
        s[i] = si
        W[V, i] = w2 + reference_acceleration(data, n, i)
        W[SWITCH, i] = _pw(w0 + w1, C[RHO4, i], fast) * _sign(si)
        W[INV_DELTA2, i] = inv


@kernel
def command(C, W, s, K, mu, var, compensated):
    """v = W[V] (n,) in place: minus μ and the switching term; K (n,) = K_GP when ``compensated``."""
    for i in range(s.shape[0]):
        v = W[V, i]
        if compensated:
            v = v - mu[i]
            K[i] = _minimum(var[i] * C[KVAR, i] + C[KC, i], C[KMAX, i])
        w = W[SWITCH, i] + K[i] * s[i]
        W[V, i] = v - (w * W[INV_DELTA2, i]) * C[INV_RHO2, i]


@kernel
def clip(u, C):
    """u (n,) = min(max(u, u_low), u_high) in place (NumPy's maximum, then minimum)."""
    for i in range(u.shape[0]):
        u[i] = _minimum(_maximum(u[i], C[ULOW, i]), C[UHIGH, i])
