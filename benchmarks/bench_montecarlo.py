"""Speed-up of `gpnft montecarlo` from 1 to 2 worker processes, the same study measured in one go.

    python benchmarks/bench_montecarlo.py [--config configs/arm.yaml] [--samples 8] [--set a.b=v ...]

Runs the study with -j 1 (in this process) and then -j 2 (a local Dask cluster of two
processes, its start and shutdown included), checks that both give the same numbers, and
prints the wall time of each, the median cost of one sample and the ratio.
"""

from __future__ import annotations

import argparse
import csv
import statistics
import tempfile
import time
from pathlib import Path

from gpnft.studies.montecarlo import montecarlo

ROOT = Path(__file__).resolve().parent.parent
TIMING = ("run_s", "collect_s", "train_s", "sample_s")


def _read(path: Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", type=Path, default=ROOT / "configs" / "arm.yaml")
    ap.add_argument("--samples", type=int, default=8)
    ap.add_argument("--controllers", default=None, help="comma-separated (default: montecarlo.controllers)")
    ap.add_argument("--set", dest="overrides", action="append", default=[])
    args = ap.parse_args()
    names = args.controllers.split(",") if args.controllers else None
    walls, per_sample, numbers = {}, {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for jobs in (1, 2):
            out = Path(tmp) / f"j{jobs}"
            t0 = time.perf_counter()
            montecarlo(args.config, args.samples, out, names, 0, jobs, overrides=args.overrides, log=lambda _m: None, quiet=True)
            walls[jobs] = time.perf_counter() - t0
            rows = _read(out / "results.csv")
            per_sample[jobs] = statistics.median(float(r["sample_s"]) for r in rows)
            numbers[jobs] = sorted(tuple(v for k, v in r.items() if k not in TIMING) for r in rows)
    same = numbers[1] == numbers[2]
    print(f"{args.config.name}, {args.samples} samples, overrides {args.overrides or 'none'}")
    print(f"{'workers':>8}{'wall (s)':>12}{'s/sample':>12}{'median sample (s)':>20}")
    for jobs in (1, 2):
        print(f"{jobs:>8}{walls[jobs]:>12.1f}{walls[jobs] / args.samples:>12.2f}{per_sample[jobs]:>20.2f}")
    print(f"speed-up 1 -> 2 workers: {walls[1] / walls[2]:.2f}x; identical numbers: {same}")


if __name__ == "__main__":
    main()
