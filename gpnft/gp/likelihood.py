"""The log marginal likelihood that training maximises, and its gradient, without scikit-learn's (N, N, P) tensor.

Training (gpnft/gp/exact.py) fits scikit-learn's GaussianProcessRegressor with the kernel
c RBF(l) + w (gpnft/gp/kernels.py): its optimiser (L-BFGS-B from the kernel's start, restarts,
bounds and their warnings) is scikit-learn's. Only the function it evaluates ~100 times per output
is computed here, the same function (tests/test_likelihood.py: value and gradient agree with
scikit-learn's to 1e-9 relative, and whole fits to the optimiser's tolerance):

    log p(y | θ) = -y^T α / 2 - Σ log L_ii - N log(2π) / 2,   K_y = c R + (w + a) I = L L^T,  α = K_y^-1 y

with R_ij = exp(-Σ_f (x_if - x_jf)^2 / (2 l_f^2)) and a = the regressor's ``alpha`` jitter; with
B = (α α^T - K_y^-1) ∘ c R, the gradient in θ = log(c, l_1 .. l_F, w) is

    ∂/∂log c = Σ B / 2,   ∂/∂log l_f = Σ_ij B_ij (x_if - x_jf)^2 / (2 l_f^2),   ∂/∂log w = w tr(α α^T - K_y^-1) / 2.

scikit-learn forms the (N, N, P) gradient tensor and an einsum over it (27 ms per evaluation at
N = 300 points of F = 7 inputs here); this takes the F squared-difference matrices once per fit and
one matrix-vector product per evaluation (docs/gp-speed.md has the measured ratio).
"""

from __future__ import annotations

from functools import cache

import numpy as np
from scipy.linalg import cho_solve, cholesky
from scipy.linalg.lapack import dpotri

PAIRS_MAX = 20_000_000  # F N^2 above this (160 MB of squared differences): scikit-learn's own evaluation


class SquaredDifferences:
    """Dsq (F, N^2): (x_if - x_jf)^2 of every input pair, for one training set X (N, F), and the
    (N, N) work arrays of an evaluation (allocated once per fit: a fresh N x N array per operation
    cost more in page faults than the operation itself, 40 % of an evaluation at N = 300)."""

    def __init__(self, X: np.ndarray):
        N, F = X.shape
        self.X = X
        self.N, self.F = N, F
        self.flat = np.empty((F, N * N))
        for f in range(F):
            d = X[:, f, None] - X[None, :, f]
            np.multiply(d, d, out=self.flat[f].reshape(N, N))
        self.K = np.empty((N, N))  # c R
        self.Ky = np.empty((N, N))  # K_y, then (its transpose, in Fortran order) L, then K_y^-1's lower triangle
        self.Kinv = np.empty((N, N))
        self.inner = np.empty((N, N))  # α α^T - K_y^-1, then B

    @staticmethod
    def fits(X: np.ndarray) -> bool:
        return X.shape[1] * X.shape[0] ** 2 <= PAIRS_MAX


def log_marginal_likelihood(
    theta: np.ndarray, pairs: SquaredDifferences, y: np.ndarray, jitter: float
) -> tuple[float, np.ndarray]:
    """(log p(y | θ), its gradient (P,)) for θ = log(c, l (F values or one), w), y (N,)."""
    N, F = pairs.N, pairs.F
    c, w = np.exp(theta[0]), np.exp(theta[-1])
    ls = np.exp(theta[1:-1])
    ard = len(ls) == F
    inv_l2 = 1.0 / ls**2 if ard else np.full(F, 1.0 / ls[0] ** 2)
    K = pairs.K
    np.matmul(inv_l2, pairs.flat, out=K.reshape(N * N))  # Σ_f (x_if - x_jf)^2 / l_f^2; then K = c exp(-D / 2)
    K *= -0.5
    np.exp(K, out=K)
    K *= c
    Ky = pairs.Ky
    np.copyto(Ky, K)
    Ky[np.diag_indices(N)] += w
    Ky[np.diag_indices(N)] += jitter
    try:  # K_y is symmetric to the bit, so its transpose is it in Fortran order: factorised in place
        L = cholesky(Ky.T, lower=True, check_finite=False, overwrite_a=True)
    except np.linalg.LinAlgError:
        return -np.inf, np.zeros_like(theta)
    alpha = cho_solve((L, True), y, check_finite=False)
    lml = -0.5 * float(y @ alpha) - float(np.log(np.diag(L)).sum()) - N / 2 * np.log(2 * np.pi)
    lower, info = dpotri(L, lower=1, overwrite_c=1)
    if info != 0:
        return -np.inf, np.zeros_like(theta)
    Kinv = pairs.Kinv  # its upper triangle is L's zeros (scipy's cholesky cleans it): the full inverse
    np.add(lower, lower.T, out=Kinv)
    Kinv[np.diag_indices(N)] *= 0.5  # (2x) / 2 = x exactly: equal, bit for bit, to tril + strict tril transposed
    inner = pairs.inner
    np.multiply.outer(alpha, alpha, out=inner)
    inner -= Kinv
    trace = float(np.trace(inner))
    B = np.multiply(inner, K, out=inner)
    grad = np.empty(len(theta))
    grad[0] = 0.5 * B.sum()
    per_input = 0.5 * (pairs.flat @ B.ravel())  # Σ_ij B_ij (x_if - x_jf)^2 / 2, (F,)
    if ard:
        grad[1:-1] = per_input * inv_l2
    else:
        grad[1] = float(per_input @ inv_l2)
    grad[-1] = 0.5 * w * trace
    return lml, grad


def fast_regressor_class():
    """GaussianProcessRegressor whose optimiser evaluates :func:`log_marginal_likelihood` (imported on use);
    scikit-learn's own class with ``GPNFT_FAST_LIKELIHOOD=0`` in the environment (to reproduce its
    evaluation bit for bit, as tests/test_loop_identical.py does)."""
    import os

    if os.environ.get("GPNFT_FAST_LIKELIHOOD", "1").strip().lower() in ("0", "off", "false", "no"):
        from sklearn.gaussian_process import GaussianProcessRegressor

        return GaussianProcessRegressor
    return _fast_likelihood_gpr()


@cache
def _fast_likelihood_gpr():
    """The subclass, defined once per process (scikit-learn imported on first use)."""
    from sklearn.gaussian_process import GaussianProcessRegressor

    class FastLikelihoodGPR(GaussianProcessRegressor):
        """scikit-learn's regressor; the optimiser's likelihood and gradient evaluations computed as above."""

        def log_marginal_likelihood(self, theta=None, eval_gradient=False, clone_kernel=True):
            X = getattr(self, "X_train_", None)
            y = np.asarray(getattr(self, "y_train_", ()), float)
            P = len(np.atleast_1d(theta)) if theta is not None else 0
            if (
                theta is None or not eval_gradient or X is None or y.ndim != 1 or np.ndim(self.alpha) != 0
                or P not in (3, X.shape[1] + 2) or not SquaredDifferences.fits(X)
            ):  # fmt: skip
                return super().log_marginal_likelihood(theta, eval_gradient, clone_kernel)
            pairs = getattr(self, "_pairs", None)
            if pairs is None or pairs.X is not X:
                pairs = self._pairs = SquaredDifferences(X)
            return log_marginal_likelihood(np.asarray(theta, float), pairs, y, float(self.alpha))

    return FastLikelihoodGPR
