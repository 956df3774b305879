"""Every array of short closed-loop runs of the shipped scenarios, written to one .npz.

    PYTHONPATH=<checkout> python tests/_loop_outputs.py OUT.npz [MODEL_DIR]

Uses only the public ``gpnft`` API (``load_scenario``, ``make_controller``, ``simulate``, ``collect``,
``train``, ``save_model``), which the checkouts before and after the package restructure share, so
tests/test_loop_identical.py can run it on both and compare the arrays bit for bit (and a dataset of
Algorithm 1, two rounds: its second round runs GP-NFTTSM). With MODEL_DIR,
small GP models are trained there first when missing (Algorithm 1 on a 1 s horizon, 80 points) and
GP-NFTTSM runs with the exact, sparse and online predictors are added.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import gpnft

HORIZON = 0.3  # s (at least 40 steps)
SCENARIOS = ("arm", "arm7", "arm_encoder", "arm_load", "arm_square_w2", "rendezvous", "rendezvous_nav")
CONTROLLERS = ("nfttsm", "pid", "tde-nfttsm", "oracle-nfttsm", "eso-ntsm", "anftsm")
FIELDS = "t q qd qdd qr qrd qrdd u ud s mu var d_true scene_t scene_xpos scene_xquat".split()
DIVERGING = {  # MuJoCo's bad-control warning at the first step; a bad acceleration at t = 0.08 s
    "huge-gain": ["controllers.nfttsm.K_c=[1.0e+11, 1.0e+11]", "controllers.nfttsm.K_max=[1.0e+12, 1.0e+12]"],
    "coarse-dt": ["simulation.dt=0.02", "controllers.nfttsm.K_c=[1000, 1000]", "controllers.nfttsm.K_max=[2000, 2000]"],
}
GP_SCENARIOS = ("arm", "arm_encoder")
GP_VARIANTS = {
    "exact": ["gp.method=exact", "gp.online=false", "gp.variance_every=1"],
    "sparse": ["gp.method=sparse", "gp.size=20", "gp.online=false", "gp.variance_every=1"],
    "online": ["gp.online=true", "gp.size=20", "gp.budget=16"],
}


def put(out: dict, key: str, ro) -> None:
    for f in FIELDS:
        out[f"{key}/{f}"] = getattr(ro, f)
    for f, a in (ro.extras.get("measured") or {}).items():
        out[f"{key}/measured/{f}"] = a
    out[f"{key}/status"] = np.array(ro.status)
    out[f"{key}/steps"] = np.array(ro.steps)


def run(sc, name: str, model=None, duration: float | None = None):
    ctrl = gpnft.make_controller(name, sc, model)
    dur = duration or max(HORIZON, 40 * sc.simulation.dt)
    return gpnft.simulate(sc, ctrl, duration=dur)


def model_path(model_dir: Path, scen: str) -> Path:
    path = model_dir / f"{scen}_gp.npz"
    if not path.exists():
        sc = gpnft.load_scenario(scen, ["collect.rounds=1", "simulation.duration=1.0", "gp.fit_points=0"])
        data = gpnft.collect(sc, samples=80, seed=0, log=lambda *_: None)
        gpnft.save_model(gpnft.train(data, seed=0), path)
    return path


def main(argv: list[str]) -> int:
    out: dict[str, np.ndarray] = {}
    for scen in SCENARIOS:
        for name in CONTROLLERS:
            sc = gpnft.load_scenario(scen)
            try:
                ro = run(sc, name)
            except gpnft.GpnftError:  # a controller the scenario does not configure
                continue
            put(out, f"{scen}/{name}", ro)
    for case, overrides in DIVERGING.items():
        put(out, f"arm/diverging/{case}", run(gpnft.load_scenario("arm", overrides), "nfttsm", duration=2.0))
    sc = gpnft.load_scenario("arm", ["collect.rounds=2", "simulation.duration=0.5", "gp.method=exact"])
    data = gpnft.collect(sc, samples=40, seed=0, log=lambda *_: None)  # Algorithm 1 runs the loop too
    out["collect/X"], out["collect/Y"] = data.X, data.Y
    if len(argv) > 1:
        for scen in GP_SCENARIOS:
            model = str(model_path(Path(argv[1]), scen))
            for var, ov in GP_VARIANTS.items():
                put(out, f"{scen}/gp-nfttsm/{var}", run(gpnft.load_scenario(scen, ov), "gp-nfttsm", model))
    np.savez(argv[0], **out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
