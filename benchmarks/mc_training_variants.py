"""Cheaper GP trainings for a Monte Carlo sample, measured against the shipped pipeline on drawn samples.

    python benchmarks/mc_training_variants.py [--duration 10]

Per sample (three fixed draws of the arm's nominal masses and lengths), Algorithm 1 (two rounds) and
the final training as ``gpnft montecarlo`` runs them, then GP-NFTTSM's IAE per joint, for:

* ``cold``: the shipped pipeline (intermediate GP cold-started on gp.fit_points = 300 points);
* ``pilot``: every sample's first training starts from a pilot GP's hyperparameters (one GP trained
  cold on round 1 of the undrawn scenario: ``montecarlo.warm_start: pilot``);
* ``fit N``: the intermediate GP fitted on N points (the final one on 300).

Prints the collection and training seconds, the IAE, each output's log marginal likelihood and
held-out RMSE, and the IAE ratio against ``cold`` (docs/gp-speed.md, "Monte Carlo cost").
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from gpnft.gp.exact import save_gp, train_gp, warm_start_of
from gpnft.plants.scenario import load_scenario
from gpnft.sim.collect import collect, train_intermediate
from gpnft.sim.runner import make_controller, run_controller

DRAWS = (
    ["plant.nominal.m1=2.6", "plant.nominal.l2=0.18"],
    ["plant.nominal.m1=1.5", "plant.nominal.m2=0.65", "plant.nominal.l1=0.33"],
    ["plant.nominal.m2=0.35", "plant.nominal.l1=0.22"],
)


def _silent(*_):
    return None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=10.0, help="s of every run (the arm's is 10)")
    ap.add_argument("--fit", default="100,60", help="intermediate fit points to try")
    ap.add_argument("--out", default="runs/mc_training_variants", help="folder for the models")
    args = ap.parse_args()
    from pathlib import Path

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    dur = [f"simulation.duration={args.duration}"]
    base = load_scenario("arm", dur)
    ds0 = collect(base, base.collect.samples, base.collect.strategy, base.collect.seed, rounds=1, log=_silent)
    pilot = train_intermediate(base, ds0, 0, _silent)  # as gpnft montecarlo's pilot
    variants = [("cold", None, None), ("pilot", warm_start_of(pilot), None)]
    variants += [(f"fit {n}", None, int(n)) for n in args.fit.split(",") if n.strip()]
    for draw in DRAWS:
        ref = None
        for name, warm, fit in variants:
            sc = load_scenario("arm", [*dur, *draw, *([f"gp.fit_points={fit}"] if fit else [])])
            t0 = time.perf_counter()
            ds = collect(sc, sc.collect.samples, sc.collect.strategy, sc.collect.seed, log=_silent, warm_start=warm)
            t_collect, t0 = time.perf_counter() - t0, time.perf_counter()
            opts = {**ds.meta["gp_defaults"], "fit_points": base.gp.fit_points}
            gp = train_gp(ds.X, ds.Y, ds.meta, seed=0, log=_silent, warm_start=ds.meta.get("gp_warm_start"), **opts)
            t_train = time.perf_counter() - t0
            run_sc = load_scenario("arm", [*dur, *draw])
            res = run_controller(run_sc, make_controller("gp-nfttsm", run_sc, save_gp(gp, out / "model.npz")))
            iae = np.array([res.metrics["axes"][a]["IAE"] for a in run_sc.axes])
            ref = iae if ref is None else ref
            print(
                f"{' '.join(draw):55s} {name:6s} collect {t_collect:5.2f} s train {t_train:5.2f} s IAE {np.round(iae, 5)} "
                f"LML {[round(o.log_marginal_likelihood, 1) for o in gp.outputs]} "
                f"RMSE {[round(h['rmse'], 4) for h in gp.meta['holdout']]} IAE ratio {np.round(iae / ref, 3)}"
            )


if __name__ == "__main__":
    main()
