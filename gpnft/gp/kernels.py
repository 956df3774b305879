"""The squared-exponential kernel every GP here uses: its matrix, the scikit-learn kernel trained by
maximum likelihood, its fitted hyperparameters, and greedy pivoted-Cholesky point selection."""

from __future__ import annotations

import numpy as np


def rbf(A: np.ndarray, B: np.ndarray, c: float) -> np.ndarray:
    """c exp(-|a - b|^2 / 2) for every row pair (len(A), len(B)), in place in one new array."""
    from scipy.spatial.distance import cdist

    K = cdist(A, B, "sqeuclidean")
    K *= -0.5
    np.exp(K, out=K)
    K *= c
    return K


def sklearn_kernel(F: int, ard: bool, noise_floor: float, start: tuple | None = None):
    """c RBF(l) + white noise w; ``start`` = (c, l (F,), w) sets the optimiser's starting point (a warm
    start, clipped into the bounds), else c = 1, l = 1, w = 1e-2."""
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel

    if start is None:
        c, ls, w = 1.0, (np.ones(F) if ard else 1.0), 1e-2
    else:
        c = float(np.clip(start[0], 1e-3, 1e4))
        ls = np.clip(np.asarray(start[1], float), 1e-2, 1e3)
        ls = ls if ard else float(np.exp(np.mean(np.log(ls))))
        w = float(np.clip(start[2], noise_floor, 1e1))
    return ConstantKernel(c, (1e-3, 1e4)) * RBF(ls, (1e-2, 1e3)) + WhiteKernel(w, (noise_floor, 1e1))


def bound_name(message: str) -> str:
    """'... dimension 3 of parameter k1__k2__length_scale is close to the upper bound' -> 'length_scale[3]'."""
    import re

    m = re.search(r"(?:dimension (\d+) of )?parameter (\S+) is close to the specified (\w+) bound", message)
    if not m:
        return message.split(".")[0]
    name = m.group(2).split("__")[-1]
    return f"{name}[{m.group(1)}] ({m.group(3)})" if m.group(1) else f"{name} ({m.group(3)})"


def kernel_params(kernel, F: int) -> tuple[float, np.ndarray, float]:
    p = kernel.get_params()
    c = float(p["k1__k1__constant_value"])
    ls = np.broadcast_to(np.asarray(p["k1__k2__length_scale"], float), (F,)).copy()
    w = float(p["k2__noise_level"])
    return c, ls, w


PIVOT_TOL = 1e-10  # stop choosing inducing points when the conditional variance is below this * c


def pivoted_cholesky_points(Xs: np.ndarray, c: float, size: int, tol: float | None = None) -> np.ndarray:
    """Indices (<= size) of the rows of Xs (inputs already divided by the length-scales) chosen greedily.

    Kernel c exp(-|x - x'|^2 / 2). Cost O(N size^2) time, O(N size) memory.
    """
    N = len(Xs)
    size = min(size, N)
    diag = np.full(N, c)
    rows = np.zeros((size, N))
    chosen: list[int] = []
    sq = 0.5 * np.sum(Xs * Xs, axis=1)
    for i in range(size):
        p = int(np.argmax(diag))
        if diag[p] <= (PIVOT_TOL if tol is None else tol) * c:
            break
        kp = c * np.exp(Xs @ Xs[p] - sq - sq[p])
        r = (kp - rows[:i].T @ rows[:i, p]) / np.sqrt(diag[p])
        rows[i] = r
        diag -= r * r
        diag[p] = -np.inf
        chosen.append(p)
    return np.array(chosen, dtype=int)
