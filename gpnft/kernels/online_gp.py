"""The online GP's step (gpnft/gp/online.py, docs/gp-speed.md) in two compiled calls around NumPy's exp and cos.

Per control step k the online GP evaluates its inputs twice: at the label's input (step k-1's input
with its q'' slot set to q''_k, whose label d_{k-1} = q''_k - H0_{k-1}^-1 u_{k-1} is known now) and at
step k's input. ``inputs`` builds both as u = [x - x̄, (x - x̄)², 1] and the arguments of both in one
pass (the offline prior's log-kernels, then the Fourier arguments Ω z + β); the caller applies exp
and cos (NumPy's vectorised ones, faster than one libm call per element); ``step`` then does the
update with the pending label (Cholesky solve for H0^-1 u, forgetting, gain, rank-one updates of W
and of the symmetric P, both triangles) and the prediction at step k. ``remember`` keeps H0_k and
u_k for the next step's label.

Inner loops run over contiguous memory with independent accumulators (so the compiler can vectorise
them without reassociating sums); the results equal the NumPy/BLAS path to rounding
(tests/test_kernels.py), not bit for bit (BLAS sums in another order).
"""

from __future__ import annotations

import math

import numpy as np

from .jit import device, kernel

# the float state array S
ALPHA, B, LAM, SQRT_LAM, NOISE2, AMP2, PLAIN, CALIBRATE, PENDING, LABELS, RESCALE, ROWS, M1, NAXES = range(14)
STATE_SIZE = 14
# rows of the work array V (rows, max(n, D))
MU_OFF, V_OFF, G, ON, RES, INNOV2, MEAN_LAB, ACC = range(8)
WORK_ROWS = 8
# codes of the gather array beyond an index into StepInput.data
T_CODE, SIN_CODE, COS_CODE = -1, -2, -3


def gather_plan(vector_plan, t_index: int, phase, n: int, F: int) -> tuple[np.ndarray, np.ndarray]:
    """(gather (F,) int64, freq (F,)) of a FeatureWriter's plan: a StepInput.data index, or t / sin / cos."""
    offset = {"q": 0, "qd": n, "qdd_last": 2 * n}
    gather, freq = np.zeros(F, dtype=np.int64), np.zeros(F)
    for sl, attr in vector_plan:
        gather[sl] = offset[attr] + np.arange(n)
    if t_index >= 0:
        gather[t_index] = T_CODE
    for i, w in phase:
        gather[i], gather[i + 1] = SIN_CODE, COS_CODE
        freq[i] = freq[i + 1] = w
    return gather, freq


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
def inputs(data, t, gather, freq, x_mean, feat, U, WuT, args, S):
    """feat (2, F): the label's input (row 0, when a label is pending) and step k's (row 1, from ``data``
    and t); U (2, 2F+1) their [x - x̄, (x - x̄)², 1]; args (2, R) = U WuT (row 0 zero with no label)."""
    n = int(S[NAXES])
    F = feat.shape[1]
    pending = S[PENDING] != 0.0
    for j in range(F):
        g = gather[j]
        if pending:  # step k-1's input (still in row 1), its q'' slot set to q''_k
            feat[0, j] = data[g] if 2 * n <= g < 3 * n else feat[1, j]
        if g >= 0:
            feat[1, j] = data[g]
        elif g == T_CODE:
            feat[1, j] = t
        elif g == SIN_CODE:
            feat[1, j] = math.sin(freq[j] * t)
        else:
            feat[1, j] = math.cos(freq[j] * t)
    R = args.shape[1]
    for r in range(2):
        if r == 0 and not pending:
            for c in range(R):
                args[0, c] = 0.0
            continue
        for j in range(F):
            c = feat[r, j] - x_mean[j]
            U[r, j] = c
            U[r, F + j] = c * c
        U[r, 2 * F] = 1.0
        for c in range(R):
            args[r, c] = 0.0
        for j in range(2 * F + 1):
            uj = U[r, j]
            for c in range(R):
                args[r, c] += WuT[j, c] * uj


@kernel
def step(args, PT, prior_s, W0, Wh, P0, Dh, V, S, Hu, data, variance, mean_out, var_out):
    """The pending label's update, then d̂_k (mean_out, n) and its variance (var_out, n) at step k's input.

    ``args`` (2, R) after exp/cos: per input, n (M+1) offline kernel values then the D features.
    PT (n, M+1, M+1): the offline predictor's matrix transposed (row 0 of P gives the mean, rows 1..M
    w = y_std R k). W = W0 + b Wh (D, n), P = P0 + alpha Dh (D, D), in S[ALPHA], S[B].
    """
    n = mean_out.shape[0]
    D = W0.shape[0]
    rows = int(S[ROWS])
    m1 = int(S[M1])
    if S[PENDING] != 0.0:
        # label: H0^-1 u by Cholesky in place on Hu (refreshed by ``remember`` every step)
        for j in range(n):
            acc = Hu[j, j]
            for k in range(j):
                acc -= Hu[j, k] * Hu[j, k]
            Hu[j, j] = math.sqrt(acc)
            for i in range(j + 1, n):
                acc = Hu[i, j]
                for k in range(j):
                    acc -= Hu[i, k] * Hu[j, k]
                Hu[i, j] = acc / Hu[j, j]
        for i in range(n):  # L y = u, then L^T x = y
            acc = Hu[i, n]
            for k in range(i):
                acc -= Hu[i, k] * Hu[k, n]
            Hu[i, n] = acc / Hu[i, i]
        for i in range(n - 1, -1, -1):
            acc = Hu[i, n]
            for k in range(i + 1, n):
                acc -= Hu[k, i] * Hu[k, n]
            Hu[i, n] = acc / Hu[i, i]
        for i in range(n):
            V[RES, i] = data[2 * n + i] - Hu[i, n]
        S[ALPHA] *= S[LAM]
        S[B] *= S[SQRT_LAM]
        _offline(args, 0, PT, prior_s, V, rows, m1, n, False)
        q = _gain(args, 0, rows, W0, Wh, P0, Dh, V, S, n, D, MEAN_LAB)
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
        if S[ALPHA] < S[RESCALE]:
            a = S[ALPHA]
            for d in range(D):
                for e in range(D):
                    Dh[e, d] *= a
            S[ALPHA] = 1.0
        if S[B] < S[RESCALE]:
            b = S[B]
            for d in range(D):
                for j in range(n):
                    Wh[d, j] *= b
            S[B] = 1.0
    _offline(args, 1, PT, prior_s, V, rows, m1, n, variance)
    q = _gain(args, 1, rows, W0, Wh, P0, Dh, V, S, n, D, -1)
    for i in range(n):
        mean_out[i] = V[MU_OFF, i] + V[ON, i]
        v = V[V_OFF, i] + (q + S[NOISE2])
        if S[CALIBRATE] != 0.0:
            v += V[INNOV2, i]
        var_out[i] = v


@device
def _offline(args, r, PT, prior_s, V, rows, m1, n, variance):
    """V[MU_OFF] (n,) the offline mean at input r; with ``variance`` also V[V_OFF] (n,)."""
    if rows == 0:
        for j in range(n):
            V[MU_OFF, j] = 0.0
        return
    for j in range(n):
        base = j * m1
        if variance:
            for m in range(m1):
                V[ACC, m] = 0.0
            for c in range(m1):
                kc = args[r, base + c]
                for m in range(m1):
                    V[ACC, m] += PT[j, c, m] * kc
            V[MU_OFF, j] = V[ACC, 0]
            w2 = 0.0
            for m in range(1, m1):
                w2 += V[ACC, m] * V[ACC, m]
            v = prior_s[j] - w2
            V[V_OFF, j] = v if v > 0.0 else 0.0
        else:
            acc = 0.0
            for c in range(m1):
                acc += PT[j, c, 0] * args[r, base + c]
            V[MU_OFF, j] = acc


@device
def _gain(args, r, rows, W0, Wh, P0, Dh, V, S, n, D, mean_row):
    """At the features phi = args[r, rows:]: V[ON] = phi W (n,), V[G] = P phi (D,); returns phi P phi.
    With ``mean_row`` >= 0 also V[mean_row] = offline mean + phi W."""
    b, alpha = S[B], S[ALPHA]
    plain = S[PLAIN] != 0.0
    for j in range(n):
        acc = 0.0
        for d in range(D):
            acc += Wh[d, j] * args[r, rows + d]
        on = b * acc
        if not plain:
            acc0 = 0.0
            for d in range(D):
                acc0 += args[r, rows + d] * W0[d, j]
            on += acc0
        V[ON, j] = on
        if mean_row >= 0:
            V[mean_row, j] = V[MU_OFF, j] + on
    for e in range(D):
        V[ACC, e] = 0.0
    for d in range(D):
        pd = args[r, rows + d]
        for e in range(D):
            V[ACC, e] += Dh[e, d] * pd
    for e in range(D):
        V[G, e] = alpha * V[ACC, e]
    if plain:
        a2 = S[AMP2]
        for e in range(D):
            V[G, e] += a2 * args[r, rows + e]
    else:
        for e in range(D):
            V[ACC, e] = 0.0
        for d in range(D):
            pd = args[r, rows + d]
            for e in range(D):
                V[ACC, e] += P0[e, d] * pd
        for e in range(D):
            V[G, e] += V[ACC, e]
    q = 0.0
    for e in range(D):
        q += args[r, rows + e] * V[G, e]
    return q
