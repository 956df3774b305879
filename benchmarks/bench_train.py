"""Training time and held-out error: hyperparameters on a subset (gp.fit_points) against all points.

    python benchmarks/bench_train.py runs/arm/data.npz [--fit-points 300,0] [--subsets pivoted,random] [--jobs 2]
    python benchmarks/bench_train.py --synthetic 22x7 [--points 1005]

Wall and CPU seconds (this process and its worker processes; the CPU figure is what a loaded machine cannot distort) and the
held-out RMSE (20 %) per output, for each --fit-points value (0 = all fitting points). The
synthetic dataset (seeded): N points of F uniform inputs in [-1, 1], n outputs
y_j = sum_i sin(a_ji x_i + b_ji) / sqrt(F) with a_ji ~ U(0.5, 2): smooth, of comparable
smoothness to the arm's d against standardised inputs, for timing before a 7-DoF arm exists.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from gpnft.gp.exact import train_gp


def synthetic(F: int, n: int, N: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    X = rng.uniform(-1, 1, (N, F))
    A, B = rng.uniform(0.5, 2.0, (n, F)), rng.uniform(0, 2 * np.pi, (n, F))
    Y = np.stack([np.sum(np.sin(A[j] * X + B[j]), axis=1) / np.sqrt(F) for j in range(n)], axis=1)
    meta = {"axes": [f"j{j + 1}" for j in range(n)], "features": ["q"], "feature_names": [f"x{i}" for i in range(F)]}
    return X, Y, meta


def _children_cpu() -> float:
    t = os.times()
    return t.children_user + t.children_system


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("data", nargs="?")
    ap.add_argument("--synthetic", default=None, help="FxN, e.g. 22x7")
    ap.add_argument("--points", type=int, default=1005)
    ap.add_argument("--fit-points", default="300,0")
    ap.add_argument("--jobs", type=int, default=1, help="outputs optimised at once (processes)")
    ap.add_argument("--subsets", default="pivoted", help="comma-separated subset rules (gpnft.gp.exact.FIT_SUBSETS)")
    args = ap.parse_args()
    if args.synthetic:
        F, n = (int(v) for v in args.synthetic.split("x"))
        X, Y, meta = synthetic(F, n, args.points)
        name = f"synthetic {F} inputs x {n} outputs, {args.points} points"
    else:
        from gpnft.gp.dataset import load_dataset

        ds = load_dataset(args.data)
        X, Y, meta, name = ds.X, ds.Y, ds.meta, args.data
    print(name)
    print("| hyperparameters on | subset | wall s | CPU s | held-out RMSE per output |")
    print("|---|---|---|---|---|")
    for fp in [int(v) for v in args.fit_points.split(",")]:
        for rule in args.subsets.split(",") if fp else ["-"]:
            t, c, ch = time.perf_counter(), time.process_time(), _children_cpu()
            model = train_gp(
                X,
                Y,
                meta,
                ard=True,
                holdout=0.2,
                fit_points=fp,
                fit_subset=rule if fp else "random",
                jobs=args.jobs,
                log=lambda *_: None,
            )
            wall = time.perf_counter() - t
            cpu = time.process_time() - c + _children_cpu() - ch  # this process and its (finished) workers
            rmse = " / ".join(f"{s['rmse']:.3g}" for s in model.meta["holdout"])
            label = f"{fp} points" if fp else "all fitting points"
            print(f"| {label} | {rule} | {wall:.1f} | {cpu:.1f} | {rmse} |", flush=True)


if __name__ == "__main__":
    main()
