"""Closed-loop throughput beside a bare mj_step loop of the same model, measured in one run.

    python benchmarks/bench_loop.py --model runs/arm/model.npz [--config configs/arm.yaml] [--steps 10000]

Prints steps per second, the ratio to the bare loop and to the NFTTSM loop for: bare mj_step,
the full loop with PID and NFTTSM (u_wGPR), GP-NFTTSM with the exact predictor (variance every
step), the sparse predictor (gp.method: sparse) at each --sizes M, the online GP (gp.online),
and the naive per-step scikit-learn predictor; plus the sparse speed-up over the naive loop.
All rows interleaved in one process so load affects them alike; the ratios are taken per repeat
(each row against the reference rows of the same repeat) and their median over --repeat runs is
printed (--stat best: the fastest run, the one least disturbed by other processes). --clock cpu
divides by this thread's CPU time instead of wall time (whole simulate() call, setup included), so
time the process spends preempted by others does not count. The row "as
configured" is GP-NFTTSM with the scenario's own gp section (e.g. arm7's online learning).
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
import time
from pathlib import Path

import mujoco
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # tests.sklearn_reference

from gpnft.plants.base import Plant
from gpnft.plants.scenario import load_scenario
from gpnft.sim.loop import simulate
from gpnft.sim.runner import make_controller

CLOCK = {"wall": time.perf_counter, "cpu": time.thread_time}
clock = CLOCK["wall"]


def bare(plant: Plant, q0, qd0, steps: int) -> float:
    m, d = plant.model, plant.data
    plant.reset(q0, qd0)
    t0 = clock()
    for _ in range(steps):
        mujoco.mj_step(m, d)
    return steps / (clock() - t0)


def closed_loop(sc, plant, ctrl, steps: int) -> float:
    t0 = clock()
    ro = simulate(sc, ctrl, plant=plant, duration=steps * sc.simulation.dt, record_scene=False)
    return ro.steps / (clock() - t0)


def describe_gp(sc) -> str:
    g = sc.gp
    method = "online" if g.online else g.method
    return f"{method}, M <= {g.size}, variance every {g.variance_every}" + (f", {g.budget} Fourier" if method == "online" else "")


def with_gp(sc, **changes):
    return dataclasses.replace(sc, gp=dataclasses.replace(sc.gp, **changes))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--config", default="arm", help="Scenario file or shipped scenario name")
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--model", default=None, help="exact GP model (gpnft train) for the GP rows")
    ap.add_argument("--sizes", default="50,100,200", help="M of the sparse rows")
    ap.add_argument("--naive-steps", type=int, default=500)
    ap.add_argument(
        "--clock", choices=tuple(CLOCK), default="wall", help="cpu: this thread's CPU time (preempted time not counted)"
    )
    ap.add_argument("--stat", choices=("median", "best"), default="median", help="over the repeats (ratios per repeat)")
    args = ap.parse_args()
    global clock
    clock = CLOCK[args.clock]
    sc = load_scenario(args.config)
    plant = Plant(sc)
    q0, qd0 = sc.simulation.q0, sc.simulation.qd0
    sc_var1 = with_gp(sc, variance_every=1)
    rows: dict[str, object] = {"bare mj_step": lambda: bare(plant, q0, qd0, args.steps)}
    for name in ("pid", "nfttsm"):
        rows[f"{name} loop"] = lambda name=name: closed_loop(sc, plant, make_controller(name, sc), args.steps)
    if args.model:
        from gpnft.controllers import NFTTSM
        from gpnft.gp.exact import load_gp
        from tests.sklearn_reference import SklearnCompensator

        rows["gp-nfttsm exact (variance every step)"] = lambda: closed_loop(
            sc, plant, make_controller("gp-nfttsm", with_gp(sc_var1, method="exact", online=False), args.model), args.steps
        )
        for M in [int(v) for v in args.sizes.split(",") if v.strip()]:
            s = with_gp(sc_var1, method="sparse", size=M, online=False)
            ctrl = make_controller("gp-nfttsm", s, args.model)
            label = f"gp-nfttsm sparse M <= {M} (M = {ctrl.compensator.M})"
            rows[label] = lambda s=s: closed_loop(s, plant, make_controller("gp-nfttsm", s, args.model), args.steps)
        rows[f"gp-nfttsm as configured ({describe_gp(sc)})"] = lambda: closed_loop(
            sc, plant, make_controller("gp-nfttsm", sc, args.model), args.steps
        )
        so = with_gp(sc_var1, online=True)
        rows[f"gp-nfttsm online (prior M <= {so.gp.size}, {so.gp.budget} Fourier)"] = lambda: closed_loop(
            so, plant, make_controller("gp-nfttsm", so, args.model), args.steps
        )
        rows[f"gp-nfttsm online cold start ({so.gp.budget} Fourier)"] = lambda: closed_loop(
            so, plant, make_controller("gp-nfttsm", so, None), args.steps
        )
        gp = load_gp(args.model)
        rows["gp-nfttsm naive scikit-learn predict per step"] = lambda: closed_loop(
            sc, plant, NFTTSM(sc.controllers.nfttsm, compensator=SklearnCompensator(gp), name="naive"), args.naive_steps
        )
    results: dict[str, list[float]] = {k: [] for k in rows}
    for _ in range(args.repeat):  # interleaved: every row sees the same load
        for label, fn in rows.items():
            results[label].append(fn())
    # per repeat, each row against the reference rows of the same repeat; then the median (or best) over repeats
    pick = max if args.stat == "best" else statistics.median
    naive_key = "gp-nfttsm naive scikit-learn predict per step"

    def ratio(label: str, ref: str) -> float:
        return pick([a / b for a, b in zip(results[label], results[ref], strict=True)])

    realtime = 1.0 / sc.simulation.dt
    what = "best" if args.stat == "best" else "median"
    runs = f"{what} of {args.repeat} interleaved runs, {args.clock} clock"
    print(f"{sc.name}: n = {sc.n}, dt = {sc.simulation.dt} s, {args.steps} steps, {runs}")
    head = f"| {'loop':<58} | {'steps/s':>9} | {'x bare':>7} | {'x nfttsm':>8} | {'x naive':>8} | {'x real time':>11} |"
    print(head)
    print("|" + "|".join("-" * (len(c)) for c in head.split("|")[1:-1]) + "|")
    for label, v in results.items():
        sps = pick(v)
        xn = f"{ratio(label, naive_key):8.1f}" if naive_key in results else f"{'':8}"
        print(
            f"| {label:<58} | {sps:9.0f} | {ratio(label, 'bare mj_step'):7.3f} | {ratio(label, 'nfttsm loop'):8.2f} | {xn} "
            f"| {sps / realtime:11.1f} |"
        )


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
