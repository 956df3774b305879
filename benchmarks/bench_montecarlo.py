"""Speed-up of `gpnft montecarlo` from 1 to 2 worker processes, the same study measured in one go;
and the cost of one sample against one NFTTSM run.

    python benchmarks/bench_montecarlo.py [--config configs/arm.yaml] [--samples 8] [--set a.b=v ...]
    python benchmarks/bench_montecarlo.py --from runs/mc_arm        # an existing study's results.csv

The per-sample row: per sample, sample_s (collect -> train -> every controller) over the run_s of
its own NFTTSM run (the same worker, the same moment's load), median over the samples, with the
median stage times (collect_s, train_s, every run_s). ``--from`` prints only that row.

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


def per_sample_row(rows: list[dict]) -> str:
    """The median over samples of sample_s / (its nfttsm run_s), and the median seconds of each stage."""
    by_seed: dict[str, dict] = {}
    for r in rows:
        by_seed.setdefault(r["seed"], {"sample_s": r["sample_s"], "collect_s": r["collect_s"], "train_s": r["train_s"]})
        by_seed[r["seed"]][f"run_s[{r['controller']}]"] = r["run_s"]
    good = [v for v in by_seed.values() if v.get("run_s[nfttsm]") and v["sample_s"]]
    if not good:
        return "no sample with an NFTTSM run"
    ratios = [float(v["sample_s"]) / float(v["run_s[nfttsm]"]) for v in good]
    keys = [k for k in good[0] if k != "sample_s"]
    stages = ", ".join(f"{k} {statistics.median(float(v[k]) for v in good if v.get(k)):.1f}" for k in keys)
    return (
        f"one sample / one NFTTSM run: median {statistics.median(ratios):.1f}x (min {min(ratios):.1f}, max {max(ratios):.1f}) "
        f"over {len(good)} samples; median s: sample {statistics.median(float(v['sample_s']) for v in good):.1f}, {stages}"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", type=Path, default=ROOT / "configs" / "arm.yaml")
    ap.add_argument("--samples", type=int, default=8)
    ap.add_argument("--controllers", default=None, help="comma-separated (default: montecarlo.controllers)")
    ap.add_argument("--set", dest="overrides", action="append", default=[])
    ap.add_argument("--from", dest="study", type=Path, default=None, help="only the per-sample row of this study")
    args = ap.parse_args()
    if args.study is not None:
        print(per_sample_row(_read(args.study / "results.csv")))
        return
    names = args.controllers.split(",") if args.controllers else None
    walls, per_sample, numbers, sample_rows = {}, {}, {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for jobs in (1, 2):
            out = Path(tmp) / f"j{jobs}"
            t0 = time.perf_counter()
            montecarlo(args.config, args.samples, out, names, 0, jobs, overrides=args.overrides, log=lambda _m: None, quiet=True)
            walls[jobs] = time.perf_counter() - t0
            rows = _read(out / "results.csv")
            sample_rows[jobs] = per_sample_row(rows)
            per_sample[jobs] = statistics.median(float(r["sample_s"]) for r in rows)
            numbers[jobs] = sorted(tuple(v for k, v in r.items() if k not in TIMING) for r in rows)
    same = numbers[1] == numbers[2]
    print(f"{args.config.name}, {args.samples} samples, overrides {args.overrides or 'none'}")
    print(f"{'workers':>8}{'wall (s)':>12}{'s/sample':>12}{'median sample (s)':>20}")
    for jobs in (1, 2):
        print(f"{jobs:>8}{walls[jobs]:>12.1f}{walls[jobs] / args.samples:>12.2f}{per_sample[jobs]:>20.2f}")
    print(f"speed-up 1 -> 2 workers: {walls[1] / walls[2]:.2f}x; identical numbers: {same}")
    for jobs in (1, 2):
        print(f"{jobs} worker(s): {sample_rows[jobs]}")


if __name__ == "__main__":
    main()
