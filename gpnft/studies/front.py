"""Effort-matched fronts: each controller's tracking error against its control effort.

One documented knob per controller is multiplied by each scale s (every listed field by the
same s, from the scenario's own value). The knobs are the law's (gpnft/controllers/registry.py):

- law (25) (nfttsm, gp-nfttsm, tde-nfttsm, gp-eso-nfttsm, ...): ``alpha+beta`` (α = β ratio kept);
- law (41) (eso-ntsm, gp-ntsm, gp-eso-ntsm, ...): ``K`` = K1 and K2 (default) or ``sigma`` (σ of its surface);
- anftsm (42): ``k``;
- pid: ``gain`` = kp, ki and kd together.

Every (controller, s) is one run through :func:`gpnft.studies.sweep.run_tasks` (parallel). The front
plots IAE summed over the axes against the peak |u| (max over axes and time) and against
∫u² dt (summed over axes).
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np

from ..config import Scenario
from ..errors import GpnftError
from ..sim.bound import verdict


def controller_knobs(sc: Scenario | None, controller: str) -> dict[str, tuple[str, ...]]:
    """knob -> "section.field" paths of a controller (its law's, from the registry)."""
    from ..controllers import registry

    knobs = registry.knobs(registry.lookup(controller, sc))
    if not knobs:
        raise GpnftError(f"front: controller '{controller}' declares no gain knob")
    return knobs


def knob_overrides(sc: Scenario, controller: str, knob: str | None, scale: float) -> list[str]:
    """``controllers.<field>=<value * scale>`` for each field of the controller's knob."""
    knobs = controller_knobs(sc, controller)
    name = knob or next(iter(knobs))
    if name not in knobs:
        raise GpnftError(f"front: controller '{controller}' has no knob '{name}' (allowed: {', '.join(knobs)})")
    out = []
    for path in knobs[name]:
        section, fld = path.split(".")
        cfg = getattr(sc.controllers, section)
        if cfg is None:
            raise GpnftError(f"{sc.source}: controllers.{section} is not configured")
        value = getattr(cfg, fld)
        scaled = [v * scale for v in value] if isinstance(value, list) else value * scale
        out.append(f"controllers.{path}={scaled!r}")
    return out


def parse_knobs(specs: list[str], sc: Scenario | None = None) -> dict[str, str]:
    """``eso-ntsm=sigma`` -> {"eso-ntsm": "sigma"}."""
    from ..controllers import registry

    out = {}
    for spec in specs:
        if "=" not in spec:
            raise GpnftError(f"--knob: expected controller=knob, got {spec!r}")
        c, k = (p.strip() for p in spec.split("=", 1))
        known = {n: registry.knobs(registry.lookup(n, sc)) for n in registry.names(sc)}
        if c not in known or k not in known[c]:
            allowed = "; ".join(f"{n}={'|'.join(v)}" for n, v in known.items() if v)
            raise GpnftError(f"--knob: unknown {spec!r} (allowed: {allowed})")
        out[c] = k
    return out


def parse_scales(text: str) -> list[float]:
    try:
        scales = [float(s) for s in text.split(",") if s.strip()]
    except ValueError:
        raise GpnftError(f"--scales: expected comma-separated positive numbers, got {text!r}") from None
    if not scales or any(not (s > 0 and math.isfinite(s)) for s in scales):
        raise GpnftError(f"--scales: expected comma-separated positive numbers, got {text!r}")
    return sorted(set(scales))


def front_tasks(
    config: Path, sc: Scenario, controllers: list[str], scales: list[float], knobs: dict[str, str], model, base: list[str]
) -> tuple[list[tuple], list[dict]]:
    """The (config, controller, model, overrides) tasks of the grid and a description of each."""
    from ..controllers import registry

    tasks, points = [], []
    for c in controllers:
        knob = knobs.get(c) or next(iter(controller_knobs(sc, c)))
        gp = registry.needs_model(c, sc)
        for s in scales:
            ov = knob_overrides(sc, c, knob, s)
            mdl = str(model) if (gp and model) else None
            tasks.append((str(config), c, mdl, [*base, *ov]))
            points.append({"controller": c, "knob": knob, "scale": s, "overrides": ov})
    return tasks, points


PER_AXIS = ("IAE", "max_abs_u", "effort_u2", "e_ss", "Tp", "chattering")


def summarise(points: list[dict], results: list[dict], max_chatter: float | None = None) -> list[dict]:
    """One row per run: the point, IAE (sum over axes), peak |u|, ∫u² dt (sum), |e(T)|, the largest
    high-frequency torque RMS over the axes (``chatter``: u minus its 20 ms moving average, second
    half of the run, gpnft/sim/metrics.py), status.

    With ``max_chatter`` (N m or N), a run whose ``chatter`` exceeds it is ``disqualified``: it stays in
    the tables but not on the fronts, so a low IAE bought with chattering torque does not count.
    """
    rows = []
    for p, r in zip(points, results, strict=True):
        m = r["metrics"]
        row = {**p, "status": r["error"] if m is None else m["status"]}
        if m is not None:
            ax = m["axes"].values()
            row.update(
                IAE=sum(a["IAE"] for a in ax),
                peak_u=max(a["max_abs_u"] for a in ax),
                u2=sum(a["effort_u2"] for a in ax),
                e_T=m["e_ss_norm"],
                e_T_max_axis=max(a["e_ss"] for a in ax),
                chatter=max(a["chattering"] for a in ax),
                disqualified=max_chatter is not None and max(a["chattering"] for a in ax) > max_chatter,
                per_axis={k: {c: a[c] for c in PER_AXIS} for k, a in m["axes"].items()},
                bound=m.get("bound"),
            )
        rows.append(row)
    return rows


def _ok(r: dict) -> bool:
    return r["status"] == "ok" and "IAE" in r and not r.get("disqualified", False)


def front_csv(rows: list[dict], axes: list[str]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    per = [f"{c}[{a}]" for a in axes for c in PER_AXIS]
    head = ["controller", "knob", "scale", "IAE_sum", "peak_abs_u", "u2_sum", "e_T_norm", *per, "Tp_le_T_max"]
    w.writerow([*head, "chatter_max", "disqualified", "status"])
    for r in rows:
        if "IAE" not in r:
            w.writerow([r["controller"], r["knob"], f"{r['scale']:g}", *([""] * (4 + len(per) + 3)), r["status"]])
            continue
        cells = ["" if r["per_axis"][a][c] is None else f"{r['per_axis'][a][c]:.6g}" for a in axes for c in PER_AXIS]
        b = "" if r["bound"] is None else verdict(r["bound"]["within"])
        w.writerow(
            [r["controller"], r["knob"], f"{r['scale']:g}", f"{r['IAE']:.6g}", f"{r['peak_u']:.6g}", f"{r['u2']:.6g}"]
            + [f"{r['e_T']:.6g}", *cells, b, f"{r['chatter']:.6g}", "yes" if r["disqualified"] else "", r["status"]]
        )
    return buf.getvalue()


def front_points(rows: list[dict], controller: str, key: str) -> list[tuple[float, float]]:
    """A controller's non-dominated (effort, IAE) points, by increasing effort: a point with more
    effort and no less error than another is dropped, so the front is monotone."""
    pts = sorted((r[key], r["IAE"]) for r in rows if r["controller"] == controller and _ok(r))
    front, best = [], math.inf
    for x, y in pts:
        if y < best:
            front.append((x, y))
            best = y
    return front


def iae_at(rows: list[dict], controller: str, key: str, level: float) -> float | None:
    """IAE of a controller's front at effort ``level`` (log-log interpolation along its
    non-dominated points), None outside its span."""
    front = front_points(rows, controller, key)
    if not front or not front[0][0] <= level <= front[-1][0]:
        return None
    lx = np.log([p[0] for p in front])
    ly = np.log([p[1] for p in front])
    return float(np.exp(np.interp(math.log(level), lx, ly)))


def equal_effort_table(rows: list[dict], key: str, levels: list[float]) -> str:
    """Markdown: IAE of every controller at the given effort levels, and which is lowest."""
    ctrls = list(dict.fromkeys(r["controller"] for r in rows))
    label = "peak abs u" if key == "peak_u" else "∫u² dt"
    lines = [f"| {label} | " + " | ".join(ctrls) + " | lowest IAE |", "|" + "---|" * (len(ctrls) + 2)]
    for lv in levels:
        vals = {c: iae_at(rows, c, key, lv) for c in ctrls}
        have = {c: v for c, v in vals.items() if v is not None}
        best = min(have, key=have.get) if len(have) >= 2 else "-"
        cells = " | ".join("-" if v is None else f"{v:.4g}" for v in vals.values())
        lines.append(f"| {lv:.4g} | {cells} | {best} |")
    return "\n".join(lines)


def effort_levels(rows: list[dict], key: str, count: int = 6) -> list[float]:
    """Log-spaced effort levels over the span that at least two controllers' non-dominated fronts
    cover at each end."""
    spans = []
    for c in dict.fromkeys(r["controller"] for r in rows):
        xs = [x for x, _ in front_points(rows, c, key)]
        if xs:
            spans.append((min(xs), max(xs)))
    if len(spans) < 2:
        return sorted({x for s in spans for x in s})
    lo = sorted(s[0] for s in spans)[1]  # from where a second controller's front starts
    hi = sorted(s[1] for s in spans)[-2]  # to where the second-widest one ends
    if hi <= lo:
        return [lo]
    return [float(v) for v in np.geomspace(lo, hi, count)]


def front_markdown(sc: Scenario, rows: list[dict], command: str) -> str:
    knobs = ", ".join(f"{c}: {k}" for c, k in dict.fromkeys((r["controller"], r["knob"]) for r in rows))
    lines = [
        f"# Effort-matched front: {sc.name}",
        "",
        f"Command: `{command}`",
        "",
        f"Knob scaled per controller: {knobs} (gpnft/studies/front.py). IAE summed over the axes; peak abs u the",
        "largest |u| on any axis; ∫u² dt summed over the axes; |e(T)| the norm of the final position error.",
        "",
        "Chattering: the largest RMS over the axes of u minus its 20 ms moving average (second half of the run);",
        "a disqualified point (chattering above --max-chatter) is listed but left out of the fronts.",
        "",
        "| controller | knob | scale | IAE | peak abs u | ∫u² dt | abs e(T) | chattering | Tp <= T_max | status |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if "IAE" not in r:
            lines.append(f"| {r['controller']} | {r['knob']} | {r['scale']:g} | | | | | | | {r['status']} |")
            continue
        b = "" if r["bound"] is None else verdict(r["bound"]["within"])
        st = "disqualified (chattering)" if r["disqualified"] else r["status"][:60]
        lines.append(
            f"| {r['controller']} | {r['knob']} | {r['scale']:g} | {r['IAE']:.4g} | {r['peak_u']:.4g} | "
            f"{r['u2']:.4g} | {r['e_T']:.3g} | {r['chatter']:.3g} | {b} | {st} |"
        )
    for key in ("peak_u", "u2"):
        lv = effort_levels(rows, key)
        if lv:
            what = "peak torque/force" if key == "peak_u" else "control energy ∫u² dt"
            lines += ["", f"## IAE at equal {what} (log-log interpolation along each front)", ""]
            lines.append(equal_effort_table(rows, key, lv))
    lines += [
        "",
        "'-': that effort level lies outside the controller's front at the scales tried (widen --scales);",
        "'lowest IAE' compares only the controllers with a value on that row (at least two).",
    ]
    return "\n".join(lines) + "\n"


def plot_front(rows: list[dict], title: str, path: Path) -> Path | None:
    """front.png: IAE against peak |u| and against ∫u² dt, one curve per controller (needs matplotlib)."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    from ..files import atomic_path

    fig, axs = plt.subplots(1, 2, figsize=(11, 4.3))
    for key, ax, label in ((("peak_u", axs[0], "peak |u| (N m or N)")), ("u2", axs[1], "∫u² dt (summed over axes)")):
        for c in dict.fromkeys(r["controller"] for r in rows):
            pts = sorted((r[key], r["IAE"], r["scale"]) for r in rows if r["controller"] == c and _ok(r))
            if not pts:
                continue
            xs, ys, ss = zip(*pts, strict=True)
            (line,) = ax.plot(xs, ys, "o-", label=c, ms=4)
            for x, y, s in pts:
                if s == 1.0:
                    ax.plot([x], [y], "s", color=line.get_color(), ms=8, mfc="none")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(label)
        ax.set_ylabel("IAE (summed over axes)")
        ax.grid(True, which="both", alpha=0.3)
    axs[0].legend(fontsize=8)
    fig.suptitle(f"{title} (square: the config's own gains)")
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)
    return path
