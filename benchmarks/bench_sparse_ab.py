"""Two versions of gpnft/gp/sparse.py side by side in one process: closed-loop steps/s, interleaved.

    git show REV:gpnft/gp/sparse.py > /tmp/sparse_old.py
    python benchmarks/bench_sparse_ab.py /tmp/sparse_old.py --config configs/arm.yaml --model runs/arm/model.npz

Rows: the NFTTSM loop, GP-NFTTSM with the old and the current sparse predictor (both built from
the same exact model, M <= --size, variance every step) and the naive scikit-learn predictor;
best of --repeat interleaved runs, with the ratios to the NFTTSM loop and to the naive loop.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # tests.sklearn_reference

from gpnft.controllers import NFTTSM
from gpnft.gp import sparse
from gpnft.gp.exact import load_gp
from gpnft.plants.base import Plant
from gpnft.plants.scenario import load_scenario
from gpnft.sim.loop import simulate
from tests.sklearn_reference import SklearnStepGP  # noqa: E402


def load_old(path: str):
    spec = importlib.util.spec_from_file_location("gpnft.gp._sparse_ab_old", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look their module up there
    spec.loader.exec_module(mod)
    return mod


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("old", help="an older gpnft/gp/sparse.py")
    ap.add_argument("--config", default="configs/arm.yaml")
    ap.add_argument("--model", required=True)
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--size", type=int, default=100)
    args = ap.parse_args()
    sc = load_scenario(args.config)
    sc = dataclasses.replace(sc, gp=dataclasses.replace(sc.gp, variance_every=1))
    plant, gp = Plant(sc), load_gp(args.model)
    old, new = load_old(args.old).SparseGP.from_exact(gp, args.size), sparse.SparseGP.from_exact(gp, args.size)
    cfg = sc.controllers.nfttsm
    rows = {
        "nfttsm loop": (lambda: NFTTSM(cfg), args.steps),
        "sparse, old code": (lambda: NFTTSM(cfg, estimator=old), args.steps),
        "sparse, current code": (lambda: NFTTSM(cfg, estimator=new), args.steps),
        "naive scikit-learn predict per step": (
            lambda: NFTTSM(cfg, estimator=SklearnStepGP(gp)),
            max(200, args.steps // 10),
        ),
    }
    res: dict[str, list[float]] = {k: [] for k in rows}
    for _ in range(args.repeat):
        for k, (make, steps) in rows.items():
            ro = simulate(sc, make(), plant=plant, duration=steps * sc.simulation.dt, record_scene=False)
            res[k].append(ro.steps / ro.wall_s)
    best = {k: max(v) for k, v in res.items()}
    print(f"{sc.name}: n = {sc.n}, M = {new.M}, {args.steps} steps, best of {args.repeat} interleaved runs")
    print("| loop | steps/s | x nfttsm | x naive |\n|---|---|---|---|")
    for k, v in best.items():
        print(f"| {k} | {v:.0f} | {v / best['nfttsm loop']:.2f} | {v / best['naive scikit-learn predict per step']:.1f} |")


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
