"""The online GP's step (gpnft/gp/online.py, docs/gp-speed.md) in one compiled call, and the label's record.

Per control step k the online GP evaluates its inputs twice: at the label's input (step k-1's input
with its q'' slot set to q''_k, whose label d_{k-1} = q''_k - H0_{k-1}^-1 u_{k-1} is known now) and at
step k's input. :func:`predict` builds both (log-kernels of the offline prior and Fourier features,
:func:`gpnft.kernels.gp_inputs.fill_inputs`, with the vectorised exp and cos of
:mod:`gpnft.kernels.vecmath`), does the update with the pending label (Cholesky solve for H0^-1 u,
forgetting, gain, rank-one updates of W and of the symmetric P, both triangles) and the prediction at
step k. :func:`remember` keeps H0_k and u_k for the next label.

Inner loops run over contiguous memory with independent accumulators (so the compiler can vectorise
them without reassociating sums); the results equal the NumPy/BLAS path to rounding
(tests/test_kernels.py), not bit for bit (BLAS sums in another order, exp and cos to one ulp).
"""

from __future__ import annotations

import math

import numpy as np

from .gp_inputs import (  # noqa: I001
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
    PENDING,
    PLAIN,
    RES,
    RESCALE,
    ROWS,
    SQRT_LAM,
    V_OFF,
    B,
    fill_inputs,
    offline,
)
from .jit import device, kernel
from .vecmath import cos_block, exp_block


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
def predict(data, t, gather, freq, x_mean, feat, C, Wc, bsq, const, out, bits, PT, Pmean, prior_s, W0, Wh, P0, Dh, V, Y, Z, S, Hu,
            variance, mean_out, var_out, series, k):  # fmt: skip
    """Step k: both inputs, the pending label's update, then d̂_k (mean_out, n) and its variance (var_out, n).

    out (R + D, 2): rows :R the offline log-kernels, then kernel values, rows R: the Fourier arguments,
    then features; column 0 the label's input, column 1 step k's (:func:`gp_inputs.fill_inputs`). W = W0
    + b Wh (D, n), P = P0 + alpha Dh (D, D), b and alpha in S. One pass over Dh and Wh serves both inputs:
    with g = P' φ_L (P' the covariance after forgetting) and s = φ_L·g + noise², the update is
    W += g r^T / s, P -= g g^T / s, so at step k's input φ_C the new mean is φ_C·W' = φ_C·W + (φ_C·g) r / s
    and φ_C^T P φ_C = φ_C^T P' φ_C - (φ_C·g)² / s, from the products taken before the update. Y (2, D, 2)
    and Z (2, 2, n) are work memory; ``bits`` (int64, >= 2 R) too. Row k of ``series`` (if
    any) gets [D, labels used].
    """
    n = mean_out.shape[0]
    D = W0.shape[0]
    m1 = int(S[M1])
    rows = int(S[ROWS])
    fill_inputs(data, t, gather, freq, x_mean, feat, C, Wc, bsq, const, out, S)
    flat = out.reshape(out.size)
    exp_block(flat, 0, 2 * rows, bits)
    cos_block(flat, 2 * rows, flat.shape[0])
    K, Phi = out[:rows], out[rows:]
    pending = S[PENDING] != 0.0
    if pending:
        _label(Hu, data, V, n)
        S[ALPHA] *= S[LAM]
        S[B] *= S[SQRT_LAM]
        offline(K, 0, PT, Pmean, prior_s, V, m1, n, False)
        for j in range(n):
            V[MEAN_LAB, j] = V[MU_OFF, j]
    offline(K, 1, PT, Pmean, prior_s, V, m1, n, variance)
    # G = P' Φ (D, 2) and WF = Φ^T W (2, n), both columns from one pass over Dh and Wh (and W0, P0)
    b, alpha = S[B], S[ALPHA]
    G, WF = Y[0], Z[0]
    np.dot(Dh, Phi, G)
    np.dot(Phi.T, Wh, WF)
    plain = S[PLAIN] != 0.0
    if plain:
        a2 = S[AMP2]
        for d in range(D):
            G[d, 0] = alpha * G[d, 0] + a2 * Phi[d, 0]
            G[d, 1] = alpha * G[d, 1] + a2 * Phi[d, 1]
        for r in range(2):
            for j in range(n):
                WF[r, j] *= b
    else:
        G0, WF0 = Y[1], Z[1]
        np.dot(P0, Phi, G0)
        np.dot(Phi.T, W0, WF0)
        for d in range(D):
            G[d, 0] = alpha * G[d, 0] + G0[d, 0]
            G[d, 1] = alpha * G[d, 1] + G0[d, 1]
        for r in range(2):
            for j in range(n):
                WF[r, j] = b * WF[r, j] + WF0[r, j]
    q_c = 0.0
    for d in range(D):
        q_c += Phi[d, 1] * G[d, 1]
    if pending:
        q_l = 0.0
        cross = 0.0
        for d in range(D):
            q_l += Phi[d, 0] * G[d, 0]
            cross += Phi[d, 1] * G[d, 0]
        s = q_l + S[NOISE2]
        lam = S[LAM]
        cw = 1.0 / (s * b)
        cp = -1.0 / (s * alpha)
        for j in range(n):
            r = V[RES, j] - (V[MEAN_LAB, j] + WF[0, j])
            V[RES, j] = r
            V[INNOV2, j] = V[INNOV2, j] * lam + (r * r) * (1.0 - lam)
            WF[1, j] += cross * r / s
            rj = cw * r
            for d in range(D):
                Wh[d, j] += G[d, 0] * rj
        for d in range(D):
            gd = cp * G[d, 0]
            for e in range(D):
                Dh[e, d] += G[e, 0] * gd
        q_c -= cross * cross / s
        S[LABELS] += 1.0
        S[PENDING] = 0.0
        _fold(Dh, S, ALPHA)
        _fold(Wh, S, B)
    for i in range(n):
        mean_out[i] = V[MU_OFF, i] + WF[1, i]
        v = V[V_OFF, i] + (q_c + S[NOISE2])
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
