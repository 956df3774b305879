"""Sparse GP predictor (VFE/DTC) built from a trained exact model: per-step cost O(M F + M^2), not O(N^2).

For each output j, with that output's kernel k_j (hyperparameters as scikit-learn learned them;
standardised units as in :mod:`gpnft.gp.exact`):

* **Inducing inputs** Z_j (M, F): greedy pivoted Cholesky of K_j(X, X) on the training inputs
  (each step takes the point whose conditional variance given the points already taken is
  largest; ties by lowest index), stopping at M points or when that variance falls below
  ``PIVOT_TOL`` * c_j. Deterministic, no randomness.
* **Posterior** (Titsias 2009 VFE, whose predictive mean and variance equal DTC's):
  with the whitened features phi(x) = L_m^-1 k_j(Z, x), L_m = chol(K_mm + jitter), the data
  give the Bayesian linear regression w ~ N(0, I), y = Phi w + noise: S = A^-1,
  A = I + Phi^T Phi / s2, m = A^-1 Phi^T y / s2 (solved as a least-squares problem, QR).
* **Prediction**: mean = k(x) . a with a = L_m^-T m (one M-vector); variance of a new
  observation = c + s2 - k^T B k with B = L_m^-T (I - S) L_m^-1 = R^T R, R upper
  triangular (M, M) precomputed, so the variance is one triangular matrix-vector product.

All outputs are evaluated together: the M inducing inputs of every output, scaled by that
output's length-scales, sit in one (n, M, F) array, and each step is a handful of batched
numpy calls on preallocated buffers.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.linalg import cholesky, qr, solve_triangular

from ..controllers.base import StepInput
from ..controllers.estimators import StepGP
from ..errors import DataError
from ..files import json_default, write_npz
from ..kernels import gp_inputs
from .exact import GPModel, check_meta_compatible
from .features import FeatureWriter
from .io import SCALING_AND_KERNEL_NDIM
from .kernels import pivoted_cholesky_points
from .methods import GPMethod, register

JITTER = 1e-10  # added to K_mm's diagonal (relative to c), as the exact model adds 1e-10


@dataclass
class SparseOutput:
    """One output's VFE posterior in standardised units (see the module docstring)."""

    Z: np.ndarray  # (M, F) inducing inputs, standardised (not scaled by the length-scales)
    constant: float
    length_scale: np.ndarray  # (F,)
    noise: float
    weights_mean: np.ndarray  # (M,) m, whitened
    weights_cov: np.ndarray  # (M, M) S, whitened
    L: np.ndarray  # (M, M) lower Cholesky factor of K_mm + jitter

    def features(self, Xn: np.ndarray) -> np.ndarray:
        """Whitened features phi(x) = L^-1 k(Z, x), (m, M) for standardised inputs (m, F)."""
        A, B = Xn / self.length_scale, self.Z / self.length_scale
        k = self.constant * np.exp(-0.5 * _sqdist(A, B))
        return solve_triangular(self.L, k.T, lower=True).T


def _sqdist(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    from scipy.spatial.distance import cdist

    return cdist(A, B, "sqeuclidean")


def fit_output(Xn: np.ndarray, y: np.ndarray, constant: float, length_scale: np.ndarray, noise: float, size: int) -> SparseOutput:
    """VFE posterior of one output on standardised data (N, F), (N,) with inducing points by pivoted Cholesky."""
    Xs = Xn / length_scale
    idx = pivoted_cholesky_points(Xs, constant, size)
    Z = Xn[idx]
    Kmm = constant * np.exp(-0.5 * _sqdist(Xs[idx], Xs[idx]))
    Kmm[np.diag_indices_from(Kmm)] += JITTER * constant
    L = cholesky(Kmm, lower=True)
    o = SparseOutput(Z, constant, length_scale, noise, np.zeros(len(idx)), np.eye(len(idx)), L)
    Phi = o.features(Xn)
    s = np.sqrt(noise + 1e-10)
    M = len(idx)
    # ridge regression min |Phi w - y|^2 / s2 + |w|^2 by QR of [Phi / s; I]
    G = np.vstack([Phi / s, np.eye(M)])
    Q, Ra = np.linalg.qr(G)
    o.weights_mean = solve_triangular(Ra, Q[: len(Xn)].T @ (y / s), lower=False)
    Rinv = solve_triangular(Ra, np.eye(M), lower=False)
    o.weights_cov = Rinv @ Rinv.T
    return o


def variance_factor(o: SparseOutput) -> np.ndarray:
    """Upper-triangular R (M, M) with R^T R = L^-T (I - S) L^-1, so var = c + s2 - |R k|^2."""
    M = len(o.Z)
    C = np.eye(M) - o.weights_cov
    ev, V = np.linalg.eigh(0.5 * (C + C.T))
    G = (np.sqrt(np.maximum(ev, 0.0))[:, None] * V.T) @ solve_triangular(o.L, np.eye(M), lower=True)
    R = qr(G, mode="r")[0]
    return np.triu(R)


class SparseGP(StepGP):
    """The n outputs' sparse posteriors with the exact model's normalisation: the ``sparse`` method's model
    (gpnft.gp.methods.GPModelProtocol).

    ``outputs`` may have different numbers of inducing points; the per-step arrays are padded to
    the largest M with entries that contribute exactly zero.
    """

    method = "sparse"
    format = "gpnft-gp-sparse/1"

    def __init__(self, outputs: list[SparseOutput], x_mean, x_std, y_mean, y_std, meta: dict):
        self.outputs = outputs
        self.x_mean, self.x_std = np.asarray(x_mean, float), np.asarray(x_std, float)
        self.y_mean, self.y_std = np.asarray(y_mean, float), np.asarray(y_std, float)
        self.meta = meta
        self.variance_every = 1
        self._build()

    @classmethod
    def from_exact(cls, model, size: int) -> SparseGP:
        """Sparse posteriors with ``model``'s hyperparameters and at most ``size`` inducing points per output."""
        if size < 1:
            raise DataError(f"gp.size must be >= 1, got {size}")
        Xn, Yn = model.Xn, model.Yn
        outs = [fit_output(Xn, Yn[:, j], o.constant, o.length_scale, o.noise, size) for j, o in enumerate(model.outputs)]
        meta = {**model.meta, "method": "sparse", "size": int(size), "points_trained_on": int(len(model.X))}
        return cls(outs, model.x_mean, model.x_std, model.y_mean, model.y_std, meta)

    def _build(self) -> None:
        n = len(self.outputs)
        F = len(self.x_mean)
        M = max(len(o.Z) for o in self.outputs)
        self.M = M
        self._Zs = np.zeros((n, M, F))  # Z / length-scale, zero rows for padding
        self._Zsq = np.zeros((n, M))
        self._a = np.zeros((n, M))
        self._R = np.zeros((n, M, M))
        self._inv_ls = np.zeros((n, F))
        self._log_c = np.zeros(n)
        self._var_prior = np.zeros(n)
        for j, o in enumerate(self.outputs):
            m = len(o.Z)
            Zs = o.Z / o.length_scale
            self._Zs[j, :m] = Zs
            self._Zsq[j, :m] = 0.5 * np.sum(Zs * Zs, axis=1)
            self._a[j, :m] = solve_triangular(o.L, o.weights_mean, lower=True, trans="T")
            self._R[j, :m, :m] = variance_factor(o)
            self._inv_ls[j] = 1.0 / o.length_scale
            self._log_c[j] = np.log(o.constant)
            self._var_prior[j] = o.constant + o.noise

    # ---- batch prediction (reference implementation, allocating)

    def predict(self, Xq: np.ndarray, return_var: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """Mean (m, n) and variance of a new observation (m, n) of d in physical units."""
        Xn = (np.atleast_2d(Xq) - self.x_mean) / self.x_std
        mean = np.zeros((len(Xn), len(self.outputs)))
        var = np.zeros_like(mean)
        for j, o in enumerate(self.outputs):
            phi = o.features(Xn)
            mean[:, j] = phi @ o.weights_mean
            if return_var:
                q = np.einsum("im,mk,ik->i", phi, o.weights_cov, phi)
                var[:, j] = np.maximum(o.constant + o.noise - np.sum(phi * phi, axis=1) + q, 0.0)
        return mean * self.y_std + self.y_mean, var * self.y_std**2

    # ---- the per-step predictor (gpnft.controllers.estimators.StepGP)

    def prepare(self, n: int, compiled: bool = True) -> None:
        """Per-step buffers for n outputs; ``compiled=False``: not the compiled step's (the online GP, which
        uses this model's arrays in its own step)."""
        F = len(self.x_mean)
        self._writer = FeatureWriter(self.meta["features"], n, self.meta.get("phase_periods"))
        if self._writer.size != F:
            raise DataError(f"model expects {F} inputs, the scenario layout gives {self._writer.size}")
        no, M = len(self.outputs), self.M
        # A step is a few numpy calls whatever n, M and F are (on tiny arrays each call costs about
        # as much as its arithmetic, so the count is what matters).  With u = [x - x_mean, (x - x_mean)^2, 1]
        # (2F + 1,) shared by every output and s_j = 1 / (x_std l_j):
        #   log k_j = (Zs_j s_j) . u[:F] - 1/2 s_j^2 . u[F:2F] + (log c_j - |Zs_j|^2 / 2)
        # is one (n (M+1), 2F+1) matrix-vector product for all outputs; row M of each output has all-zero
        # weights, so its k is exp(0) = 1 and carries y_mean into the next product.
        scale = self._inv_ls / self.x_std  # (n, F)
        W = np.zeros((no, M + 1, 2 * F + 1))
        W[:, :M, :F] = self._Zs * scale[:, None, :]
        W[:, :M, F : 2 * F] = -0.5 * (scale * scale)[:, None, :]
        W[:, :M, 2 * F] = self._log_c[:, None] - self._Zsq
        self._W = W.reshape(no * (M + 1), 2 * F + 1)
        # P_j (M+1, M+1): row 0 = [y_std a_j, y_mean_j] gives the mean, rows 1.. = [y_std R_j, 0] give w = y_std R k;
        # variance = y_std^2 (c + s2) - |w|^2, clipped at 0
        P = np.zeros((no, M + 1, M + 1))
        P[:, 0, :M] = self._a * self.y_std[:, None]
        P[:, 0, M] = self.y_mean
        P[:, 1:, :M] = self._R * self.y_std[:, None, None]
        self._P = P
        self._P_mean = P[:, :1, :]
        self._prior_s = self._var_prior * self.y_std**2
        self._feat = np.zeros(F)
        self._u = np.zeros(2 * F + 1)
        self._u[2 * F] = 1.0
        self._centred = self._u[:F]
        self._centred_sq = self._u[F : 2 * F]
        self._kflat = np.zeros(no * (M + 1))
        self._kfull3 = self._kflat.reshape(no, M + 1, 1)
        self._k = self._kfull3[:, :M, 0]  # (n, M) view: k_j(Z_j, x) (used by the online GP)
        self._out3 = np.zeros((no, M + 1, 1))
        self._mean_row3 = self._out3[:, :1, :]
        self._mean_row = self._out3[:, 0, 0]
        self._w3 = self._out3[:, 1:, :]
        self._wrow3 = self._out3[:, 1:, 0][:, None, :]
        self._v11 = np.zeros((no, 1, 1))
        self._v1 = self._v11[:, 0, 0]
        self._var_cache = np.zeros(no)
        self._step = 0
        self._compiled = self._compiled_step() if compiled else None

    def _compiled_step(self) -> tuple | None:
        """The compiled step's kernels and arrays (gpnft/kernels/gp_inputs.py), compiled and run once on
        copies (so no step pays for compilation), or None when kernels are off."""
        inputs, step = gp_inputs.inputs.get(), gp_inputs.sparse_step.get()
        if inputs is None:
            return None
        n, F, M = len(self.outputs), len(self.x_mean), self.M
        S = np.zeros(gp_inputs.STATE_SIZE)
        S[gp_inputs.M1], S[gp_inputs.NAXES], S[gp_inputs.ROWS] = M + 1, n, len(self._W)
        gather, freq = gp_inputs.gather_plan(self._writer, n)
        R = len(self._W)
        Wc, bsq, const = gp_inputs.split_matrix(self._W, n, M + 1, R)
        P = np.asarray(self._P, float)
        parts = (
            gather, freq, np.zeros((1, F)), np.zeros((F, 1)), Wc, bsq, const, np.zeros((R, 1)),
            np.ascontiguousarray(P.transpose(0, 2, 1)), np.ascontiguousarray(P[:, 0, :]), np.asarray(self._prior_s, float),
            np.zeros((gp_inputs.WORK_ROWS, max(n, M + 1))), S,
        )  # fmt: skip
        c, x = [a.copy(order="K") for a in parts], StepInput(n)
        inputs(x.data, 0.0, c[0], c[1], self.x_mean, *c[2:8], c[12])
        step(c[7], c[8], c[9], c[10], c[11], c[12], True, np.zeros(n), np.zeros(n))
        return (inputs, step, *parts)

    def kernel_vectors(self, feat: np.ndarray) -> np.ndarray:
        """k_j(Z_j, x) of every output into the (n, M) buffer, for a raw input (F,)."""
        c = self._centred
        np.subtract(feat, self.x_mean, out=c)
        np.multiply(c, c, out=self._centred_sq)
        np.matmul(self._W, self._u, out=self._kflat)
        np.exp(self._kflat, out=self._kflat)
        return self._k

    def predict_step(self, x: StepInput, mean_out: np.ndarray, var_out: np.ndarray) -> None:
        k = self._compiled
        if k is not None:  # two compiled calls and exp (the NumPy calls below, written out)
            inputs, step, gather, freq, feat, C, Wc, bsq, const, K, PT, Pmean, prior_s, V, S = k
            inputs(x.data, x.t, gather, freq, self.x_mean, feat, C, Wc, bsq, const, K, S)
            np.exp(K, out=K)
            every, k = self.variance_every, self._step
            step(K, PT, Pmean, prior_s, V, S, every == 1 or k % every == 0, mean_out, var_out)
            self._step = k + 1
            return
        self._writer.write(x, self._feat)
        self.kernel_vectors(self._feat)
        every = self.variance_every
        if every == 1 or self._step % every == 0:
            np.matmul(self._P, self._kfull3, out=self._out3)
            mean_out[:] = self._mean_row
            np.matmul(self._wrow3, self._w3, out=self._v11)
            np.subtract(self._prior_s, self._v1, out=var_out)
            np.maximum(var_out, 0.0, out=var_out)
            if every > 1:
                self._var_cache[:] = var_out
        else:
            np.matmul(self._P_mean, self._kfull3, out=self._mean_row3)
            mean_out[:] = self._mean_row
            var_out[:] = self._var_cache
        self._step += 1

    # ---- files and reports

    def arrays(self) -> dict[str, np.ndarray]:
        """Everything needed to rebuild the predictor exactly (padded to the largest M)."""
        n, M, F = len(self.outputs), self.M, len(self.x_mean)
        size = np.array([len(o.Z) for o in self.outputs], dtype=float)
        Z, m, S, L = np.zeros((n, M, F)), np.zeros((n, M)), np.zeros((n, M, M)), np.zeros((n, M, M))
        for j, o in enumerate(self.outputs):
            k = len(o.Z)
            Z[j, :k], m[j, :k], S[j, :k, :k], L[j, :k, :k] = o.Z, o.weights_mean, o.weights_cov, o.L
        from .io import scaling_and_kernel_arrays

        return {
            **scaling_and_kernel_arrays(self),
            "inducing_count": size,
            "Z": Z,
            "weights_mean": m,
            "weights_cov": S,
            "L_mm": L,
        }

    @classmethod
    def from_arrays(cls, a: dict[str, np.ndarray], meta: dict) -> SparseGP:
        outs = []
        for j in range(len(a["constant"])):
            k = int(a["inducing_count"][j])
            outs.append(
                SparseOutput(
                    a["Z"][j, :k].copy(),
                    float(a["constant"][j]),
                    a["length_scale"][j].copy(),
                    float(a["noise"][j]),
                    a["weights_mean"][j, :k].copy(),
                    a["weights_cov"][j, :k, :k].copy(),
                    a["L_mm"][j, :k, :k].copy(),
                )
            )
        return cls(outs, a["x_mean"], a["x_std"], a["y_mean"], a["y_std"], meta)

    def info(self) -> dict:
        return {
            **self.meta,
            "inducing_points": [len(o.Z) for o in self.outputs],
            "outputs": [
                {"axis": a, "constant": o.constant, "length_scale": o.length_scale.tolist(), "noise": o.noise}
                for a, o in zip(self.meta.get("axes", []), self.outputs, strict=False)
            ],
        }

    def check_compatible(self, scenario, path: str) -> None:
        check_meta_compatible(self.meta, scenario, path)

    def save(self, path: str | Path) -> Path:
        return save_sparse(self, path)

    @classmethod
    def load(cls, path: str | Path) -> SparseGP:
        return load_sparse(path)


SPARSE_FORMAT = SparseGP.format
_SPARSE_NDIM = {
    **SCALING_AND_KERNEL_NDIM,
    "inducing_count": 1,
    "Z": 3,
    "weights_mean": 2,
    "weights_cov": 3,
    "L_mm": 3,
}


def save_sparse(model: SparseGP, path: str | Path) -> Path:
    """Pickle-free .npz: the padded arrays of :meth:`SparseGP.arrays` and the metadata as JSON."""
    meta = {**model.meta, "format": SPARSE_FORMAT}
    return write_npz(path, **model.arrays(), meta=np.array(json.dumps(meta, default=json_default)))


def sparse_from_npz(a: dict, meta: dict, path: str | Path, prefix: str = "") -> SparseGP:
    """Validate shapes and rebuild (arrays named ``prefix + name``)."""
    g = {k: a[prefix + k] for k in _SPARSE_NDIM}
    n, M, F = g["Z"].shape
    ok = (
        all(g[k].shape == (F,) for k in ("x_mean", "x_std"))
        and all(g[k].shape == (n,) for k in ("y_mean", "y_std", "constant", "noise", "inducing_count"))
        and g["length_scale"].shape == (n, F)
        and g["weights_mean"].shape == (n, M)
        and g["weights_cov"].shape == (n, M, M)
        and g["L_mm"].shape == (n, M, M)
        and len(meta.get("axes", [])) == n
        and np.all((g["inducing_count"] >= 1) & (g["inducing_count"] <= M))
        and np.all(g["inducing_count"] == np.round(g["inducing_count"]))
    )
    if not ok:
        raise DataError(f"{path}: array shapes do not agree with each other or with the metadata")
    if np.any(g["x_std"] <= 0) or np.any(g["y_std"] <= 0) or np.any(g["constant"] <= 0) or np.any(g["length_scale"] <= 0):
        raise DataError(f"{path}: scales and hyperparameters must be positive")
    for j in range(n):
        k = int(g["inducing_count"][j])
        if np.any(np.diag(g["L_mm"][j, :k, :k]) <= 0):
            raise DataError(f"{path}: L_mm[{j}] is not a Cholesky factor (non-positive diagonal)")
    return SparseGP.from_arrays(g, meta)


def load_sparse(path: str | Path) -> SparseGP:
    from .io import load_npz

    a, meta = load_npz(path, _SPARSE_NDIM)
    if meta.get("format") != SPARSE_FORMAT:
        raise DataError(f"{path}: not a gpnft sparse GP model (format {meta.get('format')!r}, expected {SPARSE_FORMAT!r})")
    return sparse_from_npz(a, meta, path)


def _fit(sc, model) -> SparseGP:
    """The sparse posterior of ``gp.size`` inducing points per output on a trained exact GP (a sparse model: itself)."""
    return SparseGP.from_exact(model, sc.gp.size) if isinstance(model, GPModel) else model


register(
    GPMethod(
        "sparse",
        "VFE/DTC predictor with at most gp.size inducing points per output: O(M F + M^2) per step",
        ("size",),
        _fit,
        SparseGP,
    )
)
