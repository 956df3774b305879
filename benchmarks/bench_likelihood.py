"""Training's likelihood: scikit-learn's evaluation against gpnft/gp/likelihood.py, side by side.

    python benchmarks/bench_likelihood.py [--data runs/arm/data.npz] [--points 300] [--repeat 5]

On a dataset of ``gpnft collect`` (default: one collected here for the arm), standardised as
training does, for each output: the time of one likelihood-and-gradient evaluation (best of
``--repeat`` x 20) and of a whole fit from the cold start (best of ``--repeat``), both ways, and
how far apart the optima are. One BLAS thread, as gpnft trains.
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", default=None, help="a gpnft dataset (.npz); default: collect the arm's")
    ap.add_argument("--points", type=int, default=300, help="hyperparameter points (gp.fit_points)")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()

    from sklearn.gaussian_process import GaussianProcessRegressor

    import gpnft
    from gpnft.gp.kernels import sklearn_kernel
    from gpnft.gp.likelihood import SquaredDifferences, fast_regressor_class, log_marginal_likelihood
    from gpnft.sim.blas import one_blas_thread

    one_blas_thread()
    ds = gpnft.load_dataset(args.data) if args.data else gpnft.collect(gpnft.load_scenario("arm"))
    X, Y = ds.X, ds.Y
    rng = np.random.default_rng(0)
    idx = rng.choice(len(X), min(args.points, len(X)), replace=False)
    Xn = ((X - X.mean(0)) / X.std(0))[idx]
    Yn = ((Y - Y.mean(0)) / Y.std(0))[idx]
    N, F = Xn.shape
    print(f"{N} points, {F} inputs, ARD kernel c RBF(l) + w, one BLAS thread, best of {args.repeat}")
    print(
        "| output | eval ms scikit-learn | eval ms gpnft | x | fit s scikit-learn | fit s gpnft | x | LML scikit-learn "
        "| LML gpnft | max abs d log θ off the bounds |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for j in range(Y.shape[1]):
        y = Yn[:, j]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ref = GaussianProcessRegressor(kernel=sklearn_kernel(F, True, 1e-6)).fit(Xn, y)
        theta, pairs = ref.kernel_.theta, SquaredDifferences(Xn)

        def best(fn, reps):  # noqa: B023 (called at once, in this iteration)
            times = []
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                for _ in range(reps):
                    fn()
                times.append((time.perf_counter() - t0) / reps)
            return min(times)

        e_ref = best(lambda: ref.log_marginal_likelihood(theta, eval_gradient=True), 20)  # noqa: B023
        e_new = best(lambda: log_marginal_likelihood(theta, pairs, y, ref.alpha), 20)  # noqa: B023
        fits = {}
        for name, cls in (("sklearn", GaussianProcessRegressor), ("gpnft", fast_regressor_class())):
            times = []
            for _ in range(args.repeat):
                gpr = cls(kernel=sklearn_kernel(F, True, 1e-6), random_state=0)
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    t0 = time.perf_counter()
                    gpr.fit(Xn, y)
                    times.append(time.perf_counter() - t0)
            fits[name] = (min(times), gpr.log_marginal_likelihood_value_, gpr.kernel_.theta)
        bounds = gpr.kernel_.bounds  # a hyperparameter at a bound (an input the fit ignores) may sit anywhere near it
        inside = [np.all(np.abs(t[:, None] - bounds) > np.log(1.05), axis=1) for t in (fits["sklearn"][2], fits["gpnft"][2])]
        inside = inside[0] & inside[1]
        (f_ref, l_ref, t_ref), (f_new, l_new, t_new) = fits["sklearn"], fits["gpnft"]
        print(
            f"| {ds.meta['axes'][j]} | {e_ref * 1e3:.2f} | {e_new * 1e3:.2f} | {e_ref / e_new:.1f} | {f_ref:.2f} | {f_new:.2f} | "
            f"{f_ref / f_new:.1f} | {l_ref:.6f} | {l_new:.6f} | {np.abs(t_ref - t_new)[inside].max():.1e} |"
        )


if __name__ == "__main__":
    main()
