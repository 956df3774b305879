"""Closed-loop throughput beside a bare mj_step loop of the same model, measured in one run.

    python benchmarks/bench_loop.py [--config arm] [--steps 5000] [--model runs/arm/model.npz] \
        [--baseline CHECKOUT] [--clock wall|cpu]

Prints steps per second, the ratio to the bare loop, to the NFTTSM loop and to real time, and the
controller's time per step (p50 / p99 µs, estimator + law, as the loop measures it) for: bare
mj_step, the full loop with PID and NFTTSM (u_wGPR), the NFTTSM loop again (the noise between two
equal rows) and without the controller timing (what the timing costs), GP-NFTTSM with the exact
predictor (variance every step), the sparse predictor (gp.method: sparse) at each --sizes M, the
online GP (gp.online) with and without the model as prior, and the naive per-step scikit-learn
predictor; plus the speed-up over it.

Each row runs in a worker process per checkout (this one and, with ``--baseline``, another, e.g. the
code before a change: its rows are printed beside this one's, with the ratio after / before); all
rows of all checkouts are interleaved, ``--repeat`` times, so load affects them alike, and the
fastest run of each row is reported (on a shared machine the one least disturbed by other
processes). ``--clock cpu`` measures steps/s in thread CPU time instead of wall time (steadier when
other processes compete for the cores; the controller's p50 / p99 stay wall time).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NAIVE = "gp-nfttsm naive scikit-learn predict per step"


def _api():
    """(load_scenario, Plant, simulate, make_controller) of whichever package layout is imported."""
    try:
        from gpnft.plants.base import Plant
        from gpnft.plants.scenario import load_scenario
        from gpnft.sim.loop import simulate
        from gpnft.sim.runner import make_controller
    except ImportError:  # the flat layout before the restructure
        from gpnft.plant import Plant
        from gpnft.runner import make_controller
        from gpnft.simulate import simulate

        from gpnft.config import load_scenario
    return load_scenario, Plant, simulate, make_controller


def _rows(args) -> dict:
    """label -> function running that row once and returning (steps/s, controller ns per step or None)."""
    import inspect

    import mujoco

    load_scenario, Plant, simulate, make_controller = _api()
    sc = load_scenario(args.config)
    plant = Plant(sc)
    q0, qd0 = sc.simulation.q0, sc.simulation.qd0
    timed_loop = "time_controller" in inspect.signature(simulate).parameters

    def bare():
        m, d = plant.model, plant.data
        plant.reset(q0, qd0)
        t0 = time.perf_counter()
        for _ in range(args.steps):
            mujoco.mj_step(m, d)
        return args.steps / (time.perf_counter() - t0), None

    def loop(s, ctrl, steps=args.steps, **kw):
        ro = simulate(s, ctrl, plant=plant, duration=steps * s.simulation.dt, record_scene=False, **kw)
        return ro.steps / ro.wall_s, getattr(ro, "controller_ns", None)

    def with_gp(s, **changes):
        return dataclasses.replace(s, gp=dataclasses.replace(s.gp, **changes))

    rows = {"bare mj_step": bare}
    for name in ("pid", "nfttsm", "eso-ntsm"):
        if name == "eso-ntsm" and getattr(sc.controllers, "eso_ntsm", None) is None:
            continue
        rows[f"{name} loop"] = lambda name=name: loop(sc, make_controller(name, sc))
    rows["nfttsm loop again (the noise between two equal rows)"] = lambda: loop(sc, make_controller("nfttsm", sc))
    if timed_loop:
        rows["nfttsm loop, controller not timed"] = lambda: loop(sc, make_controller("nfttsm", sc), time_controller=False)
    if args.model:
        import gpnft
        from gpnft.controllers import NFTTSM

        sys.path.insert(0, str(Path(gpnft.__file__).resolve().parents[1]))  # the checkout's own tests/
        try:
            from gpnft.gp.exact import load_gp
        except ImportError:
            from gpnft.gp.model import load_gp  # an older checkout
        try:
            from tests.sklearn_reference import SklearnStepGP
        except ImportError:
            try:
                from tests.sklearn_reference import SklearnCompensator as SklearnStepGP  # before the rename
            except ImportError:
                from gpnft.gp.model import SklearnCompensator as SklearnStepGP  # an older checkout

        var1 = with_gp(sc, variance_every=1)
        exact = with_gp(var1, method="exact", online=False)
        rows["gp-nfttsm exact (variance every step)"] = lambda: loop(exact, make_controller("gp-nfttsm", exact, args.model))
        for M in [int(v) for v in args.sizes.split(",") if v.strip()]:
            s = with_gp(var1, method="sparse", size=M, online=False)
            est = make_controller("gp-nfttsm", s, args.model).estimator
            label = f"gp-nfttsm sparse M <= {M} (M = {getattr(est, 'model', est).M})"
            rows[label] = lambda s=s: loop(s, make_controller("gp-nfttsm", s, args.model))
        so = with_gp(var1, online=True)
        rows[f"gp-nfttsm online (prior M <= {so.gp.size}, {so.gp.budget} Fourier)"] = lambda: loop(
            so, make_controller("gp-nfttsm", so, args.model)
        )
        rows[f"gp-nfttsm online cold start ({so.gp.budget} Fourier)"] = lambda: loop(so, make_controller("gp-nfttsm", so, None))
        g = sc.gp  # the scenario's own gp section (e.g. arm7: online, M <= 30, offline variance every 10 steps)
        mode = "online" if g.online else g.method
        rows[f"gp-nfttsm as configured ({mode}, M <= {g.size}, variance every {g.variance_every})"] = lambda: loop(
            sc, make_controller("gp-nfttsm", sc, args.model)
        )
        gp = load_gp(args.model)
        rows[NAIVE] = lambda: loop(sc, NFTTSM(sc.controllers.nfttsm, SklearnStepGP(gp), name="naive"), args.naive_steps)
    rows["_info"] = lambda: (f"{sc.name}: n = {sc.n}, dt = {sc.simulation.dt} s", sc.simulation.dt)
    return rows


def worker(args) -> None:
    """Answer 'rows' and 'run LABEL' lines on stdin with one JSON line each on stdout."""
    import numpy as np

    np.seterr(all="ignore")
    if not args.blas_pool:  # one BLAS thread, as the gpnft command runs (gpnft/sim/blas.py), in every checkout
        import scipy.linalg  # noqa: F401
        from threadpoolctl import threadpool_limits

        threadpool_limits(limits=1, user_api="blas")
    if args.clock == "cpu":  # the loop's wall_s (and the bare loop) read time.perf_counter at call time
        time.perf_counter = time.thread_time
    rows = _rows(args)
    out = sys.stdout
    for line in sys.stdin:
        cmd, _, label = line.strip().partition(" ")
        if cmd == "rows":
            reply = [k for k in rows if k != "_info"]
        elif cmd == "info":
            reply = rows["_info"]()
        else:
            sps, ns = rows[label]()
            us = None if ns is None or len(ns) == 0 else np.percentile(np.asarray(ns) / 1e3, [50.0, 99.0]).tolist()
            reply = {"sps": sps, "us": us}
        out.write(json.dumps(reply) + "\n")
        out.flush()


class Worker:
    def __init__(self, name: str, checkout: Path, argv: list[str]):
        env = {**os.environ, "PYTHONPATH": str(checkout)}
        self.name = name
        self.proc = subprocess.Popen(
            [sys.executable, __file__, "--worker", *argv], env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
        )
        self.rows = self.ask("rows")

    def ask(self, line: str):
        self.proc.stdin.write(line + "\n")
        self.proc.stdin.flush()
        reply = self.proc.stdout.readline()
        if not reply:
            raise SystemExit(f"the {self.name} worker stopped (see its error above)")
        return json.loads(reply)

    def close(self) -> None:
        self.proc.stdin.close()
        self.proc.wait()


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--config", default="arm", help="Scenario file or shipped scenario name")
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--model", default=None, help="exact GP model (gpnft train) for the GP rows")
    ap.add_argument("--sizes", default="50,100,200", help="M of the sparse rows")
    ap.add_argument("--naive-steps", type=int, default=500)
    ap.add_argument("--clock", choices=("wall", "cpu"), default="wall", help="steps/s in wall or thread CPU time")
    ap.add_argument("--blas-pool", action="store_true", help="leave BLAS its thread pool (the gpnft command uses one thread)")
    ap.add_argument("--baseline", type=Path, default=None, help="another checkout whose rows to measure beside these")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    args, _ = ap.parse_known_args()
    if args.worker:
        return worker(args)
    argv = [a for a in sys.argv[1:] if a != "--baseline" and a != str(args.baseline)]
    if args.model:
        argv += ["--model", str(Path(args.model).resolve())]
    if Path(args.config).suffix:  # a file (a shipped scenario's name is resolved by each checkout)
        argv += ["--config", str(Path(args.config).resolve())]
    workers = [Worker("this", ROOT, argv)]
    if args.baseline:
        workers.append(Worker("before", args.baseline.resolve(), argv))
    labels = list(dict.fromkeys(label for w in workers for label in w.rows))
    best: dict[tuple[str, str], dict] = {}
    for _ in range(args.repeat):  # interleaved: every row of every checkout sees the same load
        for label in labels:
            for w in workers:
                if label in w.rows:
                    r = w.ask(f"run {label}")
                    key = (label, w.name)
                    if key not in best or r["sps"] > best[key]["sps"]:
                        best[key] = r
    info, dt = workers[0].ask("info")
    for w in workers:
        w.close()
    blas = "BLAS thread pool" if args.blas_pool else "one BLAS thread"
    print(f"{info}, {args.steps} steps, best of {args.repeat} interleaved runs, {args.clock} clock, {blas}")
    head = (
        f"| {'loop':<58} | {'code':<6} | {'steps/s':>9} | {'x bare':>7} | {'x nfttsm':>8} | {'x naive':>8} | "
        f"{'x real time':>11} | {'ctrl µs p50':>11} | {'ctrl µs p99':>11} | {'x before':>8} |"
    )
    print(head)
    print("|" + "|".join("-" * len(c) for c in head.split("|")[1:-1]) + "|")
    for label in labels:
        for w in workers:
            r = best.get((label, w.name))
            if r is None:
                continue
            sps = r["sps"]
            base, ref = best[("bare mj_step", w.name)]["sps"], best[("nfttsm loop", w.name)]["sps"]
            naive = best.get((NAIVE, w.name))
            xn = f"{sps / naive['sps']:8.1f}" if naive else f"{'':8}"
            p50, p99 = (f"{v:11.1f}" for v in r["us"]) if r["us"] else (f"{'-':>11}", f"{'-':>11}")
            before = best.get((label, "before"))
            xb = f"{sps / before['sps']:8.2f}" if before and w.name != "before" else f"{'':8}"
            print(
                f"| {label:<58} | {w.name:<6} | {sps:9.0f} | {sps / base:7.3f} | {sps / ref:8.2f} | {xn} | "
                f"{sps * dt:11.1f} | {p50} | {p99} | {xb} |"
            )


if __name__ == "__main__":
    main()
