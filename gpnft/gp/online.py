"""Online GP: learn from the label of every simulated step, at a fixed per-step cost.

Model, per output j (physical units of d)::

    d_j(x) = b_j + Phi_j(x) . w_j + e,   Phi_j = [y_std_j phi_j(x) ; psi_j(x)]   (M + D features)

* phi_j: the whitened Nystrom features L_m^-1 k_j(Z_j, x) of the offline sparse model
  (:mod:`gpnft.gp.sparse`), with prior N(m_off, S_off) = its VFE posterior ("the offline model
  as prior"), b_j = y_mean_j. Absent in a cold start (M = 0, b_j = 0).
* psi_j: D = ``gp.budget`` random Fourier features (Rahimi & Recht 2007; the sparse-spectrum GP
  of Lazaro-Gredilla et al. 2010) of an RBF kernel on the same standardised inputs,
  psi = s sqrt(2/D) cos(Omega_j z + beta), Omega ~ N(0, diag(l_j^-2)) seeded by ``gp.seed``;
  prior N(0, I). s = ``gp.online_signal_std``; l_j = the offline length-scales of output j (or
  ``gp.online_length_scale``); a cold start uses raw SI inputs and ``gp.cold_length_scale``.
* e: label noise ``gp.online_noise_std``^2 (the labels are exact simulation quantities; this
  is a floor that keeps the filter well conditioned). The offline kernel's part that the
  inducing points cannot represent, v0 = y_std^2 (c + noise - |phi|^2), is added to the
  predictive variance (as in DTC/VFE) but not to the update's noise: far from the offline
  data (v0 -> prior variance) the Fourier part must still learn at full gain.

Calibration: the predictive variance also adds r_j, the running mean (weight 1 - lam) of the
squared error of the model's own prediction of each new label, so that +-2 sigma also covers
what the weights cannot know: d moving between the step a label comes from and the step that
is predicted (``calibrate = False`` turns this off).

Learning (a Kalman filter on the weights, as in incremental sparse-spectrum GP regression,
Gijsberts & Metta 2013, with forgetting): at step k + 1 the exact label of step k,
d_k = q''_k - H0(q_k)^-1 u_k, is formed from StepInput only (q''_k is ``x.qdd_last`` at
step k + 1; H0_k and u_k are copied after step k), paired with step k's input (its q'' slot
set to q''_k, as in the offline data), and used for every prediction from step k + 1 on.
Before each update the weights relax towards their prior, w <- w0 + sqrt(lam)(w - w0),
P <- lam P + (1 - lam) P0 (lam = ``gp.forgetting``; an Ornstein-Uhlenbeck weight process whose
stationary law is the prior, so P stays bounded by max(P, P0)), then the rank-one Bayesian
update with the label. Per step: two feature evaluations, O((M + D) F + (M + D)^2) per output,
all outputs batched; the size never grows.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np
from scipy.linalg.lapack import dposv

from ..controllers.base import StepInput
from ..errors import DataError
from .features import FeatureWriter, feature_names
from .sparse import SparseGP


class OnlineGP:
    """Compensator (NFTTSM's protocol, plus ``after_step``) that learns d during the run."""

    method = "online"

    def __init__(
        self,
        prior: SparseGP | None,
        features: list[str],
        axes: list[str],
        phase_periods: list[float] | None,
        budget: int = 64,
        forgetting: float = 0.999,
        signal_std: float = 1.0,
        noise_std: float = 1e-2,
        length_scale: float | None = None,
        cold_length_scale: list[float] | None = None,
        seed: int = 0,
        capacity: int = 0,
        source: str = "<memory>",
    ):
        n = len(axes)
        F = len(feature_names(features, axes, phase_periods))
        self.prior, self.n, self.F, self.D = prior, n, F, int(budget)
        self.features, self.axes, self.phase_periods = list(features), list(axes), phase_periods
        self.forgetting, self.signal_std, self.noise_std = float(forgetting), float(signal_std), float(noise_std)
        self.seed = int(seed)
        self.variance_every = 1
        self.calibrate = True
        self.calibration0 = np.zeros(n)
        self.capacity = int(capacity)
        if prior is not None:
            if len(prior.x_mean) != F or len(prior.outputs) != n:
                raise DataError(f"{source}: the prior model's inputs/outputs do not match the scenario's gp.features/axes")
            self.x_mean, self.x_std = prior.x_mean.copy(), prior.x_std.copy()
            self.b = prior.y_mean.copy()
            if length_scale is None:
                ls = np.stack([o.length_scale for o in prior.outputs])
            else:
                ls = np.full((n, F), float(length_scale))
        else:
            self.x_mean, self.x_std, self.b = np.zeros(F), np.ones(F), np.zeros(n)
            cl = [1.0] if cold_length_scale is None else list(cold_length_scale)
            if len(cl) not in (1, F):
                raise DataError(f"{source}: gp.cold_length_scale needs 1 or {F} values (one per GP input), got {len(cl)}")
            ls = np.broadcast_to(np.asarray(cl, float), (F,))[None, :].repeat(n, 0)
        self.length_scale = ls
        rng = np.random.default_rng(self.seed)
        omega = rng.standard_normal((self.D, F))
        self.Omega = omega[None, :, :] / ls[:, None, :]  # (n, D, F)
        self.beta = rng.uniform(0.0, 2.0 * math.pi, self.D)
        self._build_prior()
        self.meta = {
            "method": "online",
            "features": self.features,
            "axes": self.axes,
            "phase_periods": phase_periods,
            "prior": "offline sparse model" if prior is not None else "none (cold start)",
            **({"scenario": prior.meta.get("scenario")} if prior is not None else {}),
        }

    # ---- prior and state

    def _build_prior(self) -> None:
        n, D = self.n, self.D
        p = self.prior
        M = p.M if p is not None else 0
        self.M = M
        T = M + D
        self.w0 = np.zeros((n, T))
        self.P0 = np.zeros((n, T, T))
        self.P0[:, M:, M:] = np.eye(D)
        self.Linv = np.zeros((n, M, M))
        self.scale = np.ones((n, T))  # y_std for the Nystrom features, 1 for the Fourier features
        self.nys_prior = np.zeros(n)  # y_std^2 (c + noise)
        if p is not None:
            from scipy.linalg import solve_triangular

            for j, o in enumerate(p.outputs):
                m = len(o.Z)
                self.w0[j, :m] = o.weights_mean
                self.P0[j, :m, :m] = o.weights_cov
                self.Linv[j, :m, :m] = solve_triangular(o.L, np.eye(m), lower=True)
                self.scale[j, :M] = p.y_std[j]
                self.nys_prior[j] = p.y_std[j] ** 2 * (o.constant + o.noise)
        self.reset_state()

    def reset_state(self) -> None:
        """Weights back to the prior (a new run starts from what the prior knows)."""
        self.w = self.w0.copy()
        self.P = self.P0.copy()
        self.labels = 0

    # ---- per-step buffers

    def prepare(self, n: int) -> None:
        if n != self.n:
            raise DataError(f"the online GP was built for {self.n} axes, the plant has {n}")
        self.reset_state()
        self._buffers()

    def _buffers(self) -> None:
        n, F, T, M, D = self.n, self.F, self.M + self.D, self.M, self.D
        self._writer = FeatureWriter(self.features, n, self.phase_periods)
        self._qdd_slices = [sl for sl, attr in self._writer.vector_plan if attr == "qdd_last"]
        if self.prior is not None:
            self.prior.prepare(n)
        self._buffers_ready = True
        self._feat = np.zeros(F)  # current raw input
        self._feat_prev = np.zeros(F)  # step k's raw input, waiting for its label
        self._z = np.zeros(F)
        self._Phi = np.zeros((n, T))
        self._Phi3 = self._Phi[:, :, None]
        self._phi = self._Phi[:, :M]  # view: Nystrom part
        self._psi = self._Phi[:, M:]  # view: Fourier part
        self._psi3 = self._psi[:, :, None]
        self._phi3 = self._phi[:, :, None]
        self._z3 = np.zeros((1, F, 1))
        self._g = np.zeros((n, T))
        self._g3 = self._g[:, :, None]
        self._gT3 = self._g[:, None, :]
        self._outer = np.zeros((n, T, T))
        self._v0 = np.zeros(n)
        self._q = np.zeros(n)
        self._tmp = np.zeros(n)
        self._res = np.zeros(n)
        self._gw = np.zeros((n, T))
        self._res_col = self._res[:, None]
        self._q_col = self._q[:, None]
        self._P0s = (1.0 - self.forgetting) * self.P0
        self._scale_nys = self.scale[:, :M].copy()
        self._sqrt_lam = math.sqrt(self.forgetting)
        self._rff_amp = self.signal_std * math.sqrt(2.0 / D)
        self._noise2 = self.noise_std**2
        self._H = np.zeros((n, n), order="F")
        self._Hk = np.zeros((n, n))
        self._u = np.zeros(n)
        self._ub = np.zeros((n, 1), order="F")
        self._label = np.zeros(n)
        self._innov2 = self.calibration0.copy()  # running mean of squared one-step errors (the calibration term)
        self._e2 = np.zeros(n)
        self._pending = False
        self._have_prev = False
        self._step = 0
        cap = self.capacity
        self._series = np.full((cap, 3), np.nan)

    def _features(self, raw: np.ndarray) -> None:
        """Phi (n, T) and the unrepresented variance v0 (n,) at a raw input (F,)."""
        z = self._z
        np.subtract(raw, self.x_mean, out=z)
        z /= self.x_std
        if self.M:
            # Nystrom part: phi = L^-1 k(Z, x), scaled to physical units
            self.prior.kernel_vectors(raw)
            np.matmul(self.Linv, self.prior._k3, out=self._phi3)
            np.einsum("ij,ij->i", self._phi, self._phi, out=self._tmp)
            np.subtract(self.prior._var_prior, self._tmp, out=self._v0)
            np.maximum(self._v0, 0.0, out=self._v0)
            self._v0 *= self.prior._ysd2
            self._phi *= self._scale_nys
        else:
            self._v0[:] = 0.0
        self._z3[0, :, 0] = z
        np.matmul(self.Omega, self._z3, out=self._psi3)
        self._psi += self.beta
        np.cos(self._psi, out=self._psi)
        self._psi *= self._rff_amp

    def _predict(self, mean_out: np.ndarray, var_out: np.ndarray) -> None:
        np.einsum("ij,ij->i", self._Phi, self.w, out=mean_out)
        mean_out += self.b
        np.matmul(self.P, self._Phi3, out=self._g3)
        np.einsum("ij,ij->i", self._Phi, self._g, out=self._q)
        np.add(self._v0, self._q, out=var_out)
        var_out += self._noise2
        if self.calibrate:
            var_out += self._innov2
        np.maximum(var_out, 0.0, out=var_out)

    def _update(self) -> None:
        """Forgetting, then the rank-one Bayesian update with the pending label at the pending input."""
        lam = self.forgetting
        if lam < 1.0:
            self.w -= self.w0
            self.w *= self._sqrt_lam
            self.w += self.w0
            self.P *= lam
            self.P += self._P0s
        self._features(self._feat_prev)
        g, s_, res = self._g, self._q, self._res
        np.matmul(self.P, self._Phi3, out=self._g3)  # g = P Phi
        np.einsum("ij,ij->i", self._Phi, g, out=s_)
        s_ += self._noise2  # innovation variance s = Phi^T P Phi + noise^2
        np.einsum("ij,ij->i", self._Phi, self.w, out=res)
        res += self.b
        np.subtract(self._label, res, out=res)
        np.multiply(res, res, out=self._e2)  # squared error of the prediction the model makes of this label
        self._innov2 *= self.forgetting
        self._e2 *= 1.0 - self.forgetting
        self._innov2 += self._e2
        res /= s_
        np.multiply(g, self._res_col, out=self._gw)
        self.w += self._gw  # w += P Phi (y - mean) / s
        np.sqrt(s_, out=s_)
        g /= self._q_col
        np.matmul(self._g3, self._gT3, out=self._outer)
        self.P -= self._outer  # P -= P Phi Phi^T P / s
        self.labels += 1

    def predict_step(self, x: StepInput, mean_out: np.ndarray, var_out: np.ndarray) -> None:
        t0 = time.perf_counter()
        if self._pending:
            # label of the previous step: d_{k-1} = q''_{k-1} - H0_{k-1}^-1 u_{k-1}, all from StepInput
            self._H[:] = self._Hk
            self._ub[:, 0] = self._u
            dposv(self._H, self._ub, lower=0, overwrite_a=1, overwrite_b=1)
            np.subtract(x.qdd_last, self._ub[:, 0], out=self._label)
            for sl in self._qdd_slices:
                self._feat_prev[sl] = x.qdd_last
            self._update()
        t1 = time.perf_counter()
        self._writer.write(x, self._feat)
        self._feat_prev[:] = self._feat
        self._features(self._feat)
        self._predict(mean_out, var_out)
        k = self._step
        if k < len(self._series):
            self._series[k, 0] = self.M + self.D
            self._series[k, 1] = self.labels
            self._series[k, 2] = (t1 - t0) * 1e6
        self._step += 1

    def after_step(self, x: StepInput, u: np.ndarray) -> None:
        self._Hk[:] = x.H0
        self._u[:] = u
        self._pending = True

    # ---- batch prediction with the current weights (allocating; for tests and reports)

    def predict(self, Xq: np.ndarray, return_var: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """Mean (m, n) and variance (m, n) of d in physical units at raw inputs (m, F)."""
        if not getattr(self, "_buffers_ready", False):
            self._buffers()
        Xq = np.atleast_2d(np.asarray(Xq, float))
        mean, var = np.zeros((len(Xq), self.n)), np.zeros((len(Xq), self.n))
        raw = np.zeros(self.F)
        for i, row in enumerate(Xq):
            raw[:] = row
            self._features(raw)
            self._predict(mean[i], var[i])
        return mean, var

    def adopt_posterior(self) -> None:
        """Make the current weights the prior, so the next run starts from what this one learned."""
        self.w0, self.P0 = self.w.copy(), self.P.copy()

    # ---- records

    def series(self, steps: int) -> dict:
        """Rollout.extras["series"] entries: model size and update cost per step."""
        s = np.full((steps, 3), np.nan)
        m = min(steps, len(self._series))
        s[:m] = self._series[:m]
        return {
            "/gp/online/size": (["features", "labels"], s[:, :2]),
            "/gp/online/update_us": (["update"], s[:, 2:3]),
        }

    def info(self) -> dict:
        return {
            **self.meta,
            "inducing_points": self.M,
            "fourier_features": self.D,
            "forgetting": self.forgetting,
            "signal_std": self.signal_std,
            "noise_std": self.noise_std,
            "seed": self.seed,
            "labels_used": int(self.labels),
        }


ONLINE_FORMAT = "gpnft-gp-online/1"
_ONLINE_NDIM = {"Omega": 3, "beta": 1, "x_mean": 1, "x_std": 1, "b": 1, "length_scale": 2, "w": 2, "P": 3, "calibration": 1}


def save_online(model: OnlineGP, path: str | Path) -> Path:
    """Pickle-free .npz of an online GP's current state (its prior model under ``prior_*``)."""
    from ..files import json_default, write_npz

    arrays = {k: getattr(model, k) for k in _ONLINE_NDIM if k != "calibration"}
    arrays["calibration"] = model._innov2 if getattr(model, "_buffers_ready", False) else model.calibration0
    if model.prior is not None:
        arrays.update({f"prior_{k}": v for k, v in model.prior.arrays().items()})
    meta = {
        **model.meta,
        "format": ONLINE_FORMAT,
        "budget": model.D,
        "forgetting": model.forgetting,
        "signal_std": model.signal_std,
        "noise_std": model.noise_std,
        "seed": model.seed,
        "labels_used": int(model.labels),
        "prior_meta": model.prior.meta if model.prior is not None else None,
    }
    return write_npz(path, **arrays, meta=np.array(json.dumps(meta, default=json_default)))


def load_online(path: str | Path) -> OnlineGP:
    """Rebuild a saved online GP; its saved state becomes the prior of the next run."""
    from .io import load_npz
    from .sparse import _SPARSE_NDIM, sparse_from_npz

    a, meta = load_npz(path, _ONLINE_NDIM)
    if meta.get("format") != ONLINE_FORMAT:
        raise DataError(f"{path}: not a gpnft online GP model (format {meta.get('format')!r}, expected {ONLINE_FORMAT!r})")
    prior = None
    if meta.get("prior_meta") is not None:
        missing = [k for k in _SPARSE_NDIM if f"prior_{k}" not in a]
        if missing:
            raise DataError(f"{path}: array 'prior_{missing[0]}' is missing")
        prior = sparse_from_npz(a, meta["prior_meta"], path, prefix="prior_")
    try:
        model = OnlineGP(
            prior,
            meta["features"],
            meta["axes"],
            meta.get("phase_periods"),
            budget=int(meta["budget"]),
            forgetting=float(meta["forgetting"]),
            signal_std=float(meta["signal_std"]),
            noise_std=float(meta["noise_std"]),
            seed=int(meta["seed"]),
            source=str(path),
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise DataError(f"{path}: online model metadata is incomplete ({exc})") from None
    n, T = model.w.shape
    shapes = {"Omega": model.Omega.shape, "beta": (model.D,), "x_mean": (model.F,), "x_std": (model.F,), "b": (n,)}
    shapes.update({"length_scale": (n, model.F), "w": (n, T), "P": (n, T, T), "calibration": (n,)})
    if any(a[k].shape != s for k, s in shapes.items()):
        raise DataError(f"{path}: array shapes do not agree with each other or with the metadata")
    for k in _ONLINE_NDIM:
        if k != "calibration":
            setattr(model, k, a[k].copy())
    model.calibration0 = a["calibration"].copy()
    model.labels = int(meta.get("labels_used", 0))
    model.adopt_posterior()
    return model
