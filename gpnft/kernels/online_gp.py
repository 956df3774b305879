"""The online GP's step (gpnft/gp/online.py, docs/gp-speed.md) in two compiled calls around NumPy's exp.

Per control step k the online GP evaluates its inputs twice: at the label's input (step k-1's input
with its q'' slot set to q''_k, whose label d_{k-1} = q''_k - H0_{k-1}^-1 u_{k-1} is known now) and at
step k's input; :func:`gpnft.kernels.gp_inputs.inputs` does both (log-kernels of the offline prior and
the Fourier features), the caller applies exp, and :func:`step` does the update with the pending label
(Cholesky solve for H0^-1 u, forgetting, gain, rank-one updates of W and of the symmetric P, both
triangles) and the prediction at step k. :func:`remember` keeps H0_k and u_k for the next label.

Inner loops run over contiguous memory with independent accumulators (so the compiler can vectorise
them without reassociating sums); the results equal the NumPy/BLAS path to rounding
(tests/test_kernels.py), not bit for bit (BLAS sums in another order).
"""

from __future__ import annotations

import math

import numpy as np

from .gp_inputs import (  # noqa: I001
    ACC,
    ALPHA,
    AMP2,
    CALIBRATE,
    INNOV2,
    LABELS,
    LAM,
    M1,
    MEAN_LAB,
    MU_OFF,
    NOISE2,
    ON,
    PENDING,
    PHI,
    PLAIN,
    RES,
    RESCALE,
    SQRT_LAM,
    V_OFF,
    B,
    G,
    offline,
)
from .jit import device, kernel


@kernel
def remember(data, u, Hu, S):
    """Hu (n, n+1) = [H0_k | u_k] for the next step's label; the label is then pending."""
    n = u.shape[0]
    for i in range(n):
        for j in range(n):
            Hu[i, j] = data[3 * n + i * n + j]
        Hu[i, n] = u[i]
    S[PENDING] = 1.0


@kernel
def step(K, Phi, PT, Pmean, prior_s, W0, Wh, P0, Dh, V, S, Hu, data, variance, mean_out, var_out, series, k):
    """The pending label's update, then d̂_k (mean_out, n) and its variance (var_out, n) at step k's input.

    K (n (M+1), 2) exp'd offline kernel values and Phi (D, 2) features, column 0 the label's input,
    column 1 step k's. W = W0 + b Wh (D, n), P = P0 + alpha Dh (D, D), b and alpha in S. Row k of ``series``
    (if any) gets [D, labels used].
    """
    n = mean_out.shape[0]
    D = W0.shape[0]
    m1 = int(S[M1])
    if S[PENDING] != 0.0:
        _label(Hu, data, V, n)
        S[ALPHA] *= S[LAM]
        S[B] *= S[SQRT_LAM]
        offline(K, 0, PT, Pmean, prior_s, V, m1, n, False)
        q = _gain(Phi, 0, W0, Wh, P0, Dh, V, S, n, D, MEAN_LAB)
        s = q + S[NOISE2]
        lam = S[LAM]
        for i in range(n):
            r = V[RES, i] - V[MEAN_LAB, i]
            V[RES, i] = r
            V[INNOV2, i] = V[INNOV2, i] * lam + (r * r) * (1.0 - lam)
        cw = 1.0 / (s * S[B])
        for j in range(n):
            rj = cw * V[RES, j]
            for d in range(D):
                Wh[d, j] += V[G, d] * rj
        cp = -1.0 / (s * S[ALPHA])
        for d in range(D):
            gd = cp * V[G, d]
            for e in range(D):
                Dh[e, d] += V[G, e] * gd
        S[LABELS] += 1.0
        S[PENDING] = 0.0
        _fold(Dh, S, ALPHA)
        _fold(Wh, S, B)
    offline(K, 1, PT, Pmean, prior_s, V, m1, n, variance)
    q = _gain(Phi, 1, W0, Wh, P0, Dh, V, S, n, D, -1)
    for i in range(n):
        mean_out[i] = V[MU_OFF, i] + V[ON, i]
        v = V[V_OFF, i] + (q + S[NOISE2])
        if S[CALIBRATE] != 0.0:
            v += V[INNOV2, i]
        var_out[i] = v
    if k < series.shape[0]:
        series[k, 0] = D
        series[k, 1] = S[LABELS]


@device
def _fold(A, S, i):
    """A *= S[i] and S[i] = 1 once S[i] < S[RESCALE]: a forgetting scalar folded into its array before it underflows."""
    if S[i] < S[RESCALE]:
        a = S[i]
        for c in range(A.shape[1]):
            for r in range(A.shape[0]):
                A[r, c] *= a
        S[i] = 1.0


@device
def _label(Hu, data, V, n):
    """V[RES] (n,) = q''_k - H0^-1 u, by Cholesky in place on Hu = [H0 | u] (refreshed every step)."""
    for j in range(n):
        acc = Hu[j, j]
        for c in range(j):
            acc -= Hu[j, c] * Hu[j, c]
        Hu[j, j] = math.sqrt(acc)
        for i in range(j + 1, n):
            acc = Hu[i, j]
            for c in range(j):
                acc -= Hu[i, c] * Hu[j, c]
            Hu[i, j] = acc / Hu[j, j]
    for i in range(n):  # L y = u, then L^T x = y
        acc = Hu[i, n]
        for c in range(i):
            acc -= Hu[i, c] * Hu[c, n]
        Hu[i, n] = acc / Hu[i, i]
    for i in range(n - 1, -1, -1):
        acc = Hu[i, n]
        for c in range(i + 1, n):
            acc -= Hu[c, i] * Hu[c, n]
        Hu[i, n] = acc / Hu[i, i]
    for i in range(n):
        V[RES, i] = data[2 * n + i] - Hu[i, n]


@device
def _gain(Phi, r, W0, Wh, P0, Dh, V, S, n, D, mean_row):
    """At phi = Phi[:, r]: V[ON] = phi W (n,), V[G] = P phi (D,); returns phi P phi (BLAS products on
    the contiguous copy V[PHI] of phi). With ``mean_row`` >= 0 also V[mean_row] = offline mean + phi W."""
    b, alpha = S[B], S[ALPHA]
    phi, acc_n, acc_d = V[PHI, :D], V[ACC, :n], V[ACC, :D]
    for d in range(D):
        phi[d] = Phi[d, r]
    np.dot(phi, Wh, acc_n)
    for j in range(n):
        V[ON, j] = b * acc_n[j]
    if S[PLAIN] == 0.0:
        np.dot(phi, W0, acc_n)
        for j in range(n):
            V[ON, j] += acc_n[j]
    if mean_row >= 0:
        for j in range(n):
            V[mean_row, j] = V[MU_OFF, j] + V[ON, j]
    np.dot(Dh, phi, acc_d)
    for e in range(D):
        V[G, e] = alpha * acc_d[e]
    if S[PLAIN] != 0.0:
        a2 = S[AMP2]
        for e in range(D):
            V[G, e] += a2 * phi[e]
    else:
        np.dot(P0, phi, acc_d)
        for e in range(D):
            V[G, e] += acc_d[e]
    q = 0.0
    for e in range(D):
        q += phi[e] * V[G, e]
    return q
