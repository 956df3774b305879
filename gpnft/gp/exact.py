"""GP training (scikit-learn), pickle-free model files, and the fast per-step predictor.

A model file is an ``.npz`` read with ``allow_pickle=False``: the training inputs and outputs,
the input/output normalisation and each output's kernel hyperparameters, plus a JSON string of
metadata. Loading recomputes the Cholesky factor and alpha = K^-1 y, so a file can only hold
numbers, never code.

Kernel per output j (inputs standardised, outputs standardised):
``k(x, x') = c_j exp(-|(x - x') / l_j|^2 / 2) + w_j [x == x']``, c: ConstantKernel, l: RBF
length-scale(s) (one, or one per input with ``ard``), w: WhiteKernel. Predictive variance
is that of a new observation (it includes w_j, as scikit-learn's ``predict`` does).
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.linalg import cho_solve, cholesky, solve_triangular
from scipy.linalg.blas import dtrsv

from ..controllers.base import StepInput
from ..controllers.estimators import StepGP
from ..errors import DataError, GpnftError
from ..files import json_default, write_npz
from .checks import check_hyperparameters, check_meta, gp_defaults, short_repr
from .dataset import Dataset
from .features import FeatureWriter, feature_names
from .io import FORMAT, SCALING_AND_KERNEL_NDIM, first_line, load_npz, scaling_and_kernel_arrays
from .kernels import pivoted_cholesky_points, rbf
from .methods import GPMethod, register
from .multistart import StartResult, best_index, log_evidence, optimise_start, poor_fit_warning, start_points, summary

SKLEARN_JITTER = 1e-10  # GaussianProcessRegressor's default alpha, added to the training diagonal
GP_DEFAULTS = gp_defaults()  # the scenario's gp section's defaults (written once: gpnft.gp.config.GPConfig)


@dataclass
class OutputGP:
    """One output's GP in standardised units: hyperparameters and the solved system."""

    constant: float
    length_scale: np.ndarray  # (F,) (repeated when isotropic)
    noise: float
    log_marginal_likelihood: float = float("nan")
    L: np.ndarray | None = None  # lower Cholesky factor of K + (noise + jitter) I, (N, N)
    alpha: np.ndarray | None = None  # (N,)


@dataclass
class GPModel(StepGP):
    """n independent GPs on shared inputs; see the module docstring for the kernel. The ``exact``
    method's model (gpnft.gp.methods.GPModelProtocol)."""

    method = "exact"
    format = FORMAT

    X: np.ndarray  # (N, F) raw training inputs
    Y: np.ndarray  # (N, n) raw training outputs (lumped disturbance d)
    x_mean: np.ndarray
    x_std: np.ndarray
    y_mean: np.ndarray
    y_std: np.ndarray
    outputs: list[OutputGP]
    meta: dict = field(default_factory=dict)
    variance_every: int = 1

    @property
    def Xn(self) -> np.ndarray:
        return (self.X - self.x_mean) / self.x_std

    @property
    def Yn(self) -> np.ndarray:
        return (self.Y - self.y_mean) / self.y_std

    def solve(self) -> None:
        """Cholesky factor and alpha of every output from X, Y and the hyperparameters."""
        Xn, Yn = self.Xn, self.Yn
        for j, o in enumerate(self.outputs):
            K = rbf(Xn / o.length_scale, Xn / o.length_scale, o.constant)
            K[np.diag_indices_from(K)] += o.noise + SKLEARN_JITTER
            o.L = cholesky(K.T, lower=True, overwrite_a=True)  # K is symmetric to the bit: in place, in Fortran order
            o.alpha = cho_solve((o.L, True), Yn[:, j])

    def predict(self, Xq: np.ndarray, return_var: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """Batch prediction: mean (m, n) and variance (m, n) of d in physical units."""
        Xq = (np.atleast_2d(Xq) - self.x_mean) / self.x_std
        Xn = self.Xn
        mean = np.zeros((len(Xq), len(self.outputs)))
        var = np.zeros_like(mean)
        for j, o in enumerate(self.outputs):
            Ks = rbf(Xq / o.length_scale, Xn / o.length_scale, o.constant)
            mean[:, j] = Ks @ o.alpha
            if return_var:
                v = solve_triangular(o.L, Ks.T, lower=True)
                var[:, j] = np.maximum(o.constant + o.noise - np.sum(v * v, axis=0), 0.0)
        return mean * self.y_std + self.y_mean, var * self.y_std**2

    # ---- the per-step predictor (gpnft.controllers.estimators.StepGP)

    def prepare(self, n: int) -> None:
        """Preallocate everything the per-step predictor needs."""
        if self.outputs[0].L is None:
            self.solve()
        F = self.X.shape[1]
        self._writer = FeatureWriter(self.meta["features"], n, self.meta.get("phase_periods"))
        if self._writer.size != F:
            raise DataError(f"model expects {F} inputs, the scenario layout gives {self._writer.size}")
        Xn = self.Xn
        self._Xs = [np.ascontiguousarray(Xn / o.length_scale) for o in self.outputs]
        self._Xs_sq = [0.5 * np.sum(X * X, axis=1) for X in self._Xs]
        self._LT = [np.asfortranarray(o.L) for o in self.outputs]
        self._feat = np.zeros(F)
        self._xs = np.zeros(F)
        self._k = np.zeros(len(self.X))
        self._v = np.zeros(len(self.X))
        self._step = 0
        self._inv_ls = [1.0 / o.length_scale for o in self.outputs]
        self._log_c = [np.log(o.constant) for o in self.outputs]
        self._var_prior = [o.constant + o.noise for o in self.outputs]
        self._xm, self._xsd = self.x_mean.copy(), self.x_std.copy()
        self._ym, self._ysd = self.y_mean.copy(), self.y_std.copy()
        self._var_cache = np.zeros(len(self.outputs))

    def predict_step(self, x: StepInput, mean_out: np.ndarray, var_out: np.ndarray) -> None:
        """Mean and variance of d at the current step, written into (n,) buffers."""
        feat, xs, k, v = self._feat, self._xs, self._k, self._v
        self._writer.write(x, feat)
        feat -= self._xm
        feat /= self._xsd
        update_var = self._step % self.variance_every == 0
        self._step += 1
        for j in range(len(self.outputs)):
            np.multiply(feat, self._inv_ls[j], out=xs)
            # log k = log c - |xs - Xs|^2 / 2 = log c + Xs.xs - |Xs|^2/2 - |xs|^2/2
            np.dot(self._Xs[j], xs, out=k)
            k -= self._Xs_sq[j]
            k += self._log_c[j] - 0.5 * np.dot(xs, xs)
            np.exp(k, out=k)
            mean_out[j] = np.dot(k, self.outputs[j].alpha) * self._ysd[j] + self._ym[j]
            if update_var:
                v[:] = k
                dtrsv(self._LT[j], v, lower=1, overwrite_x=1)
                s = self._var_prior[j] - np.dot(v, v)
                self._var_cache[j] = (s if s > 0.0 else 0.0) * self._ysd[j] ** 2
        var_out[:] = self._var_cache

    # ---- compatibility and persistence

    def check_compatible(self, scenario, path: str) -> None:
        check_meta_compatible(self.meta, scenario, path)

    def save(self, path: str | Path) -> Path:
        return save_gp(self, path)

    @classmethod
    def load(cls, path: str | Path) -> GPModel:
        return load_gp(path)

    def info(self) -> dict:
        """Hyperparameters and training summary, for recordings and reports."""
        return {
            **self.meta,
            "points": int(len(self.X)),
            "outputs": [
                {
                    "axis": a,
                    "constant": o.constant,
                    "length_scale": o.length_scale.tolist(),
                    "noise": o.noise,
                    "log_marginal_likelihood": o.log_marginal_likelihood,
                }
                for a, o in zip(self.meta.get("axes", []), self.outputs, strict=False)
            ],
        }


def check_meta_compatible(m: dict, scenario, path: str) -> None:
    """Raise DataError unless a model with metadata ``m`` fits the scenario's axes and input layout."""
    problems = []
    family = scenario.lineage or [scenario.name]
    if m.get("scenario") not in family:
        also = f" (or the scenarios it extends: {', '.join(family[1:])})" if len(family) > 1 else ""
        problems.append(f"it was trained for scenario '{m.get('scenario')}', not '{scenario.name}'{also}")
    if list(m.get("axes", [])) != list(scenario.axes):
        problems.append(f"its axes are {m.get('axes')}, the scenario's {scenario.axes}")
    if list(m.get("features", [])) != list(scenario.gp.features):
        problems.append(f"its inputs are {m.get('features')}, the scenario's gp.features {scenario.gp.features}")
    if "phase" in scenario.gp.features and (m.get("phase_periods") or []) != (scenario.gp.phase_periods or []):
        problems.append(f"its phase periods are {m.get('phase_periods')}, the scenario's {scenario.gp.phase_periods}")
    if problems:
        raise DataError(f"{path}: model cannot be used here: " + "; ".join(problems))


# ----------------------------------------------------------------------------- training


FIT_SUBSETS = ("random", "stratified", "pivoted")


def hyper_subset(Xn: np.ndarray, fit: np.ndarray, k: int, rule: str, rng: np.random.Generator) -> np.ndarray:
    """Sorted indices (k,) of the points the hyperparameters are fitted on, out of ``fit``.

    ``random``: seeded uniform draw; ``stratified``: evenly spaced in the dataset's order (a
    rollout's samples are in time order, so this spreads them over the run); ``pivoted``: greedy
    pivoted Cholesky of a unit-length-scale RBF kernel on the standardised inputs (space filling).
    """
    if rule == "random":
        return np.sort(rng.choice(fit, k, replace=False))
    order = np.sort(fit)
    if rule == "stratified":
        return order[np.round(np.linspace(0, len(order) - 1, k)).astype(int)]
    if rule == "pivoted":
        return np.sort(order[pivoted_cholesky_points(Xn[order], 1.0, k, tol=0.0)])
    raise GpnftError(f"fit_subset must be one of {', '.join(FIT_SUBSETS)}, got {rule!r}")


def _optimise_output(task) -> StartResult:
    """One start of one output's maximum-likelihood fit (:func:`gpnft.gp.multistart.optimise_start`)."""
    X, y, ard, noise_floor, start = task
    return optimise_start(X, y, ard, noise_floor, start)


def _optimise_all(tasks: list, jobs: int | None):
    """Results of :func:`_optimise_output` in task order; ``jobs`` > 1 (None: one per core) runs them in forked processes."""
    import multiprocessing
    import os

    jobs = min(len(tasks), os.cpu_count() or 1) if jobs is None else min(jobs, len(tasks))
    if jobs <= 1 or "fork" not in multiprocessing.get_all_start_methods():
        yield from map(_optimise_output, tasks)
        return
    import sklearn.gaussian_process  # noqa: F401  (imported once here, not in every forked worker)
    import threadpoolctl  # noqa: F401

    pool = multiprocessing.get_context("fork").Pool(jobs, initializer=_ignore_sigint)
    try:
        yield from pool.imap(_optimise_output, tasks)
    except BaseException:  # Ctrl-C (the workers ignore it) or the caller stopped: stop the workers now
        pool.terminate()
        raise
    finally:
        pool.close()
        pool.join()


def _ignore_sigint() -> None:
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def train_options(
    dataset: Dataset,
    ard: bool | None = None,
    restarts: int | None = None,
    max_points: int | None = None,
    holdout: float | None = None,
    fit_points: int | None = None,
    seed: int = 0,
) -> dict:
    """The training options ``gpnft.train`` (and ``gpnft train``) will use: each given value, else the scenario's ``gp``
    section stored in the dataset; validated (one-line :class:`GpnftError` naming the option)."""
    from ..config import MAX_GP_POINTS, MAX_SEED

    d, G = dataset.meta.get("gp_defaults") or {}, GP_DEFAULTS
    opts = {
        "ard": d.get("ard", G["ard"]) if ard is None else ard,
        # a dataset without a scenario's gp section (made in code): one start, as train_gp (gp.restarts is the scenario's)
        "restarts": d.get("restarts", 0) if restarts is None else restarts,
        "max_points": d.get("max_points", G["max_points"]) if max_points is None else max_points,
        "holdout": d.get("holdout", G["holdout"]) if holdout is None else holdout,
        "noise_floor": d.get("noise_floor", G["noise_floor"]),
        "fit_points": d.get("fit_points", G["fit_points"]) if fit_points is None else fit_points,
        # the collection's last intermediate GP (Algorithm 1, round >= 2): where the optimiser starts
        "warm_start": dataset.meta.get("gp_warm_start"),
    }
    if not isinstance(opts["ard"], bool):
        raise GpnftError(f"ard: must be true or false, got {opts['ard']!r}")
    limits = (("restarts", 0, 100), ("max_points", 2, MAX_GP_POINTS), ("fit_points", 0, MAX_GP_POINTS), ("seed", 0, MAX_SEED))
    for key, lo, hi in limits:
        v = seed if key == "seed" else opts[key]
        if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
            raise GpnftError(f"{key}: must be an integer in [{lo}, {hi}], got {v!r}")
    h = opts["holdout"]
    if isinstance(h, bool) or not isinstance(h, (int, float)) or not 0 <= h < 0.9:
        raise GpnftError(f"holdout: must be a fraction in [0, 0.9), got {h!r}")
    n_fit = min(len(dataset.X), opts["max_points"])
    if n_fit - (int(round(h * n_fit)) if h > 0 else 0) < 2:
        raise GpnftError(f"holdout: {h:g} of {n_fit} points leaves fewer than 2 to fit; lower it or collect more samples")
    return opts


def warm_start_source(path: str | Path, scenario) -> GPModel:
    """The exact GP model file ``path`` as a warm start for ``scenario``'s training (same axes and inputs)."""
    meta = load_npz(path, {})[1]
    if meta.get("format", FORMAT) != FORMAT:
        raise DataError(f"{path}: --warm-start takes a model of gpnft train (format {FORMAT}), not {meta.get('format')!r}")
    model = load_gp(path)
    names = feature_names(scenario.gp.features, scenario.axes, scenario.gp.phase_periods)
    if list(model.meta.get("axes", [])) != list(scenario.axes) or list(model.meta.get("feature_names", [])) != names:
        raise DataError(f"{path}: --warm-start model has other axes or GP inputs than the scenario ({scenario.source})")
    return model


def warm_start_of(model: GPModel) -> list[dict]:
    """A trained model's hyperparameters as ``train_gp(warm_start=...)`` takes them (JSON-able)."""
    return [{"constant": o.constant, "length_scale": [float(v) for v in o.length_scale], "noise": o.noise} for o in model.outputs]


def train_gp(
    X: np.ndarray,
    Y: np.ndarray,
    meta: dict,
    ard: bool = False,
    restarts: int = 0,
    max_points: int | None = None,
    holdout: float = GP_DEFAULTS["holdout"],
    noise_floor: float = GP_DEFAULTS["noise_floor"],
    seed: int = 0,
    log=print,
    fit_points: int | None = None,
    fit_subset: str = "pivoted",
    jobs: int | None = 1,
    warm_start: list[dict] | None = None,
) -> GPModel:
    """Fit one GaussianProcessRegressor per output by maximum marginal likelihood.

    With ``holdout`` > 0, hyperparameters are fitted on a random (1 - holdout) part and
    scored on the rest (RMSE and R^2 against predicting zero) by the GP conditioned on the
    whole fitting part; the model then keeps all points with those hyperparameters.
    ``max_points`` subsamples first (seeded). ``fit_points`` = K (fast training): the
    hyperparameters are optimised on a K-point subset of the fitting part (O(K^3) per
    likelihood evaluation instead of O(N^3)) and the GP is then conditioned on all points;
    None or 0: on the whole fitting part. ``fit_subset`` chooses those K points
    (:func:`hyper_subset`; default ``pivoted``, space filling). ``jobs``: outputs optimised at once in forked processes (one BLAS
    thread each; None: one per core); the result does not depend on it. ``warm_start``: per output
    {"constant", "length_scale", "noise"} (standardised units, e.g. an earlier round's GP:
    :func:`warm_start_of`) where the optimiser starts instead of c = 1, l = 1, w = 1e-2.
    """
    rng = np.random.default_rng(seed)
    if max_points is not None and len(X) > max_points:
        keep = np.sort(rng.choice(len(X), max_points, replace=False))
        X, Y = X[keep], Y[keep]
    N, F = X.shape
    x_mean, x_std = X.mean(0), X.std(0)
    x_std[x_std < 1e-12] = 1.0
    y_mean, y_std = Y.mean(0), Y.std(0)
    y_std[y_std < 1e-12] = 1.0
    Xn, Yn = (X - x_mean) / x_std, (Y - y_mean) / y_std
    perm = rng.permutation(N)
    n_test = int(round(holdout * N)) if holdout > 0 else 0
    test, fit = perm[:n_test], perm[n_test:]
    hyper = fit
    if fit_points and fit_points < len(fit):
        hyper = hyper_subset(Xn, fit, fit_points, fit_subset, rng)
    outputs, scores = [], []
    t_all = time.perf_counter()
    seeds = [int(rng.integers(2**31)) for _ in meta["axes"]]  # drawn in order: the same for any ``jobs``
    primaries = [(o["constant"], o["length_scale"], o["noise"]) for o in warm_start] if warm_start else [None] * len(meta["axes"])
    if len(primaries) != len(meta["axes"]) or any(s is not None and len(s[1]) != F for s in primaries):
        raise GpnftError(f"warm_start: expected {len(meta['axes'])} outputs of {F} length-scales each")
    starts = [start_points(Xn[hyper], restarts, seeds[j], primaries[j]) for j in range(len(meta["axes"]))]
    # one task per start of each output (outputs x starts spread over the processes); regrouped per output below
    tasks = [(Xn[hyper], Yn[hyper, j], ard, noise_floor, s) for j in range(len(meta["axes"])) for s in starts[j]]
    fits = _optimise_all(tasks, jobs)
    for j, axis in enumerate(meta["axes"]):
        tried = [next(fits) for _ in starts[j]]
        # the optima of the subset ranked on every fitting point (gpnft/gp/multistart.py)
        evidence = [log_evidence(Xn[fit], Yn[fit, j], r, SKLEARN_JITTER) for r in tried]
        best = tried[best_index(evidence)]
        c, ls, w, lml, at_bounds = best.constant, best.length_scale, best.noise, best.log_marginal_likelihood, best.at_bounds
        wall_s, cpu_s = sum(r.wall_s for r in tried), sum(r.cpu_s for r in tried)
        score = {"axis": axis, "fit_s": wall_s, "fit_cpu_s": cpu_s}
        score["hyper_points"] = int(len(hyper))
        score["starts"] = [
            {"start": r.label, "log_ml": r.log_marginal_likelihood, "log_ml_all_fit_points": e}
            for r, e in zip(tried, evidence, strict=True)
        ]
        score["best_start"] = best.label
        if n_test:
            out_j = OutputGP(constant=c, length_scale=ls, noise=w)
            part = GPModel(X[fit], Y[fit, j : j + 1], x_mean, x_std, y_mean[j : j + 1], y_std[j : j + 1], [out_j])
            part.solve()
            pred = part.predict(X[test], return_var=False)[0][:, 0]
            truth = Y[test, j]
            sq = (pred - truth) ** 2
            sse = float(np.sum(sq))
            score["top_error_share"] = float(sq.max() / sse) if sse > 0 else 0.0
            score.update(
                rmse=float(np.sqrt(sse / n_test)),
                r2_vs_zero=float(1.0 - sse / np.sum(truth**2)) if np.any(truth) else None,
                rms_truth=float(np.sqrt(np.mean(truth**2))),
            )
        outputs.append(OutputGP(constant=c, length_scale=ls, noise=w, log_marginal_likelihood=lml))
        scores.append(score)
        ls_text = f"{ls[0]:.4g}" if not ard else "[" + ", ".join(f"{v:.3g}" for v in ls) + "]"
        line = f"  {axis}: c = {c:.4g}, length-scale = {ls_text}, noise = {w:.3g}, log ML = {lml:.2f}"
        if n_test:
            line += (
                f"; held-out RMSE = {score['rmse']:.4g} (RMS d = {score['rms_truth']:.4g}), R^2 vs 0 = {score['r2_vs_zero']:.6f}"
            )
        if at_bounds:
            line += (
                f"\n      at a bound: {', '.join(at_bounds)}"
                " (length-scale at its upper bound: input unused; noise at its floor: labels are noise-free)"
            )
            score["at_bounds"] = at_bounds
        subset = f" on {len(hyper)} of {len(fit)} points" if len(hyper) < len(fit) else ""
        starts_line = summary(tried, evidence, len(fit))
        if starts_line:
            line += f"\n      {starts_line}"
        log(line + f" [{score['fit_s']:.1f} s wall, {score['fit_cpu_s']:.1f} s CPU{subset}]")
        if n_test:
            floor = meta.get("switching_gain_floor")
            kc = floor[j] if floor else None
            warning = poor_fit_warning(axis, score["rmse"], score["rms_truth"], score["r2_vs_zero"], kc, score["top_error_share"])
            if warning:
                log("  " + warning)
                score["warning"] = warning
    cpu_all = sum(s["fit_cpu_s"] for s in scores)
    log(f"  hyperparameters of {len(scores)} outputs: {time.perf_counter() - t_all:.1f} s wall, {cpu_all:.1f} s CPU in total")
    model = GPModel(
        X=X,
        Y=Y,
        x_mean=x_mean,
        x_std=x_std,
        y_mean=y_mean,
        y_std=y_std,
        outputs=outputs,
        meta={**meta, "ard": ard, "restarts": restarts, "fit_points": fit_points, "holdout": scores, "format": FORMAT},
    )
    model.solve()
    return model


# ----------------------------------------------------------------------------- files


def save_gp(model: GPModel, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays = {
        "X": model.X,
        "Y": model.Y,
        **scaling_and_kernel_arrays(model),
        "log_marginal_likelihood": np.array([o.log_marginal_likelihood for o in model.outputs]),
        "meta": np.array(json.dumps(model.meta, default=json_default)),
    }
    return write_npz(path, **arrays)


def load_gp(path: str | Path) -> GPModel:
    from ..config import MAX_GP_POINTS

    a, meta = load_npz(
        path,
        what="model",
        required={"X": 2, "Y": 2, **SCALING_AND_KERNEL_NDIM, "log_marginal_likelihood": 1},
    )
    if meta.get("format") != FORMAT:
        raise DataError(f"{path}: not a gpnft GP model (format {short_repr(meta.get('format'))}, expected {FORMAT!r})")
    N, F = a["X"].shape
    if N > MAX_GP_POINTS:
        raise DataError(f"{path}: {N} training points, at most {MAX_GP_POINTS} are allowed")
    check_meta(meta, str(path), F, a["Y"].shape[1])
    n = a["Y"].shape[1]
    shapes_ok = (
        a["Y"].shape[0] == N
        and a["x_mean"].shape == (F,)
        and a["x_std"].shape == (F,)
        and a["y_mean"].shape == (n,)
        and a["y_std"].shape == (n,)
        and a["constant"].shape == (n,)
        and a["length_scale"].shape == (n, F)
        and a["noise"].shape == (n,)
        and len(meta.get("axes", [])) == n
        and len(meta.get("feature_names", [])) == F
    )
    if not shapes_ok:
        raise DataError(f"{path}: array shapes do not agree with each other or with the metadata")
    check_hyperparameters(a, str(path))
    outputs = [
        OutputGP(
            float(a["constant"][j]),
            a["length_scale"][j].copy(),
            float(a["noise"][j]),
            float(a["log_marginal_likelihood"][j]),
        )
        for j in range(n)
    ]
    model = GPModel(a["X"], a["Y"], a["x_mean"], a["x_std"], a["y_mean"], a["y_std"], outputs, meta)
    try:
        with np.errstate(all="ignore"):
            model.solve()
    except (np.linalg.LinAlgError, ValueError) as exc:  # not positive definite, or non-finite entries
        raise DataError(f"{path}: its kernel matrix cannot be factorised ({first_line(exc)}); the file is corrupted") from None
    if not all(np.all(np.isfinite(o.alpha)) and np.all(np.isfinite(o.L)) for o in model.outputs):
        raise DataError(f"{path}: its kernel matrix is too ill-conditioned to use (non-finite solve); the file is corrupted")
    return model


register(
    GPMethod(
        "exact",
        "the trained GP itself: O(N) mean, O(N^2) variance per step (the paper's predictor)",
        (),
        lambda sc, model: model,
        GPModel,
    )
)
