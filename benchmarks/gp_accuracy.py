"""Sparse and online GP against the exact GP and the true d, along closed-loop runs.

    python benchmarks/gp_accuracy.py --config configs/arm.yaml --model runs/arm/model.npz [--sizes 25,50,100]

For each predictor (exact; sparse at each M; online with the model as prior; online cold
start) one full closed-loop GP-NFTTSM run: steps/s, per axis the RMSE of its estimate mu
against the true lumped disturbance d (and its ratio to the exact GP's along the exact GP's
run), the RMSE of the sparse mean against the exact mean at the same inputs (the exact
GP's run), the fraction of steps with d inside mu +- 2 sigma, IAE and max |e(T)|.
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

from gpnft.gp.features import build_features
from gpnft.plants.scenario import load_scenario
from gpnft.sim.runner import make_controller, run_controller


def fmt(v) -> str:
    return " / ".join(f"{x:.3g}" for x in np.atleast_1d(v))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--config", required=True)
    ap.add_argument("--model", required=True)
    ap.add_argument("--sizes", default="25,50,100")
    ap.add_argument("--duration", type=float, default=None)
    args = ap.parse_args()
    sc = load_scenario(args.config)
    if args.duration:
        sc = dataclasses.replace(sc, simulation=dataclasses.replace(sc.simulation, duration=args.duration))

    def variant(**gp):
        return dataclasses.replace(sc, gp=dataclasses.replace(sc.gp, variance_every=1, **gp))

    runs = [("exact", variant(method="exact", online=False), args.model)]
    runs += [(f"sparse M<={M}", variant(method="sparse", size=int(M), online=False), args.model) for M in args.sizes.split(",")]
    runs += [(f"online (prior: sparse M<={sc.gp.size})", variant(online=True), args.model)]
    runs += [("online cold start", variant(online=True), None)]
    exact_ro = None
    print(f"{sc.name}: one run each, {sc.simulation.duration} s")
    cols = "predictor, M, steps/s, RMSE(mu - d), x exact, RMSE(mean - exact mean), +-2 sigma coverage, IAE"
    cols += ", max abs e(T) (rad or m)"
    print("| " + " | ".join(cols.split(", ")) + " |")
    print("|---|---|---|---|---|---|---|---|---|")
    for label, s, model in runs:
        ctrl = make_controller("gp-nfttsm", s, model)
        ro = run_controller(s, ctrl).rollout
        comp = ctrl.estimator
        if label == "exact":
            size = f"N = {len(comp.X)}"
        elif label.startswith("sparse"):
            size = "/".join(str(len(o.Z)) for o in comp.outputs)
        else:
            size = f"{comp.M} + {comp.D}"
        err = np.sqrt(np.mean((ro.mu - ro.d_true) ** 2, axis=0))
        if exact_ro is None:
            exact_ro, exact_err = ro, err
        cover = np.mean(np.abs(ro.mu - ro.d_true) <= 2 * np.sqrt(ro.var), axis=0)
        vs_exact = "–"
        if label.startswith("sparse"):
            e = exact_ro
            qdd_last = np.vstack([np.zeros((1, e.qdd.shape[1])), e.qdd[:-1]])
            Xq = build_features(s.gp.features, qdd_last, e.qd, e.q, e.t, s.gp.phase_periods)
            vs_exact = fmt(np.sqrt(np.mean((comp.predict(Xq, return_var=False)[0] - e.mu) ** 2, axis=0)))
        iae = np.sum(np.abs(ro.pos_error), axis=0) * ro.dt
        cells = [label, size, f"{ro.steps / ro.wall_s:.0f}", fmt(err), fmt(err / exact_err), vs_exact, fmt(cover), fmt(iae)]
        cells.append(f"{np.max(np.abs(ro.pos_error[-1])):.2g}")
        print("| " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
