"""GP inputs from a step, and the offline sparse predictor's mean and variance, for the compiled GP steps.

A predictor (gpnft/gp/sparse.py) evaluates, per output j and for all outputs in one matrix,
log k_j(Z_j, x) as a linear function of u = [x - x̄, (x - x̄)², 1] (2F + 1 values), then exp; the
online GP (gpnft/gp/online.py) appends its Fourier arguments Ω z + β to the same matrix, then cos.
``inputs`` builds x from the StepInput block, then the sparse predictor's log-kernels (one BLAS
product; the caller applies NumPy's exp); ``fill_inputs`` does it for the online GP's two inputs (the
pending label's, then step k's) with its Fourier arguments, to which the online step applies the
vectorised exp and cos of :mod:`gpnft.kernels.vecmath`.
``offline`` is the prior's mean and variance from the exp'd kernel values.
"""

from __future__ import annotations

import math

import numpy as np

from .jit import device, kernel

# the float state array S (shared by the sparse and the online step)
ALPHA, B, LAM, SQRT_LAM, NOISE2, AMP2, PLAIN, CALIBRATE, PENDING, LABELS, RESCALE, ROWS, M1, NAXES = range(14)
# the online step's packed arrays: F, outputs of the prior (n or 0), V's width, D
FEATS, NOUT, WIDTH, FOURIER = range(14, 18)
# the online GP's units of d per output: 1.0 = learnt from the labels (a cold start), 0.0 = fixed (UNIT2 below)
UNIT_FROM_LABELS = 18
STATE_SIZE = 19
# rows of the work array V (rows, max(n, M + 1)); UNIT2: the online GP's squared unit of d per output
MU_OFF, V_OFF, RES, INNOV2, MEAN_LAB, ACC, UNIT2 = range(7)
WORK_ROWS = 7
# codes of the gather array beyond an index into StepInput.data
T_CODE, SIN_CODE, COS_CODE = -1, -2, -3


def gather_plan(writer, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(gather (F,) int64, freq (F,)) of a FeatureWriter: a StepInput.data index per input, or t / sin / cos."""
    offset = {"q": 0, "qd": n, "qdd_last": 2 * n}
    gather, freq = np.zeros(writer.size, dtype=np.int64), np.zeros(writer.size)
    for sl, attr in writer.vector_plan:
        gather[sl] = offset[attr] + np.arange(n)
    if writer.t_index >= 0:
        gather[writer.t_index] = T_CODE
    for i, w in writer.phase:
        gather[i], gather[i + 1] = SIN_CODE, COS_CODE
        freq[i] = freq[i + 1] = w
    return gather, freq


def split_matrix(Wu: np.ndarray, n_out: int, m1: int, rows: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Wc (R + D, F), bsq (n_out, F), const (R + D,)) of the predictors' (R + D, 2F + 1) matrix on
    u = [c, c², 1]: its c² columns are the same for every inducing point of an output (−s_j²/2) and zero on
    each output's y_mean row and on the Fourier rows, so log k = Wc c + bsq_j · c² (inducing rows) + const,
    with half the memory and arithmetic. Raises ValueError if Wu does not have that structure."""
    F = (Wu.shape[1] - 1) // 2
    sq = Wu[:, F : 2 * F]
    bsq = np.zeros((n_out, F))
    for j in range(n_out):
        block = sq[j * m1 : j * m1 + m1 - 1]
        if len(block):
            bsq[j] = block[0]
        if np.any(block != bsq[j]) or np.any(sq[j * m1 + m1 - 1] != 0.0):
            raise ValueError("the c² columns differ within an output")
    if np.any(sq[rows:] != 0.0):
        raise ValueError("the Fourier rows have c² terms")
    return np.ascontiguousarray(Wu[:, :F]), bsq, np.ascontiguousarray(Wu[:, 2 * F])


@device
def fill_inputs(data, t, gather, freq, x_mean, feat, C, WcT, bsq, const, out, S):
    """The online GP's two inputs as rows of feat (2, F), C (2, F) = x - x̄ and out (2, R + D): row 1 step
    k's; row 0, with a label pending, the label's (step k-1's input, still in row 1, with its q'' slot
    set to q''_k), else c = 0. out = C WcT (one BLAS product for both) + const, + bsq_j · c² on the
    inducing entries of output j (:func:`split_matrix`): entries :R the log-kernels, R: the Fourier
    arguments (the caller applies exp and cos)."""
    n = int(S[NAXES])
    F = feat.shape[1]
    if S[PENDING] != 0.0:
        for j in range(F):
            g = gather[j]
            v = data[g] if 2 * n <= g < 3 * n else feat[1, j]
            feat[0, j] = v
            C[0, j] = v - x_mean[j]
    else:
        for j in range(F):
            C[0, j] = 0.0
    step_input(data, t, gather, freq, x_mean, feat[1], C[1], n)
    np.dot(C, WcT, out)  # one BLAS product for both inputs (FMA and register blocking: faster than loops here)
    m1 = int(S[M1])
    for r in range(2):
        c, o = C[r], out[r]
        for i in range(o.shape[0]):
            o[i] += const[i]
        for j in range(bsq.shape[0]):
            sq = 0.0
            for f in range(F):
                sq += bsq[j, f] * (c[f] * c[f])
            inducing = o[j * m1 : j * m1 + m1 - 1]
            for m in range(inducing.shape[0]):
                inducing[m] += sq


@kernel
def inputs(data, t, gather, freq, x_mean, feat, C, Wc, bsq, const, out, S):
    """The sparse predictor's input: step k's into feat (1, F), C (F, 1) = x - x̄, out (R, 1) = Wc C (one
    BLAS product) + (bsq_j · c² + const) on the inducing rows of output j, + const on its y_mean row: the
    log-kernels (the caller applies exp). The operations and their order are those of the NumPy path."""
    step_input(data, t, gather, freq, x_mean, feat[0], C[:, 0], int(S[NAXES]))
    np.dot(Wc, C, out)
    m1 = int(S[M1])
    F = feat.shape[1]
    for j in range(bsq.shape[0]):
        sq = 0.0
        for f in range(F):
            sq += bsq[j, f] * (C[f, 0] * C[f, 0])
        base = j * m1
        for m in range(m1 - 1):
            out[base + m, 0] += sq + const[base + m]
        out[base + m1 - 1, 0] += const[base + m1 - 1]


@device
def step_input(data, t, gather, freq, x_mean, feat, c, n):
    """feat (F,): step k's raw input from the StepInput block ``data``; c (F,) = feat - x̄."""
    for j in range(feat.shape[0]):
        g = gather[j]
        if g >= 0:
            v = data[g]
        elif g == T_CODE:
            v = t
        elif g == SIN_CODE:
            v = math.sin(freq[j] * t)
        else:
            v = math.cos(freq[j] * t)
        feat[j] = v
        c[j] = v - x_mean[j]


@device
def offline(k, PT, Pmean, prior_s, V, m1, n, variance):
    """V[MU_OFF] (n,): the offline mean at an input whose kernel values (n (M+1),), exp'd, are k; with
    ``variance`` also V[V_OFF] (n,) = max(prior_s - |w|², 0), w = rows 1..M of P k. PT (n, M+1, M+1) is
    P transposed (row 0 of P: the mean with y_mean; rows 1..M: y_std R, R upper triangular
    (gpnft.gp.sparse.variance_factor), so column c of P is zero below row c + 1 and is not read), Pmean
    (n, M+1) its row 0 (contiguous, for the steps without variance). With no prior (R = 0) both are 0."""
    if k.shape[0] == 0:
        for j in range(n):
            V[MU_OFF, j] = 0.0
            V[V_OFF, j] = 0.0
        return
    acc = V[ACC, :m1]
    for j in range(n):
        kj = k[j * m1 : j * m1 + m1]
        if variance:
            for m in range(m1):
                acc[m] = 0.0
            for c in range(m1):
                kc, col = kj[c], PT[j, c, : min(c + 2, m1)]
                for m in range(col.shape[0]):
                    acc[m] += col[m] * kc
            V[MU_OFF, j] = acc[0]
            w2 = 0.0
            for m in range(1, m1):
                w2 += acc[m] * acc[m]
            v = prior_s[j] - w2
            V[V_OFF, j] = v if (v >= 0.0 or v != v) else 0.0  # NumPy's maximum(v, 0)
        else:
            mean, row = 0.0, Pmean[j]
            for c in range(m1):
                mean += row[c] * kj[c]
            V[MU_OFF, j] = mean


@kernel
def sparse_step(K, PT, Pmean, prior_s, V, S, variance, mean_out, var_out):
    """The sparse predictor's mean (n,) and variance (n,) at the input of K (R, 1) (the variance kept
    from the last ``variance`` step otherwise)."""
    n = mean_out.shape[0]
    offline(K.reshape(K.size), PT, Pmean, prior_s, V, int(S[M1]), n, variance)
    for j in range(n):
        mean_out[j] = V[MU_OFF, j]
        var_out[j] = V[V_OFF, j]
