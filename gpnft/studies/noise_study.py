"""Noise study: tracking of GP-NFTTSM, TDE, ESO-NTSM, PID against the encoder resolution.

For each level (counts per revolution; 0 = the exact MuJoCo state, sensor model off) the base
config's sensor model is used with ``sensors.counts_per_rev`` set to it; GP-NFTTSM is trained
afresh at every level on data collected through the same sensors (Algorithm 1 with measured
labels), so it learns what that robot would measure. Writes noise.csv, noise.md, noise.json
and noise.png (with matplotlib).

    python -m gpnft.studies.noise_study arm_encoder --out runs/noise \\
        --levels 0,1048576,131072,16384,4096,1024

A model already at OUT/level_<counts>/model.npz is reused (e.g. one trained by
``gpnft collect``/``gpnft train`` on the base scenario for level 0).
"""

from __future__ import annotations

import argparse
import csv
import io
import math
import sys
import time
from pathlib import Path

from ..errors import GpnftError
from ..files import write_json, write_text
from ..plants.scenario import load_scenario
from .sweep import run_tasks

CONTROLLERS = ("gp-nfttsm", "tde-nfttsm", "eso-ntsm", "pid")


def level_overrides(counts: float) -> list[str]:
    return ["sensors.enabled=false"] if counts == 0 else ["sensors.enabled=true", f"sensors.counts_per_rev={counts!r}"]


def train_model(config: Path, overrides: list[str], out: Path, log=print) -> Path:
    """Algorithm 1 under the level's sensors, then the GP with the config's gp options."""
    from ..gp.dataset import save_dataset
    from ..gp.exact import save_gp, train_gp, train_options
    from ..sim.collect import collect

    sc = load_scenario(config, overrides)
    ds = collect(sc, sc.collect.samples, sc.collect.strategy, sc.collect.seed, log=log)
    save_dataset(ds, out.with_name("data.npz"))
    save_gp(train_gp(ds.X, ds.Y, ds.meta, seed=0, log=log, **train_options(ds)), out)
    return out


def _train_level(config: str, lv: float, model: str, base: list[str]) -> str:
    t0 = time.perf_counter()
    train_model(Path(config), [*base, *level_overrides(lv)], Path(model), log=lambda m: None)
    return f"level {lv:g}: collected and trained in {time.perf_counter() - t0:.0f} s"


def model_path(out: Path, level: float) -> Path:
    return out / f"level_{int(level)}" / "model.npz"


def study(
    config: Path,
    levels: list[float],
    out: Path,
    controllers: tuple[str, ...],
    jobs: int,
    train: bool = True,
    base: list[str] | None = None,
    log=print,
) -> list[dict]:
    """Train the missing per-level GPs (``jobs`` in parallel; with ``train`` False, skip those
    levels' GP-NFTTSM rows instead), then run every closed loop."""
    from ..controllers.registry import needs_model

    base = list(base or [])
    if any(needs_model(c) for c in controllers) and train:
        missing = [(str(config), lv, str(model_path(out, lv)), base) for lv in levels if not model_path(out, lv).exists()]
        if missing:
            log(f"collecting and training {len(missing)} GP(s) on measured data")
            from .engine import Engine, TaskFailure

            # on the study engine (local worker processes; Ctrl-C cancels them); the models are files,
            # so this part needs workers that share this file system
            with Engine(jobs=max(1, min(jobs, len(missing))), log=log) as engine:
                for _, msg in engine.map_unordered(_train_level, dict(enumerate(missing))):
                    if isinstance(msg, TaskFailure):
                        raise GpnftError(f"training a noise level failed: {msg.reason}")
                    log(msg)
    tasks, points = [], []
    for lv in levels:
        ov = [*base, *level_overrides(lv)]
        for c in controllers:
            model = model_path(out, lv) if needs_model(c) else None
            if model is not None and not model.exists():
                continue
            tasks.append((str(config), c, None if model is None else str(model), ov))
            points.append({"counts_per_rev": lv, "controller": c})
    log(f"running {len(tasks)} closed loops")
    results = run_tasks(tasks, jobs)
    rows = []
    for p, r in zip(points, results, strict=True):
        m = r["metrics"]
        row = {**p, "resolution_rad": 2 * math.pi / p["counts_per_rev"] if p["counts_per_rev"] else 0.0}
        if m is None:
            row["status"] = r["error"]
        else:
            ax = m["axes"]
            row.update(
                status=m["status"],
                IAE={k: a["IAE"] for k, a in ax.items()},
                e_T={k: a["e_ss"] for k, a in ax.items()},
                peak_u=max(a["max_abs_u"] for a in ax.values()),
                chattering={k: a["chattering"] for k, a in ax.items()},
            )
        rows.append(row)
    return rows


def noise_csv(rows: list[dict], axes: list[str]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    head = ["counts_per_rev", "resolution_rad", "controller"]
    head += [f"{q}[{a}]" for q in ("IAE", "e_T", "chattering") for a in axes] + ["peak_abs_u", "status"]
    w.writerow(head)
    for r in rows:
        base = [f"{r['counts_per_rev']:g}", f"{r['resolution_rad']:.6g}", r["controller"]]
        if "IAE" not in r:
            w.writerow([*base, *([""] * (3 * len(axes) + 1)), r["status"]])
            continue
        vals = [f"{r[q][a]:.6g}" for q in ("IAE", "e_T", "chattering") for a in axes]
        w.writerow([*base, *vals, f"{r['peak_u']:.6g}", r["status"]])
    return buf.getvalue()


def noise_markdown(rows: list[dict], axes: list[str], command: str, base: str) -> str:
    ax = " / ".join(axes)
    lines = [
        "# Noise study: tracking against the encoder resolution",
        "",
        f"Command: `{command}`",
        "",
        f"Base sensor model: {base} with sensors.counts_per_rev set per row (0 = exact state, sensors off).",
        "",
        f"| counts/rev | resolution (rad) | controller | IAE {ax} | abs e(T) {ax} (rad) | chattering {ax} "
        "| peak abs u | status |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lv = "exact" if r["counts_per_rev"] == 0 else f"{r['counts_per_rev']:g}"
        if "IAE" not in r:
            lines.append(f"| {lv} | {r['resolution_rad']:.3g} | {r['controller']} | | | | | {r['status']} |")
            continue
        iae = " / ".join(f"{r['IAE'][a]:.4g}" for a in axes)
        e = " / ".join(f"{r['e_T'][a]:.2e}" for a in axes)
        ch = " / ".join(f"{r['chattering'][a]:.3g}" for a in axes)
        lines.append(
            f"| {lv} | {r['resolution_rad']:.3g} | {r['controller']} | {iae} | {e} | {ch} | {r['peak_u']:.4g} "
            f"| {r['status'][:50]} |"
        )
    return "\n".join(lines) + "\n"


def plot_noise(rows: list[dict], axes: list[str], path: Path) -> Path | None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    from ..files import atomic_path

    ok = [r for r in rows if "IAE" in r and r["status"] == "ok"]
    nonzero = sorted({r["resolution_rad"] for r in ok if r["resolution_rad"] > 0})
    exact_x = nonzero[0] / 4 if nonzero else 1e-6  # where the exact state is drawn on the log axis
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.3))
    for c in dict.fromkeys(r["controller"] for r in rows):
        pts = sorted((r["resolution_rad"] or exact_x, r) for r in ok if r["controller"] == c)
        if not pts:
            continue
        xs = [p[0] for p in pts]
        axs[0].plot(xs, [sum(p[1]["IAE"].values()) for p in pts], "o-", label=c, ms=4)
        axs[1].plot(xs, [max(p[1]["e_T"].values()) for p in pts], "o-", label=c, ms=4)
    for a, lab in zip(axs, ("IAE (summed over joints)", "max over joints of |e(T)| (rad)"), strict=True):
        a.set_xscale("log")
        a.set_yscale("log")
        a.set_xlabel("encoder resolution 2π/counts (rad); leftmost point: exact state")
        a.set_ylabel(lab)
        a.grid(True, which="both", alpha=0.3)
    axs[1].axhline(1e-3, color="k", lw=0.8, ls="--")
    axs[0].legend(fontsize=8)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
    return path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m gpnft.studies.noise_study", description=__doc__.splitlines()[0])
    ap.add_argument("config", type=Path, help="base scenario with a sensors: section, e.g. arm_encoder")
    ap.add_argument("--out", "-o", type=Path, required=True)
    ap.add_argument("--levels", default="0,1048576,131072,16384,4096,1024", help="counts per revolution (0 = exact)")
    ap.add_argument("--controllers", default=",".join(CONTROLLERS))
    ap.add_argument("--jobs", "-j", type=int, default=2)
    ap.add_argument("--set", action="append", default=[], help="override for every run and training, e.g. gp.fit_points=0")
    ap.add_argument("--no-train", action="store_true", help="leave out GP-NFTTSM where OUT/level_<counts>/model.npz is missing")
    args = ap.parse_args(argv)
    try:
        try:
            levels = [float(v) for v in args.levels.split(",")]
        except ValueError:
            raise GpnftError(f"--levels: expected comma-separated counts per revolution, got {args.levels!r}") from None
        if any(v < 0 for v in levels):
            raise GpnftError("--levels: counts per revolution must be >= 0")
        sc = load_scenario(args.config, args.set)
        ctrls = tuple(c.strip() for c in args.controllers.split(",") if c.strip())
        rows = study(args.config, levels, args.out, ctrls, args.jobs, train=not args.no_train, base=args.set)
        axes = list(sc.axes)
        command = "python -m gpnft.studies.noise_study " + " ".join(sys.argv[1:] if argv is None else argv)
        s = sc.sensors
        base = (
            f"{args.config} (velocity {s.velocity}, velocity low-pass {s.velocity_cutoff_hz:g} Hz, acceleration "
            f"low-pass {s.acceleration_cutoff_hz:g} Hz, delay {s.delay_steps} step(s), position noise {s.position_noise})"
        )
        write_text(args.out / "noise.csv", noise_csv(rows, axes))
        write_text(args.out / "noise.md", noise_markdown(rows, axes, command, base))
        write_json(args.out / "noise.json", {"rows": rows})
        png = plot_noise(rows, axes, args.out / "noise.png")
        print(f"wrote {args.out / 'noise.csv'}, {args.out / 'noise.md'}" + (f", {png}" if png else ""))
        return 0
    except GpnftError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
