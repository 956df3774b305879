"""Multi-start ML-II side by side: ``gpnft train``'s training (gpnft.api.train, as the CLI runs it: the
dataset's gp defaults and warm start, one process per core) for each --restarts value, interleaved over
--repeats, in one run.

    python benchmarks/bench_restarts.py runs/arm/data.npz [--restarts 0,3] [--repeats 3]

Per restarts value: the median wall and CPU seconds (this process and its finished workers; the CPU
figure is what a loaded machine cannot distort) and their ratio to the first value's, then per output
the log ML of the kept optimum (on every fitting point when there are several starts) and the held-out
RMSE. The numbers in docs/gp-speed.md ("Training without a lottery") come from this script.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

from gpnft import api
from gpnft.gp.dataset import load_dataset


def _children_cpu() -> float:
    t = os.times()
    return t.children_user + t.children_system


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("data")
    ap.add_argument("--restarts", default="0,3", help="comma-separated gp.restarts values (the first is the reference)")
    ap.add_argument("--repeats", type=int, default=3, help="interleaved repeats per value (medians reported)")
    args = ap.parse_args()
    ds = load_dataset(args.data)
    values = [int(v) for v in args.restarts.split(",")]
    wall: dict[int, list[float]] = {r: [] for r in values}
    cpu: dict[int, list[float]] = {r: [] for r in values}
    last = {}
    try:
        for rep in range(args.repeats):
            for r in values:
                t, c, ch = time.perf_counter(), time.process_time(), _children_cpu()
                model = api.train(ds, restarts=r)
                wall[r].append(time.perf_counter() - t)
                cpu[r].append(time.process_time() - c + _children_cpu() - ch)
                last[r] = model
                took = f"{wall[r][-1]:.1f} s wall, {cpu[r][-1]:.1f} s CPU"
                print(f"repeat {rep + 1}/{args.repeats}, restarts {r}: {took}", flush=True)
    except KeyboardInterrupt:
        print("interrupted: nothing written")
        raise SystemExit(130) from None
    ref = values[0]
    print(f"\n{args.data}: {len(ds.X)} points, {ds.X.shape[1]} inputs, {ds.Y.shape[1]} outputs; medians of {args.repeats}")
    print("| restarts | wall s | CPU s | wall / ref | CPU / ref | held-out RMSE per output | log ML per output |")
    print("|---|---|---|---|---|---|---|")
    for r in values:
        w, c = statistics.median(wall[r]), statistics.median(cpu[r])
        h = last[r].meta["holdout"]
        rmse = " / ".join(f"{s['rmse']:.3g}" for s in h)
        lml = " / ".join(f"{max(x['log_ml_all_fit_points'] for x in s['starts']):.1f}" for s in h)
        w0, c0 = statistics.median(wall[ref]), statistics.median(cpu[ref])
        print(f"| {r} | {w:.2f} | {c:.2f} | {w / w0:.2f} | {c / c0:.2f} | {rmse} | {lml} |")


if __name__ == "__main__":
    main()
