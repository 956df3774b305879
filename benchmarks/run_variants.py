"""One closed-loop run per controller variant: IAE, final error and RMSE of the estimate of d.

    python benchmarks/run_variants.py configs/arm_square_w4.yaml runs/arm/model.npz \\
        gp-nfttsm,online=true nfttsm pid oracle-nfttsm
    python benchmarks/run_variants.py configs/arm_square_w4.yaml none gp-nfttsm,online=true   # no model

A variant is a controller name followed by comma-separated gp.FIELD=VALUE overrides.
"""

from __future__ import annotations

import dataclasses
import sys

import numpy as np

from gpnft.plants.scenario import load_scenario
from gpnft.sim.runner import make_controller, run_controller


def main() -> None:
    cfg, model = sys.argv[1], (None if sys.argv[2] == "none" else sys.argv[2])
    sc0 = load_scenario(cfg)
    for v in sys.argv[3:]:
        name, *sets = v.split(",")
        g, kw = sc0.gp, {}
        for s_ in sets:
            k, val = s_.split("=")
            old = getattr(g, k)
            kw[k] = (val == "true") if isinstance(old, bool) else type(old)(val)
        sc = dataclasses.replace(sc0, gp=dataclasses.replace(g, **kw))
        ctrl = make_controller(name, sc, model if name == "gp-nfttsm" else None)
        ro = run_controller(sc, ctrl).rollout
        iae = np.round(np.sum(np.abs(ro.pos_error), 0) * ro.dt, 4)
        rmse = np.sqrt(np.mean((ro.mu - ro.d_true) ** 2, 0)) if ctrl.has_estimate else None
        eT = np.abs(ro.pos_error[-1])
        print(v, ro.status, f"{ro.steps / ro.wall_s:.0f} st/s", "IAE", iae, "e(T)", eT, "rmse d", rmse, flush=True)


if __name__ == "__main__":
    main()
