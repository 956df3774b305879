"""Online GP: learn from the label of every simulated step, at a fixed per-step cost.

Model, per output j (physical units of d)::

    d_j(x) = mu_j(x) + phi(x) . w_j + e,    phi(x) = cos(Omega z + beta)   (D features, shared by every output)

* mu_j, v_j: the offline sparse model's predictive mean and variance (:mod:`gpnft.gp.sparse`),
  fixed ("the offline model as prior"); mu = v = 0 in a cold start.
* phi: D = ``gp.budget`` random Fourier features (Rahimi & Recht 2007; the sparse-spectrum GP of
  Lazaro-Gredilla et al. 2010) on the standardised inputs z, **one set for all outputs**, so one
  covariance serves every output. Omega's rows are drawn, seeded by ``gp.seed``, from the
  outputs' RBF spectra in turn (row i from output i mod n: N(0, diag(l_j^-2)), l_j the offline
  length-scales of output j): the implied kernel of the online part is the mean of the
  outputs' kernels. ``gp.online_length_scale`` sets one length-scale for every input instead;
  a cold start uses raw SI inputs and ``gp.cold_length_scale``.
* w_j ~ N(0, u_j^2 a^2 I) with a^2 = 2 s^2 / D, s = ``gp.online_signal_std`` (prior variance of the
  online part (u_j s)^2 at every input); one covariance P (D, D) in units of u_j^2, weights W (D, n).
* e: label noise (u_j ``gp.online_noise_std``)^2 (the labels are exact simulation quantities; this
  is a floor that keeps the filter well conditioned).
* u_j, the unit of d_j that s and the noise are counted in (``gp.online_units``): ``output`` (the
  default) = the offline model's standard deviation of d_j (its y_std), or in a cold start the
  running RMS of the labels (weight 1/k, at least 1 - lam; 1 before the first label); ``physical``
  = 1 for every output (rad/s², m/s²). d's scale differs 1000x between the joints of one arm, so one
  number in physical units is wrong for most of them. Because every output shares phi, P and the
  ratio s / noise, the gain P phi / (phi^T P phi + noise^2) is the same in any units: u_j changes the
  predictive variance (and so the switching gain), never the mean; it can therefore be learnt from
  the labels during the run without disturbing the filter.

Predictive variance: v_j(x) + u_j^2 (phi^T P phi + noise^2) + r_j, r_j the running mean (weight 1 - lam)
of the squared error of the model's own prediction of each new label (calibration: d moves
between the step a label comes from and the step that is predicted). ``variance_every`` = k
recomputes the offline part v_j every k steps and holds it in between (the online part is
recomputed every step).

Learning from each step's label, forgetting and the per-step cost: gpnft/gp/online_update.py; the
random Fourier basis: gpnft/gp/online_basis.py; this module: the model, its state, records and files.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ..controllers.estimators import StepGP
from ..errors import DataError
from ..kernels import gp_inputs as kern
from .features import FeatureWriter, feature_names
from .io import load_npz
from .methods import GPMethod, register
from .online_basis import draw_basis, fourier_rows, spectral_rows
from .online_update import RESCALE_BELOW, OnlineStep
from .sparse import _SPARSE_NDIM, SparseGP, sparse_from_npz
from .sparse import _fit as fit_sparse

__all__ = ["ONLINE_FORMAT", "ONLINE_UNITS", "OLD_ONLINE_FORMATS", "RESCALE_BELOW", "OnlineGP", "load_online", "save_online",
           "spectral_rows"]  # fmt: skip


class OnlineGP(OnlineStep, StepGP):
    """The ``online`` method's model (gpnft.gp.methods.GPModelProtocol): learns d during the run from
    every step's label (``learns``: the estimator passes it each step's applied u)."""

    method = "online"
    format = "gpnft-gp-online/2"
    learns = True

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
        units: str = "output",
    ):
        n = len(axes)
        F = len(feature_names(features, axes, phase_periods))
        self.prior, self.n, self.F, self.D = prior, n, F, int(budget)
        self.features, self.axes, self.phase_periods = list(features), list(axes), phase_periods
        self.forgetting, self.signal_std, self.noise_std = float(forgetting), float(signal_std), float(noise_std)
        self.seed = int(seed)
        if units not in ONLINE_UNITS:
            raise DataError(f"{source}: gp.online_units must be one of {', '.join(ONLINE_UNITS)}, got {units!r}")
        self.units = units
        # the unit of d per output that signal_std and noise_std are counted in: the offline model's y_std
        # (with a prior), learnt from the labels (cold start), or 1 (physical units); see the module docstring
        self.unit_from_labels = units == "output" and prior is None
        self.unit = np.asarray(prior.y_std, float).copy() if units == "output" and prior is not None else np.ones(n)
        self.variance_every = 1
        self.calibrate = True
        self.calibration0 = np.zeros(n)
        self.capacity = int(capacity)
        if prior is not None:
            if len(prior.x_mean) != F or len(prior.outputs) != n:
                raise DataError(f"{source}: the prior model's inputs/outputs do not match the scenario's gp.features/axes")
            self.x_mean, self.x_std = prior.x_mean.copy(), prior.x_std.copy()
            if length_scale is None:
                ls = np.stack([o.length_scale for o in prior.outputs])
            else:
                ls = np.full((1, F), float(length_scale))
        else:
            self.x_mean, self.x_std = np.zeros(F), np.ones(F)
            cl = [1.0] if cold_length_scale is None else list(cold_length_scale)
            if len(cl) not in (1, F):
                raise DataError(f"{source}: gp.cold_length_scale needs 1 or {F} values (one per GP input), got {len(cl)}")
            ls = np.broadcast_to(np.asarray(cl, float), (F,))[None, :]
        self.length_scale = ls
        self.Omega, self.beta = draw_basis(self.seed, self.D, ls)  # (D, F), (D,)
        self.amp2 = 2.0 * self.signal_std**2 / self.D  # a^2: prior variance of each weight
        self.W0 = np.zeros((self.D, n))
        self.P0 = self.amp2 * np.eye(self.D)
        self.reset_state()
        self.meta = {
            "method": "online",
            "features": self.features,
            "axes": self.axes,
            "phase_periods": phase_periods,
            "prior": "offline sparse model" if prior is not None else "none (cold start)",
            **({"scenario": prior.meta.get("scenario")} if prior is not None else {}),
        }

    # ---- state: W = W0 + b Wh, P = P0 + alpha Dh (Dh's upper triangle holds it)

    def reset_state(self) -> None:
        """Weights back to the prior (a new run starts from what the prior knows)."""
        D, n = self.D, self.n
        self._Wh = np.zeros((D, n), order="F")
        self._Dh = np.zeros((D, D), order="F")
        self._P0f = np.asfortranarray(self.P0)
        self._plain = not np.any(self.W0) and np.array_equal(self.P0, self.amp2 * np.eye(D))
        self._S = np.zeros(kern.STATE_SIZE)  # the scalars of the state (and, once prepared, the constants)
        self._b = 1.0
        self._alpha = 1.0
        self.labels = 0

    # alpha, b (the forgetting, folded into P and W lazily) and the label count live in the array S the
    # compiled step updates in place (gpnft/kernels/online_gp.py)
    _alpha = property(lambda self: float(self._S[kern.ALPHA]), lambda self, v: self._S.__setitem__(kern.ALPHA, v))
    _b = property(lambda self: float(self._S[kern.B]), lambda self, v: self._S.__setitem__(kern.B, v))
    labels = property(lambda self: int(self._S[kern.LABELS]), lambda self, v: self._S.__setitem__(kern.LABELS, v))

    @property
    def current_unit(self) -> np.ndarray:
        """The unit of d per output (n,) now: learnt so far in a cold start run, else the fixed one."""
        return np.sqrt(self._unit2) if getattr(self, "_buffers_ready", False) else self.unit

    @property
    def W(self) -> np.ndarray:
        """Posterior mean of the weights (D, n)."""
        return self.W0 + self._b * self._Wh

    @property
    def P(self) -> np.ndarray:
        """Posterior covariance of each output's weights (D, D), shared by every output."""
        U = np.triu(self._Dh)
        return self.P0 + self._alpha * (U + np.triu(U, 1).T)

    # ---- per-step buffers

    def prepare(self, n: int) -> None:
        if n != self.n:
            raise DataError(f"the online GP was built for {self.n} axes, the plant has {n}")
        self.reset_state()
        self._buffers()

    def _buffers(self) -> None:
        n, F, D = self.n, self.F, self.D
        self._writer = FeatureWriter(self.features, n, self.phase_periods)
        self._qdd_slices = [sl for sl, attr in self._writer.vector_plan if attr == "qdd_last"]
        p = self.prior
        # one (rows, 2F + 1) matrix on u = [x - x_mean, (x - x_mean)^2, 1]: the prior's log-kernel rows
        # (gpnft.gp.sparse.SparseGP.prepare), then the Fourier arguments Omega (x - x_mean) / x_std + beta
        fourier = fourier_rows(self.Omega, self.beta, self.x_std)
        if p is not None:
            p.prepare(n, compiled=False)  # its arrays only: the online step evaluates the prior itself
            rows = len(p._W)
            self._Wu = np.vstack([p._W, fourier])
            self._P_sp, self._P_mean = p._P, p._P_mean
            self._prior_s = p._prior_s
        else:
            rows = 0
            self._Wu = fourier
        self._u = np.zeros(2 * F + 1)
        self._u[2 * F] = 1.0
        self._centred, self._centred_sq = self._u[:F], self._u[F : 2 * F]
        self._args = np.zeros(rows + D)
        self._logk = self._args[:rows]
        self._phi = self._args[rows:]  # (D,) the shared features of the current input
        if p is not None:
            M = p.M
            self._kfull3 = self._logk.reshape(n, M + 1, 1)
            self._out3 = np.zeros((n, M + 1, 1))
            self._mean_row3 = self._out3[:, :1, :]
            self._mu_off = self._out3[:, 0, 0]  # (n,) view: offline mean
            self._w3 = self._out3[:, 1:, :]
            self._wrow3 = self._out3[:, 1:, 0][:, None, :]
            self._v11 = np.zeros((n, 1, 1))
            self._v1 = self._v11[:, 0, 0]
        self._v_off = np.zeros(n)
        self._feat = np.zeros(F)
        self._g = np.zeros(D)  # P phi at the current input
        self._on = np.zeros(n)  # phi . W
        self._mean_lab = np.zeros(n)  # the prediction of the pending label
        self._res = np.zeros(n)
        self._e2 = np.zeros(n)
        self._H = np.zeros((n, n), order="F")
        self._ub = np.zeros((n, 1), order="F")
        self._label = np.zeros(n)
        self._V = np.zeros((kern.WORK_ROWS, max(n, rows // n + 1 if n else 1)))
        self._innov2 = self._V[kern.INNOV2, :n]  # the calibration term's running mean (n,)
        self._innov2[:] = self.calibration0
        self._unit2 = self._V[kern.UNIT2, :n]  # the squared unit of d per output (learnt from labels in a cold start)
        self._unit2[:] = self.unit**2
        self._sqrt_lam = math.sqrt(self.forgetting)
        self._noise2 = self.noise_std**2
        self._pending = False
        self._step = 0
        self._buffers_ready = True
        self._series = np.full((self.capacity, 3), np.nan)
        self._compiled = self._compiled_step(rows)
        self.__dict__.pop("predict_step", None)
        self._law_after_step = None
        if self._compiled is not None:
            self.predict_step = self._predict_step_compiled  # one call less per step
            self._predict_kernel, self._packed = self._compiled[1], self._compiled[2]
            remember, Hu, S = self._compiled[0], self._compiled[-1], self._S
            self._law_after_step = lambda x, u, a: remember(x.data, u, Hu, S)  # Estimator.after_step, direct

    def law_after_step(self):
        """The compiled label step as ``Estimator.after_step(x, u, a)`` (after :meth:`prepare`), or None (kernels off)."""
        return self._law_after_step

    # ---- batch prediction with the current weights (allocating; for tests and reports)

    def predict(self, Xq: np.ndarray, return_var: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """Mean (m, n) and variance (m, n) of d in physical units at raw inputs (m, F)."""
        Xq = np.atleast_2d(np.asarray(Xq, float))
        Z = (Xq - self.x_mean) / self.x_std
        Phi = np.cos(Z @ self.Omega.T + self.beta)
        mean = Phi @ self.W
        ready = getattr(self, "_buffers_ready", False)
        unit2 = self._unit2 if ready else self.unit**2
        var = (np.einsum("id,de,ie->i", Phi, self.P, Phi)[:, None] + self.noise_std**2) * unit2[None, :]
        var = var + (self._innov2 if ready else self.calibration0)[None, :]
        if self.prior is not None:
            m0, v0 = self.prior.predict(Xq)
            mean, var = mean + m0, var + v0
        return mean, np.broadcast_to(var, mean.shape).copy()

    def adopt_posterior(self) -> None:
        """Make the current weights the prior, so the next run starts from what this one learned."""
        self.W0, self.P0 = self.W, self.P
        if getattr(self, "_buffers_ready", False):
            self.calibration0 = self._innov2.copy()
            self.unit = self.current_unit
        self.reset_state()

    # ---- compatibility, records and files

    def check_compatible(self, scenario, path: str) -> None:
        """Its prior's check (a cold-start model fits any scenario of its axes and inputs, checked by prepare)."""
        if self.prior is not None:
            self.prior.check_compatible(scenario, path)

    def save(self, path: str | Path) -> Path:
        return save_online(self, path)

    @classmethod
    def load(cls, path: str | Path) -> OnlineGP:
        return load_online(path)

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
            "inducing_points": self.prior.M if self.prior is not None else 0,
            "fourier_features": self.D,
            "forgetting": self.forgetting,
            "signal_std": self.signal_std,
            "noise_std": self.noise_std,
            "units": self.units,
            "unit": [float(v) for v in self.current_unit],
            "seed": self.seed,
            "labels_used": int(self.labels),
        }


ONLINE_UNITS = ("output", "physical")
ONLINE_FORMAT = OnlineGP.format
OLD_ONLINE_FORMATS = ("gpnft-gp-online/1",)
_ONLINE_NDIM = {"Omega": 2, "beta": 1, "x_mean": 1, "x_std": 1, "length_scale": 2, "W": 2, "P": 2, "calibration": 1}


def save_online(model: OnlineGP, path: str | Path) -> Path:
    """Pickle-free .npz of an online GP's current state (its prior model under ``prior_*``)."""
    from ..files import json_default, write_npz

    arrays = {k: getattr(model, k) for k in ("Omega", "beta", "x_mean", "x_std", "length_scale", "W", "P")}
    ready = getattr(model, "_buffers_ready", False)
    arrays["calibration"] = model._innov2 if ready else model.calibration0
    arrays["unit"] = model.current_unit
    if model.prior is not None:
        arrays.update({f"prior_{k}": v for k, v in model.prior.arrays().items()})
    meta = {
        **model.meta,
        "format": ONLINE_FORMAT,
        "budget": model.D,
        "forgetting": model.forgetting,
        "signal_std": model.signal_std,
        "noise_std": model.noise_std,
        "units": model.units,
        "seed": model.seed,
        "labels_used": int(model.labels),
        "prior_meta": model.prior.meta if model.prior is not None else None,
    }
    return write_npz(path, **arrays, meta=np.array(json.dumps(meta, default=json_default)))


def load_online(path: str | Path) -> OnlineGP:
    """Rebuild a saved online GP; its saved state becomes the prior of the next run."""
    meta = load_npz(path, {})[1]
    if meta.get("format") in OLD_ONLINE_FORMATS:
        raise DataError(
            f"{path}: an online GP of an earlier gpnft ({meta['format']}, one feature set per output); its learned state "
            f"does not carry over to {ONLINE_FORMAT}: run with its offline model as --model and learn again"
        )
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
            units=str(meta.get("units", "physical")),  # files before per-output units: physical units of d
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise DataError(f"{path}: online model metadata is incomplete ({exc})") from None
    n, D, F = model.n, model.D, model.F
    shapes = {"Omega": (D, F), "beta": (D,), "x_mean": (F,), "x_std": (F,), "W": (D, n), "P": (D, D), "calibration": (n,)}
    if any(a[k].shape != s for k, s in shapes.items()) or a["length_scale"].shape[1:] != (F,):
        raise DataError(f"{path}: array shapes do not agree with each other or with the metadata")
    if not np.allclose(a["P"], a["P"].T, rtol=0, atol=1e-12 * max(1.0, float(np.abs(a["P"]).max()))):
        raise DataError(f"{path}: array 'P' is not symmetric")
    for k in ("Omega", "beta", "x_mean", "x_std", "length_scale"):
        setattr(model, k, a[k].copy())
    model.W0, model.P0 = a["W"].copy(), a["P"].copy()
    model.calibration0 = a["calibration"].copy()
    if "unit" in a:
        if a["unit"].shape != (n,) or not np.all(np.isfinite(a["unit"])) or np.any(a["unit"] < 0):
            raise DataError(f"{path}: array 'unit' must hold {n} finite non-negative numbers")
        model.unit = a["unit"].copy()
    model.unit_from_labels = False  # a saved state's unit is its prior's (the next run starts from what this one learnt)
    model.reset_state()
    model.labels = int(meta.get("labels_used", 0))
    return model


def _fit(sc, model) -> OnlineGP:
    """The online GP of the scenario's gp section, on the sparse posterior of ``model`` as prior (None: a cold start)."""
    g = sc.gp
    prior = fit_sparse(sc, model) if model is not None else None
    return OnlineGP(
        prior,
        g.features,
        sc.axes,
        g.phase_periods,
        budget=g.budget,
        forgetting=g.forgetting,
        signal_std=g.online_signal_std,
        noise_std=g.online_noise_std,
        units=g.online_units,
        length_scale=g.online_length_scale,
        cold_length_scale=g.cold_length_scale,
        seed=g.seed,
        capacity=sc.steps,
        source=sc.source,
    )


register(
    GPMethod(
        "online",
        "learns d from every step's label during the run (shared random Fourier features on the sparse model "
        "as prior, or a cold start without a model)",
        (
            "size",
            "budget",
            "forgetting",
            "online_signal_std",
            "online_noise_std",
            "online_units",
            "online_length_scale",
            "cold_length_scale",
            "seed",
        ),
        _fit,
        OnlineGP,
        needs_model=False,
        offline="sparse",
        resumes=True,
    )
)
