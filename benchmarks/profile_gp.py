"""Profile one closed-loop GP-NFTTSM run (pyinstrument), and time the controller's compute per step.

    python benchmarks/profile_gp.py --config arm7 --model runs/arm7/model.npz --steps 3000 [--set gp.online=true]

Prints pyinstrument's top lines of the simulate() call (setup excluded), then the controller's
compute per step (estimator + law, ``Controller.compute`` wrapped in ``time.perf_counter_ns``)
as p50 / p99 / max in µs and p99 as a fraction of dt. ``--set`` takes ``gp.FIELD=VALUE`` (YAML
values) like ``gpnft run``. ``--no-profile`` skips pyinstrument (its sampling slows the run).
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np
import yaml

from gpnft.plants.base import Plant
from gpnft.plants.scenario import load_scenario
from gpnft.sim.loop import simulate
from gpnft.sim.runner import make_controller


def timed(ctrl, store: list[int], clock=time.perf_counter_ns):
    """Wrap ``ctrl.compute`` so that each call's duration (ns of ``clock``) is appended to ``store``."""
    inner = ctrl.compute

    def compute(*a, **k):
        t0 = clock()
        out = inner(*a, **k)
        store.append(clock() - t0)
        return out

    ctrl.compute = compute
    return ctrl


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--config", default="arm7")
    ap.add_argument("--model", default=None)
    ap.add_argument("--controller", default="gp-nfttsm")
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--set", action="append", default=[], help="gp.FIELD=VALUE")
    ap.add_argument("--no-profile", action="store_true")
    ap.add_argument("--lines", type=int, default=25)
    ap.add_argument("--repeat", type=int, default=1, help="timed runs; the percentiles pool every step")
    args = ap.parse_args()
    sc = load_scenario(args.config)
    changes = {}
    for s in args.set:
        key, _, value = s.partition("=")
        if not key.startswith("gp."):
            raise SystemExit(f"--set {s}: only gp.FIELD=VALUE here")
        changes[key[3:]] = yaml.safe_load(value)
    sc = dataclasses.replace(sc, gp=dataclasses.replace(sc.gp, **changes))
    plant = Plant(sc)
    ctrl = make_controller(args.controller, sc, args.model)
    duration = args.steps * sc.simulation.dt
    simulate(sc, ctrl, plant=plant, duration=0.05, record_scene=False)  # warm-up
    if not args.no_profile:
        from pyinstrument import Profiler

        prof = Profiler(interval=0.0002)
        prof.start()
        ro = simulate(sc, ctrl, plant=plant, duration=duration, record_scene=False)
        prof.stop()
        text = prof.output_text(unicode=False, color=False, show_all=False)
        print("\n".join(text.splitlines()[: args.lines]))
        print(f"(profiled run: {ro.steps / ro.wall_s:.0f} steps/s)")
    for name, clock in (("wall (perf_counter)", time.perf_counter_ns), ("thread CPU (thread_time)", time.thread_time_ns)):
        ns: list[int] = []
        rates = []
        for _ in range(args.repeat):
            ctrl = timed(make_controller(args.controller, sc, args.model), ns, clock)
            ro = simulate(sc, ctrl, plant=plant, duration=duration, record_scene=False)
            rates.append(ro.steps / ro.wall_s)
        us = np.array(ns) / 1e3
        p50, p99, mx = np.percentile(us, 50), np.percentile(us, 99), us.max()
        print(
            f"{sc.name}, {args.controller} {changes or ''}, {name}: {np.median(rates):.0f} steps/s; controller compute per step "
            f"p50 {p50:.1f} µs, p99 {p99:.1f} µs, max {mx:.0f} µs; p99 = {p99 / (sc.simulation.dt * 1e6):.3f} dt"
        )


if __name__ == "__main__":
    main()
