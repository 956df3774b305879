"""Per-call cost of the online GP's compiled step (gpnft/kernels/online_gp.py), each call alone.

    python benchmarks/online_step.py --config arm --model runs/arm/model.npz [--calls 20000]

Builds GP-NFTTSM with the online GP (the model as its prior, offline variance every step) as the loop
does, runs 2000 steps of the scenario so the state is a learned one, then times, best of 5 x --calls
repetitions on one fixed step input: the whole controller (law (25) + the GP), the GP alone
(``predict_step`` + ``after_step``), the compiled step with a label pending and the offline variance
(what every step of a run does), without the label, without the variance, and ``remember``. Microseconds
per call, one BLAS thread. docs/gp-speed.md ("Issue 18, fourth round") has the figures.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time

import numpy as np

import gpnft
from gpnft.controllers.base import StepInput
from gpnft.errors import GpnftError
from gpnft.kernels import gp_inputs
from gpnft.plants.scenario import load_scenario
from gpnft.sim.loop import simulate
from gpnft.sim.runner import make_controller


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="arm")
    ap.add_argument("--model", required=True, help="exact GP model (gpnft train), the online GP's prior")
    ap.add_argument("--calls", type=int, default=20000)
    args = ap.parse_args()
    gpnft.one_blas_thread()
    sc = load_scenario(args.config)
    sc = dataclasses.replace(sc, gp=dataclasses.replace(sc.gp, online=True, variance_every=1))
    ctrl = make_controller("gp-nfttsm", sc, args.model)
    simulate(sc, ctrl, duration=2000 * sc.simulation.dt, record_scene=False)
    gp = ctrl.estimator.model
    if gp._compiled is None:
        raise SystemExit("the compiled kernels are off (numba missing or GPNFT_JIT=0)")
    remember, predict, packed, Hu = gp._compiled
    S = gp._S
    n = sc.n
    x = StepInput(n)
    x.data[:] = np.random.default_rng(0).uniform(-0.1, 0.1, x.data.size)
    x.H0[:] = np.eye(n)
    u, mu, var = np.zeros(n), np.zeros(n), np.zeros(n)

    def kernel(label: bool, variance: bool):
        def call():
            S[gp_inputs.PENDING] = float(label)
            predict(x.data, x.t, *packed, variance, mu, var, gp._series, 1 << 62)

        return call

    after = gp.law_after_step()  # the compiled label step, as the estimator calls it

    def gp_alone():
        gp.predict_step(x, mu, var)
        after(x, u, None)

    rows = {
        "controller: law (25) + the online GP": lambda: ctrl.compute(x, u),
        "the online GP: predict_step + after_step": gp_alone,
        "compiled step, label pending, offline variance": kernel(True, True),
        "compiled step, no label, offline variance": kernel(False, True),
        "compiled step, no label, no variance": kernel(False, False),
        "remember (after the law)": lambda: remember(x.data, u, Hu, S),
    }
    print(f"{sc.name}: n = {n}, D = {gp.D} Fourier features, prior M = {gp.prior.M if gp.prior else 0}, "
          f"F = {gp.F} inputs; µs per call, best of 5 x {args.calls}")  # fmt: skip
    for label, fn in rows.items():
        best = np.inf
        for _ in range(5):
            t0 = time.perf_counter()
            for _ in range(args.calls):
                fn()
            best = min(best, (time.perf_counter() - t0) / args.calls * 1e6)
        print(f"| {label:<50} | {best:6.2f} |")


if __name__ == "__main__":
    try:
        main()
    except GpnftError as exc:  # a bad scenario or model: one line, exit 2
        print(f"error: {exc}", file=sys.stderr)
        raise SystemExit(2) from None
    except KeyboardInterrupt:
        raise SystemExit(130) from None
