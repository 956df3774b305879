"""The final GP trained with and without the warm start, on the same freshly collected data.

    python benchmarks/bench_warm_start.py [--config arm] [--repeat 2]

Collects as ``gpnft collect`` does (the config's rounds), then trains the final GP as ``gpnft
train`` does (one process) starting from c = 1, l = 1, w = 1e-2 (cold) and from the last
intermediate GP's hyperparameters (warm, ``meta.gp_warm_start``), interleaved; prints the
optimiser's CPU seconds, the log marginal likelihood and the held-out RMSE per output.
"""

from __future__ import annotations

import argparse
import time

from gpnft.gp.exact import train_gp
from gpnft.plants.scenario import load_scenario
from gpnft.sim.collect import collect


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--config", default="arm")
    ap.add_argument("--repeat", type=int, default=2)
    args = ap.parse_args()
    sc = load_scenario(args.config)
    ds = collect(sc, sc.collect.samples, sc.collect.strategy, sc.collect.seed, log=lambda *_: None)
    opts = ds.meta["gp_defaults"]
    for _ in range(args.repeat):
        for name, warm in (("cold", None), ("warm", ds.meta.get("gp_warm_start"))):
            t0 = time.perf_counter()
            m = train_gp(ds.X, ds.Y, ds.meta, seed=0, log=lambda *_: None, warm_start=warm, jobs=1, **opts)
            cpu = sum(s["fit_cpu_s"] for s in m.meta["holdout"])
            lml = " / ".join(f"{o.log_marginal_likelihood:.1f}" for o in m.outputs)
            rmse = " / ".join(f"{s['rmse']:.3g}" for s in m.meta["holdout"])
            wall = time.perf_counter() - t0
            print(f"{name}: fit CPU {cpu:.2f} s (wall {wall:.1f} s), log ML {lml}, held-out RMSE {rmse}", flush=True)


if __name__ == "__main__":
    main()
