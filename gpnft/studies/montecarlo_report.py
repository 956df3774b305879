"""The summary of a Monte Carlo study: DIR/summary.md and a picture of IAE and Tp per controller.

Quantiles are empirical order statistics (``numpy.quantile(..., method="inverted_cdf")``) over
the samples whose run finished (status ok); a Tp that never settled counts as infinite, shown as
"never". A run succeeds on an axis when its status is ok, Tp <= ``montecarlo.tp_max`` (any
finite Tp when unset) and |e(T)| <= ``montecarlo.e_max`` (when set); a sample succeeds for a
controller when every axis does. Rates carry a 95 % Wilson score interval.
"""

from __future__ import annotations

import math
import shlex
from pathlib import Path

import numpy as np

from .montecarlo_plan import Study

QUANTITIES = (("IAE", "IAE"), ("Tp", "Tp (s)"), ("e_ss", "abs e(T)"), ("max_abs_u", "peak abs u"))


def _quantiles(values: list[float]) -> tuple[float, float, float] | None:
    if not values:
        return None
    q = np.quantile(np.asarray(values, dtype=float), [0.5, 0.05, 0.95], method="inverted_cdf")
    return float(q[0]), float(q[1]), float(q[2])


def _fmt(v: float, metric: str) -> str:
    if math.isinf(v):
        return "never"
    return f"{v:.3f}" if metric == "Tp" else f"{v:.3g}"


def wilson(k: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson score interval of a rate k / n."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    den = 1 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return max(0.0, mid - half), min(1.0, mid + half)


def axis_success(row: dict, tp_max: float | None, e_max: float | None) -> bool:
    if row["status"] != "ok" or row["Tp"] is None:
        return False
    if tp_max is not None and row["Tp"] > tp_max:
        return False
    return not (e_max is not None and row["e_ss"] > e_max)


def _by(rows: list[dict], controller: str, axis: str | None = None) -> list[dict]:
    return [r for r in rows if r["controller"] == controller and (axis is None or r["axis"] == axis)]


def success_by_sample(study: Study, rows: list[dict], controller: str) -> dict[int, bool]:
    mc = study.scenario.montecarlo
    axes = study.scenario.axes
    e_max = mc.e_max or [None] * len(axes)
    ok: dict[int, bool] = {}
    for r in _by(rows, controller):
        j = axes.index(r["axis"])
        ok[r["seed"]] = ok.get(r["seed"], True) and axis_success(r, mc.tp_max, e_max[j])
    return ok


def _rate(k: int, n: int) -> str:
    lo, hi = wilson(k, n)
    return f"{k}/{n} = {100 * k / n:.0f} % ({100 * lo:.0f}-{100 * hi:.0f} %)" if n else "0/0"


def _badness(rows: list[dict]) -> float:
    if any(r["status"] != "ok" for r in rows):
        return math.inf
    return sum(r["IAE"] for r in rows)


def summary_markdown(study: Study, rows: list[dict], note: str, picture: str) -> str:
    """The Markdown of DIR/summary.md; ``note`` says where and how fast this invocation ran."""
    sc = study.scenario
    mc = sc.montecarlo
    seeds = sorted({r["seed"] for r in rows})
    n = len(seeds)
    th = []
    th.append(f"Tp <= {mc.tp_max:g} s" if mc.tp_max is not None else "Tp finite (settled within the run)")
    if mc.e_max is not None:
        th.append("abs e(T) <= " + ", ".join(f"{v:g}" for v in mc.e_max))
    lines = [
        f"# Monte Carlo: {sc.name}, {n} samples",
        "",
        f"`{study.config}`"
        + (f" with `{' '.join('--set ' + shlex.quote(o) for o in study.overrides)}`" if study.overrides else "")
        + f"; seeds {seeds[0]}-{seeds[-1]}; controllers {', '.join(study.controllers)}."
        if seeds
        else "no samples",
        "",
        "Drawn per sample (gpnft/config/distributions.py):",
        "",
        "| field | distribution |",
        "|---|---|",
        *(f"| {k} | `{v}` |" for k, v in _flat_draws(study).items()),
        "",
        f"Success on an axis: status ok, {' and '.join(th)} (per axis); a sample succeeds when every axis does.",
        "",
        "## Success rate per controller (all axes), with a 95 % Wilson interval",
        "",
        "| controller | samples succeeding | runs ok | diverged | failed |",
        "|---|---|---|---|---|",
    ]
    for c in study.controllers:
        ok = success_by_sample(study, rows, c)
        st = {s: "ok" for s in seeds}
        for r in _by(rows, c):
            if r["status"] != "ok":
                st[r["seed"]] = r["status"]
        counts = {k: sum(1 for v in st.values() if v == k) for k in ("ok", "diverged", "failed")}
        lines.append(f"| {c} | {_rate(sum(ok.values()), n)} | {counts['ok']} | {counts['diverged']} | {counts['failed']} |")
    lines += [
        "",
        "## Per controller and axis: median (5th, 95th percentile) over the runs that finished",
        "",
        "| controller | axis | runs ok | " + " | ".join(label for _, label in QUANTITIES) + " | success |",
        "|---|---|---|" + "---|" * (len(QUANTITIES) + 1),
    ]
    e_max = mc.e_max or [None] * sc.n
    for c in study.controllers:
        for j, axis in enumerate(sc.axes):
            rs = _by(rows, c, axis)
            fin = [r for r in rs if r["status"] == "ok"]
            cells = []
            for key, _ in QUANTITIES:
                q = _quantiles([math.inf if r[key] is None else r[key] for r in fin])
                cells.append("-" if q is None else f"{_fmt(q[0], key)} ({_fmt(q[1], key)}, {_fmt(q[2], key)})")
            k = sum(axis_success(r, mc.tp_max, e_max[j]) for r in rs)
            lines.append(f"| {c} | {axis} | {len(fin)}/{len(rs)} | " + " | ".join(cells) + f" | {_rate(k, len(rs))} |")
    per = sorted({r["seed"]: r["sample_s"] for r in rows if r["sample_s"] is not None}.values())
    lines += ["", "## Cost", ""]
    if per:
        lines.append(
            f"Wall time per sample (one worker, collect + train + every run): median {np.median(per):.1f} s, "
            f"min {per[0]:.1f} s, max {per[-1]:.1f} s."
        )
        coll = [r["collect_s"] for r in rows if r["collect_s"] is not None]
        train = [r["train_s"] for r in rows if r["train_s"] is not None]
        if coll and train:
            lines.append(f"Of that, median collect {np.median(coll):.1f} s and train {np.median(train):.1f} s.")
    lines.append(note)
    lines += ["", "## Picture", "", picture, "", "## Worst samples", ""]
    lines += _worst(study, rows)
    return "\n".join(lines) + "\n"


def _flat_draws(study: Study) -> dict:
    from ..config.distributions import flatten

    return flatten(study.scenario.montecarlo.draw)


def _worst(study: Study, rows: list[dict]) -> list[str]:
    k = study.scenario.montecarlo.worst
    out = [
        f"Per controller, the {k} worst samples: those that missed the targets first (runs that did not finish "
        "before them), then by IAE summed over axes; and the commands that redo the worst one.",
        "",
    ]
    for c in study.controllers:
        per_seed: dict[int, list[dict]] = {}
        for r in _by(rows, c):
            per_seed.setdefault(r["seed"], []).append(r)
        ok = success_by_sample(study, rows, c)
        ranked = sorted(per_seed.items(), key=lambda kv: (ok[kv[0]], -_badness(kv[1]), kv[0]))[:k]
        out += [f"### {c}", "", "| seed | status | IAE per axis | Tp per axis (s) | reason |", "|---|---|---|---|---|"]
        for seed, rs in ranked:
            iae = ", ".join("-" if r["IAE"] is None else f"{r['IAE']:.3g}" for r in rs)
            tp = ", ".join("never" if r["Tp"] is None else f"{r['Tp']:.3f}" for r in rs)
            reason = next((r["reason"] for r in rs if r["reason"]), "")
            out.append(f"| {seed} | {rs[0]['status']} | {iae} | {tp} | {reason.replace('|', '/')} |")
        if ranked:
            seed, rs = ranked[0]
            draws = [f"{t}={rs[0]['set:' + t]}" for t in study.targets if rs[0].get("set:" + t)]
            out += ["", f"Rerun seed {seed}:", "", "```sh", *study.rerun_commands(seed, draws, c), "```"]
        out.append("")
    return out


def write_picture(study: Study, rows: list[dict], path: Path) -> str:
    """Box plots of IAE and Tp per controller, one column per axis; returns the Markdown for it."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return "No picture: matplotlib is not installed (`pip install gpnft[plots]`)."
    from ..files import atomic_path

    sc = study.scenario
    names = study.controllers
    cols = min(sc.n, 4)
    per_metric = -(-sc.n // cols)
    width = max(3.2, 1.6 + 0.8 * len(names))
    fig, axs = plt.subplots(2 * per_metric, cols, figsize=(width * cols, 3.0 * 2 * per_metric), squeeze=False)
    for ax in axs.flat:
        ax.set_visible(False)
    for i, (key, label) in enumerate((("IAE", "IAE"), ("Tp", "Tp (s)"))):
        for j, axis in enumerate(sc.axes):
            ax = axs[i * per_metric + j // cols][j % cols]
            ax.set_visible(True)
            data, notes = [], []
            for c in names:
                rs = _by(rows, c, axis)
                vals = [r[key] for r in rs if r["status"] == "ok" and r[key] is not None]
                data.append(vals if vals else [np.nan])
                missing = len(rs) - len(vals)
                notes.append(f"{missing} not\nsettled" if missing and key == "Tp" else (f"{missing} not\nok" if missing else ""))
            ax.boxplot(data, whis=(5, 95), showfliers=True, flierprops={"markersize": 3})
            ax.set_xticks(range(1, len(names) + 1), names, rotation=30, ha="right", fontsize=8)
            if key == "IAE" and all(v > 0 for d in data for v in d if not np.isnan(v)):
                ax.set_yscale("log")
            if key == "Tp":
                ax.set_ylim(bottom=0.0)
                if sc.montecarlo.tp_max is not None:
                    ax.axhline(sc.montecarlo.tp_max, color="tab:red", lw=0.8, ls="--")
            for x, note in enumerate(notes, start=1):
                if note:
                    ax.annotate(note, (x, 1.0), xycoords=("data", "axes fraction"), ha="center", va="top", fontsize=7)
            ax.set_title(f"{label}, {axis}", fontsize=9)
            ax.grid(True, axis="y", alpha=0.3)
    n = len({r["seed"] for r in rows})
    fig.suptitle(f"{sc.name}: {n} samples (boxes: quartiles, whiskers: 5-95 %)", fontsize=10)
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
    return f"![IAE and Tp per controller]({path.name})"


def write_summary(study: Study, rows: list[dict], note: str = "") -> Path:
    from ..files import write_text

    picture = write_picture(study, rows, study.out / "summary.png")
    return write_text(study.out / "summary.md", summary_markdown(study, rows, note, picture))
