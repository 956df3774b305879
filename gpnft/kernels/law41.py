"""Law (41) (gpnft/controllers/eso_ntsm.py, docs/theory.md#baseline-41) and the extended state observer
(gpnft/controllers/eso.py) as compiled calls around the NumPy product u = H0 v.

``command`` computes s and v per axis in the NumPy path's order of operations; the caller computes
u = H0 v with NumPy (the same BLAS call as the NumPy path) and ``finish`` negates and clips u and
writes a = -v, the law's unclipped nominal acceleration. ``eso_update`` advances the observer with
a when no actuator saturated (it returns False otherwise, and the caller solves H0 b = u and calls
``eso_update_b``). As for law (25) (gpnft/kernels/law25.py), the one operation the two paths do
not share is the elementary functions: the compiled code calls the C library's pow and tanh, NumPy
its own SIMD ones on CPUs with AVX-512, which differ in the last bit for a few per cent of arguments;
with the C library's in both the two are equal bit for bit (tests/test_kernels.py).
"""

from __future__ import annotations

import math

import numpy as np

from .jit import device, kernel
from .law25 import _maximum, _minimum, _pw, _sign, reference_acceleration, tracking_errors

# rows of the constants array C (each (n,)): gains, exponents, limits and the observer's coefficients
# (SW_EXP, SW_SCALE: the switching factor's exponent and extra scale, 1 - γ and 1 as derived, γ - 1 and (γ/σ)²
# as printed: docs/theory.md#baseline-41)
(K1, K2, GAMMA, SW_EXP, TWO_M_GAMMA, INV_SIGMA, INV_RHO, XI, EPS, SIGMA_GAMMA, ULOW, UHIGH, FAST_POW,
 W3, W3SQ, DTW3, DT, SW_SCALE) = range(18)  # fmt: skip
ROWS = 18


def constants(c, n: int, u_low: np.ndarray, u_high: np.ndarray, dt: float, fast_pow: bool) -> np.ndarray:
    """C (ROWS, n) of an ESONTSMConfig ``c`` (the same Python floats the NumPy path computes): the
    observer's rows (:func:`observer_constants`) and the law's."""
    C = observer_constants(c.observer_bandwidth, dt, n, u_low, u_high)
    printed = c.switching_factor == "printed"
    rows = {
        K1: c.K1, K2: c.K2, GAMMA: c.gamma, SW_EXP: c.gamma - 1.0 if printed else 1.0 - c.gamma,
        SW_SCALE: (c.gamma / c.sigma) ** 2 if printed else 1.0, TWO_M_GAMMA: 2.0 - c.gamma,
        INV_SIGMA: 1.0 / c.sigma, INV_RHO: 1.0 / c.rho, XI: c.xi, EPS: c.eps, SIGMA_GAMMA: c.sigma / c.gamma,
        FAST_POW: float(fast_pow),
    }  # fmt: skip
    for r, value in rows.items():
        C[r] = value
    return C


def observer_constants(bandwidth: float, dt: float, n: int, u_low: np.ndarray, u_high: np.ndarray) -> np.ndarray:
    """C (ROWS, n) with the rows the observer kernels read (limits, 3ω, 3ω², dt ω³, dt)."""
    w = bandwidth
    C = np.zeros((ROWS, n))
    C[ULOW], C[UHIGH], C[W3], C[W3SQ], C[DTW3], C[DT] = u_low, u_high, 3.0 * w, 3.0 * w * w, dt * w**3, dt
    return C


@kernel
def command(data, C, mu, s, v):
    """s (n,) and v (n,) from the StepInput block ``data`` and the estimate mu (n,): u = -H0 v before the clip."""
    n = s.shape[0]
    for i in range(n):
        fast = C[FAST_POW, i]
        d1, d2 = tracking_errors(data, n, i)
        a2 = abs(d2)
        sg = _sign(d2)
        si = ((_pw(a2, C[GAMMA, i], fast) * sg) * C[INV_SIGMA, i]) + d1
        s[i] = si
        vi = C[K1, i] * si + math.tanh(si * C[INV_RHO, i]) * C[K2, i]
        if C[XI, i] != 0.0:
            vi = vi + _sign(si) * C[XI, i]
        vi = vi * _pw(_maximum(a2, C[EPS, i]), C[SW_EXP, i], fast)
        vi = vi * C[SW_SCALE, i]  # 1.0 unless printed: exact
        vi = vi + _pw(a2, C[TWO_M_GAMMA, i], fast) * sg
        v[i] = ((vi * C[SIGMA_GAMMA, i]) + mu[i]) - reference_acceleration(data, n, i)


@kernel
def finish(C, u, v, a):
    """u = clip(-u) in place (NumPy's maximum, then minimum), a = -v."""
    for i in range(u.shape[0]):
        u[i] = _minimum(_maximum(-u[i], C[ULOW, i]), C[UHIGH, i])
        a[i] = -v[i]


@kernel
def eso_update(data, C, Z, u, a):
    """The observer Z (3, n) = [z1, z2, z3] one step on with b = a, unless an actuator saturated
    (u at a limit): then nothing changes and the result is False (the caller solves for b)."""
    n = u.shape[0]
    for i in range(n):
        if u[i] <= C[ULOW, i] or u[i] >= C[UHIGH, i]:
            return False
    _eso_step(data, C, Z, a, n)
    return True


@kernel
def eso_update_b(data, C, Z, b):
    """The observer Z (3, n) one step on with the input term b (n,)."""
    _eso_step(data, C, Z, b, b.shape[0])


@device
def _eso_step(data, C, Z, b, n):
    """z1 += dt (z2 + 3ω e), z2 += dt ((z3 + 3ω² e) + b), z3 += dt ω³ e (all from the old states), e = q - z1."""
    dt = C[DT, 0]
    for i in range(n):
        e = data[i] - Z[0, i]
        t1 = (e * C[W3, i] + Z[1, i]) * dt
        t2 = ((e * C[W3SQ, i] + Z[2, i]) + b[i]) * dt
        t3 = e * C[DTW3, i]
        Z[0, i] += t1
        Z[1, i] += t2
        Z[2, i] += t3
