"""Multi-start ML-II: where each output's optimiser starts, and the best of several starts kept.

With one ARD length-scale per input (19-22 inputs on a 6-7 joint arm) the log marginal likelihood
has several local optima; one L-BFGS-B start lands in one of them by chance (docs/gp-speed.md,
"Training without a lottery": one published arm's last wrist reached log ML 1003 / held-out RMSE
42 rad/s² from one start and 1079 / 2.4 from another). ``gp.restarts`` = R adds R starts to the
first one (the warm start of Algorithm 1's last round, else c = 1, l = 1, w = 1e-2):

1. the median heuristic: every length-scale = the median distance between two standardised inputs
   (the usual data-driven scale; it starts the optimiser where all inputs are weighted alike);
2. from the second on, seeded random starts: each length-scale log-uniform in
   [0.1, 3 x median distance], c log-uniform in [0.3, 3], w log-uniform in [1e-5, 1e-2]
   (standardised units, inside the kernel's bounds: gpnft/gp/kernels.py).

Each start is a full L-BFGS-B optimisation on the ``fit_points`` subset. The optima are then ranked
by the log marginal likelihood of **every fitting point** (the points the model is conditioned on;
one O(N^3) evaluation per start), and the best is kept (ties: the earliest). Ranked on the subset
alone, a start can win there and lose badly on the rest: measured on that wrist, the subset's best
of 11 starts (log ML 501 on 300 points) had a held-out RMSE of 161 rad/s², the whole fitting part's
best (2122 on 804 points) 28.6. The starts are drawn from the output's own seed, so the result does
not depend on how many processes run them.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import numpy as np

from .kernels import bound_name, kernel_params, sklearn_kernel

MEDIAN_ROWS = 256  # inputs used for the median heuristic (all pairs of this many rows)


@dataclass(frozen=True)
class Start:
    """One starting point of the optimiser (standardised units) and where it came from."""

    label: str  # "warm", "default", "median", "random 1", ...
    constant: float
    length_scale: np.ndarray  # (F,)
    noise: float


@dataclass(frozen=True)
class StartResult:
    """What one start's optimisation reached."""

    label: str
    constant: float
    length_scale: np.ndarray
    noise: float
    log_marginal_likelihood: float
    at_bounds: list[str]
    wall_s: float
    cpu_s: float


def median_distance(X: np.ndarray) -> float:
    """Median Euclidean distance between two distinct rows of X (N, F) (the first ``MEDIAN_ROWS``)."""
    Z = X[:MEDIAN_ROWS]
    sq = np.sum(Z * Z, axis=1)
    D2 = sq[:, None] + sq[None, :] - 2.0 * Z @ Z.T
    iu = np.triu_indices(len(Z), 1)
    d = np.sqrt(np.maximum(D2[iu], 0.0))
    d = d[d > 0]
    return float(np.median(d)) if len(d) else 1.0


def start_points(X: np.ndarray, restarts: int, seed: int, primary: tuple | None = None) -> list[Start]:
    """1 + ``restarts`` starts for one output's inputs X (N, F), standardised; ``primary`` = (c, l, w) or None."""
    F = X.shape[1]
    if primary is None:
        starts = [Start("default", 1.0, np.ones(F), 1e-2)]
    else:
        starts = [Start("warm", float(primary[0]), np.asarray(primary[1], float), float(primary[2]))]
    if restarts <= 0:
        return starts
    med = median_distance(X)
    starts.append(Start("median", 1.0, np.full(F, med), 1e-2))
    rng = np.random.default_rng(seed)
    hi = max(3.0 * med, 1.0)
    for i in range(restarts - 1):
        ls = np.exp(rng.uniform(np.log(0.1), np.log(hi), F))
        c = float(np.exp(rng.uniform(np.log(0.3), np.log(3.0))))
        w = float(np.exp(rng.uniform(np.log(1e-5), np.log(1e-2))))
        starts.append(Start(f"random {i + 1}", c, ls, w))
    return starts


def optimise_start(X: np.ndarray, y: np.ndarray, ard: bool, noise_floor: float, start: Start | None) -> StartResult:
    """One L-BFGS-B optimisation of the log marginal likelihood from ``start`` (one BLAS thread)."""
    from sklearn.exceptions import ConvergenceWarning
    from threadpoolctl import threadpool_limits

    from .likelihood import fast_regressor_class

    t0, c0 = time.perf_counter(), time.process_time()
    F = X.shape[1]
    raw = None if start is None or start.label == "default" else (start.constant, start.length_scale, start.noise)
    kernel = sklearn_kernel(F, ard, noise_floor, raw)
    # scikit-learn's regressor and optimiser; the likelihood it evaluates computed without the (N, N, P) tensor
    gpr = fast_regressor_class()(kernel=kernel, n_restarts_optimizer=0, normalize_y=False)
    with warnings.catch_warnings(record=True) as caught, threadpool_limits(1):
        # one BLAS thread: at a few hundred points, threads cost more than they give on shared cores
        warnings.simplefilter("always", ConvergenceWarning)
        gpr.fit(X, y)
    at_bounds = sorted({bound_name(str(w.message)) for w in caught if issubclass(w.category, ConvergenceWarning)})
    c, ls, w = kernel_params(gpr.kernel_, F)
    lml = float(gpr.log_marginal_likelihood_value_)
    label = "default" if start is None else start.label
    return StartResult(label, c, ls, w, lml, at_bounds, time.perf_counter() - t0, time.process_time() - c0)


def log_evidence(X: np.ndarray, y: np.ndarray, r: StartResult, jitter: float) -> float:
    """log p(y | θ) of the points X (N, F), y (N,) (standardised) at a start's optimum θ; -inf if K_y is singular."""
    from scipy.linalg import cho_solve, cholesky

    from .kernels import rbf

    Z = X / r.length_scale
    K = rbf(Z, Z, r.constant)
    K[np.diag_indices(len(X))] += r.noise + jitter
    try:
        L = cholesky(K, lower=True, check_finite=False, overwrite_a=True)
    except np.linalg.LinAlgError:
        return -np.inf
    alpha = cho_solve((L, True), y, check_finite=False)
    return float(-0.5 * y @ alpha - np.log(np.diag(L)).sum() - 0.5 * len(X) * np.log(2 * np.pi))


def best_index(scores: list[float]) -> int:
    """Index of the highest finite score (the earliest on a tie; 0 if none is finite)."""
    best = 0
    for i, v in enumerate(scores):
        if np.isfinite(v) and (not np.isfinite(scores[best]) or v > scores[best]):
            best = i
    return best


def summary(results: list[StartResult], scores: list[float], points: int) -> str:
    """One line: how many starts, the best and where it started, the spread and how many reached it."""
    if len(results) == 1:
        return ""
    b = best_index(scores)
    values = np.asarray(scores, float)
    finite = values[np.isfinite(values)]
    near = int(np.sum(finite >= values[b] - 1.0))
    lo = f"{finite.min():.2f}" if len(finite) else "-inf"
    return (
        f"{len(results)} starts, ranked by log ML on {points} points: best {values[b]:.2f} from the "
        f"{results[b].label} start, lowest {lo}; {near} of {len(results)} within 1 of the best"
    )


# held-out error above this share of the output's RMS (R^2 vs 0 below 1 - 0.02^2 = 0.9996) is flagged when it also
# exceeds the scenario's switching gain K_c (docs/gp-speed.md, "Training without a lottery": why these two)
POOR_RELATIVE_RMSE = 0.02


def poor_fit_warning(
    axis: str, rmse: float, rms: float, r2: float | None, floor: float | None, top_share: float | None = None
) -> str:
    """A one-line warning naming the output when its held-out error is poor, else ''. ``top_share``: the largest
    held-out error's share of the squared error (named when it is most of it: one outlier, often a start-up transient)."""
    rel = rmse / rms if rms > 0 else 0.0
    if rel <= POOR_RELATIVE_RMSE or (floor is not None and rmse <= floor):
        return ""
    above = f" and above K_c = {floor:g}, the switching gain that must dominate what the GP leaves" if floor is not None else ""
    r2_text = f", R^2 vs 0 = {r2:.4f}" if r2 is not None else ""
    one = f"; one held-out point holds {100 * top_share:.0f} % of its squared error" if top_share and top_share > 0.5 else ""
    return (
        f"warning: {axis}: held-out RMSE {rmse:.3g} is {100 * rel:.1f} % of RMS d ({rms:.3g}{r2_text}){above}{one}; "
        "try more starts (--restarts 8), hyperparameters on every point (--fit-points 0), more data "
        "(gpnft collect --samples), or GP inputs that explain this output (gp.features)"
    )
