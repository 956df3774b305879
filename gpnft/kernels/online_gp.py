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
    FEATS,
    FOURIER,
    INNOV2,
    LABELS,
    LAM,
    M1,
    MEAN_LAB,
    MU_OFF,
    NOISE2,
    NOUT,
    PENDING,
    PLAIN,
    RES,
    RESCALE,
    ROWS,
    SQRT_LAM,
    STATE_SIZE,
    UNIT2,
    UNIT_FROM_LABELS,
    V_OFF,
    WIDTH,
    WORK_ROWS,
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


def pack(arrays) -> tuple[np.ndarray, list[np.ndarray]]:
    """One contiguous float64 buffer holding ``arrays`` one after another (C order), and views of it in
    their shapes: :func:`predict` takes three such buffers instead of twenty-five arrays (a compiled call
    costs about 50 ns per argument)."""
    sizes = [int(np.size(a)) for a in arrays]
    buf = np.zeros(sum(sizes))
    views, o = [], 0
    for a, size in zip(arrays, sizes, strict=True):
        v = buf[o : o + size].reshape(np.shape(a))
        v[...] = a
        views.append(v)
        o += size
    return buf, views


@kernel
def predict(data, t, ints, consts, work, state, variance, mean_out, var_out, series, k):
    """Step k: both inputs, the pending label's update, then d̂_k (mean_out, n) and its variance (var_out, n).

    ``consts`` packs (:func:`pack`) freq (F,), x̄ (F,), const (E,), prior_s (n_p,), WcT (F, E), bsq (n_p, F),
    PT (n, M+1, M+1), Pmean (n, M+1), W0^T (n, D), P0 (D, D) (E = R + D, n_p = n with a prior, 0 without);
    ``state`` packs S (STATE_SIZE,), Hu (n, n + 1) (:func:`remember`), Wh^T (n, D) and Dh (D, D); ``work`` packs
    feat (2, F), C (2, F), out (2, E), V (WORK_ROWS, width), G (2, D), G0 (2, D), WF (2, n), WF0 (2, n),
    Phi (2, D);
    ``ints`` is the gather plan (F,) then R int64 of work memory. Row 0 of out is the label's input,
    row 1 step k's (:func:`gp_inputs.fill_inputs`): entries :R the offline kernel values, R: the features.
    W = W0 + b Wh (D, n), P = P0 + alpha Dh (D, D, symmetric: its rows are its columns), b and alpha
    in S. One pass over Dh and Wh serves both inputs: with g = P' φ_L (P' the covariance after
    forgetting) and s = φ_L·g + noise², the update is W += g r^T / s, P -= g g^T / s, so at step k's
    input φ_C the new mean is φ_C·W' = φ_C·W + (φ_C·g) r / s and φ_C^T P φ_C = φ_C^T P' φ_C - (φ_C·g)² / s,
    from products taken before the update. Row k of ``series`` (if any) gets [D, labels used].
    """
    n = mean_out.shape[0]
    S = state[:STATE_SIZE]
    F, R, m1, n_p, width, D = int(S[FEATS]), int(S[ROWS]), int(S[M1]), int(S[NOUT]), int(S[WIDTH]), int(S[FOURIER])
    o = STATE_SIZE
    Hu = state[o : o + n * (n + 1)].reshape((n, n + 1))
    o += n * (n + 1)
    Wh = state[o : o + n * D].reshape((n, D)).T
    o += n * D
    Dh = state[o : o + D * D].reshape((D, D))
    E = R + D
    gather, bits = ints[:F], ints[F : F + R]
    freq, x_mean, const, prior_s = consts[:F], consts[F : 2 * F], consts[2 * F : 2 * F + E], consts[2 * F + E : 2 * F + E + n_p]
    o = 2 * F + E + n_p
    WcT = consts[o : o + F * E].reshape((F, E))
    o += F * E
    bsq = consts[o : o + n_p * F].reshape((n_p, F))
    o += n_p * F
    PT = consts[o : o + n * m1 * m1].reshape((n, m1, m1))
    o += n * m1 * m1
    Pmean = consts[o : o + n * m1].reshape((n, m1))
    o += n * m1
    W0 = consts[o : o + n * D].reshape((n, D)).T
    o += n * D
    P0 = consts[o : o + D * D].reshape((D, D))
    feat, C = work[: 2 * F].reshape((2, F)), work[2 * F : 4 * F].reshape((2, F))
    o = 4 * F
    out = work[o : o + 2 * E].reshape((2, E))
    o += 2 * E
    V = work[o : o + WORK_ROWS * width].reshape((WORK_ROWS, width))
    o += WORK_ROWS * width
    G, G0 = work[o : o + 2 * D].reshape((2, D)), work[o + 2 * D : o + 4 * D].reshape((2, D))
    o += 4 * D
    WF, WF0 = work[o : o + 2 * n].reshape((2, n)), work[o + 2 * n : o + 4 * n].reshape((2, n))
    o += 4 * n
    Phi = work[o : o + 2 * D].reshape((2, D))  # the features, contiguous for BLAS

    pending = S[PENDING] != 0.0
    fill_inputs(data, t, gather, freq, x_mean, feat, C, WcT, bsq, const, out, S)
    first = 0 if pending else 1
    for r in range(first, 2):
        row = out[r]
        exp_block(row, 0, R, bits)
        cos_block(row, R, E)
    K0, K1 = out[0, :R], out[1, :R]
    if pending:
        _label(Hu, data, V, n)
        S[ALPHA] *= S[LAM]
        S[B] *= S[SQRT_LAM]
        offline(K0, PT, Pmean, prior_s, V, m1, n, False)
        for j in range(n):
            V[MEAN_LAB, j] = V[MU_OFF, j]
    offline(K1, PT, Pmean, prior_s, V, m1, n, variance)
    # G = P' [φ_L, φ_C] (2, D) and WF = [φ_L, φ_C] W (2, n): one pass over Dh and Wh (and P0, W0)
    b, alpha = S[B], S[ALPHA]
    for r in range(2):
        for d in range(D):
            Phi[r, d] = out[r, R + d]
    _products(Dh, Wh, Phi, G, WF)
    if S[PLAIN] != 0.0:
        a2 = S[AMP2]
        for r in range(first, 2):
            g, phi = G[r], Phi[r]
            for d in range(D):
                g[d] = alpha * g[d] + a2 * phi[d]
            for j in range(n):
                WF[r, j] *= b
    else:
        _products(P0, W0, Phi, G0, WF0)
        for r in range(first, 2):
            g, g0 = G[r], G0[r]
            for d in range(D):
                g[d] = alpha * g[d] + g0[d]
            for j in range(n):
                WF[r, j] = b * WF[r, j] + WF0[r, j]
    gl, gc = G[0], G[1]
    q_c = 0.0
    for d in range(D):
        q_c += Phi[1, d] * gc[d]
    if pending:
        q_l = 0.0
        cross = 0.0
        for d in range(D):
            q_l += Phi[0, d] * gl[d]
            cross += Phi[1, d] * gl[d]
        s = q_l + S[NOISE2]
        lam = S[LAM]
        cw = 1.0 / (s * b)
        cp = -1.0 / (s * alpha)
        WhT = Wh.T  # (n, D), C order: rows contiguous
        if S[UNIT_FROM_LABELS] != 0.0:  # running mean square of the labels (weight 1/k, at least 1 - lam)
            w_unit = max(1.0 - lam, 1.0 / (S[LABELS] + 1.0))
            for j in range(n):
                V[UNIT2, j] += (V[RES, j] * V[RES, j] - V[UNIT2, j]) * w_unit
        for j in range(n):
            r = V[RES, j] - (V[MEAN_LAB, j] + WF[0, j])
            V[RES, j] = r
            V[INNOV2, j] = V[INNOV2, j] * lam + (r * r) * (1.0 - lam)
            WF[1, j] += cross * r / s
            rj, wj = cw * r, WhT[j]
            for d in range(D):
                wj[d] += gl[d] * rj
        for d in range(D):
            gd, col = cp * gl[d], Dh[d]  # Dh is symmetric: row d is column d
            for e in range(D):
                col[e] += gl[e] * gd
        q_c -= cross * cross / s
        S[LABELS] += 1.0
        S[PENDING] = 0.0
        _fold(Dh, S, ALPHA)
        _fold(Wh, S, B)
    for i in range(n):
        mean_out[i] = V[MU_OFF, i] + WF[1, i]
        v = V[V_OFF, i] + V[UNIT2, i] * (q_c + S[NOISE2])
        if S[CALIBRATE] != 0.0:
            v += V[INNOV2, i]
        var_out[i] = v
    if k < series.shape[0]:
        series[k, 0] = D
        series[k, 1] = S[LABELS]


@device
def _products(A, W, Phi, G, WF):
    """G = Phi A (2, D) (= (A Phi^T)^T, A symmetric (D, D)) and WF = Phi W (2, n): two BLAS products,
    one pass over A and W for both inputs."""
    np.dot(Phi, A, G)
    np.dot(Phi, W, WF)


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
