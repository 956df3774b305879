"""Tracking metrics (docs/theory.md#metrics), control effort, chattering and GP prediction quality."""

from __future__ import annotations

import numpy as np

from ..versions import versions
from .bound import LAW_25, bound_check
from .loop import Rollout
from .task import format_task, task_metrics
from .timing import budget_line, controller_timing, timing_cells


def convergence_time(t: np.ndarray, err: np.ndarray, threshold: float) -> float | None:
    """The last time |err| exceeds threshold (s): 0 if never, None if still above at the end."""
    above = np.abs(err) > threshold
    if not above.any():
        return 0.0
    last = int(np.flatnonzero(above)[-1])
    if last == len(t) - 1:
        return None
    return float(t[last + 1])


CHATTER_WINDOW = 0.02  # s, moving-average window separating chattering from the control's trend


def chattering(u: np.ndarray, dt: float) -> float:
    """RMS of u minus its centred moving average (window CHATTER_WINDOW), over the second half.

    In the units of u (N m or N): a smooth control scores ~0, a switching one about its
    switching amplitude.
    """
    half = u[len(u) // 2 :]
    w = max(3, int(round(CHATTER_WINDOW / dt)) | 1)
    if len(half) <= w:
        return 0.0
    trend = np.convolve(half, np.ones(w) / w, mode="valid")
    r = w // 2
    return float(np.sqrt(np.mean((half[r : len(half) - r] - trend) ** 2)))


def compute_metrics(ro: Rollout) -> dict:
    """Per-axis metrics and the summary written to ``metrics.json`` (a diverged run's overflowing
    sums are inf or NaN here, null in the file)."""
    with np.errstate(all="ignore"):
        return _compute_metrics(ro)


def _compute_metrics(ro: Rollout) -> dict:
    sc = ro.scenario
    mc = sc.metrics
    t, dt = ro.t, ro.dt
    e, ev = ro.pos_error, ro.vel_error
    axes = {}
    for j, name in enumerate(ro.axes):
        a = {
            "IAE": float(np.sum(np.abs(e[:, j])) * dt),
            "ITAE": float(np.sum(t * np.abs(e[:, j])) * dt),
            "Tp": convergence_time(t, e[:, j], mc.position_threshold[j]),
            "Tv": convergence_time(t, ev[:, j], mc.velocity_threshold[j]),
            "e_ss": float(abs(e[-1, j])),
            "ev_ss": float(abs(ev[-1, j])),
            "effort_u2": float(np.sum(ro.u[:, j] ** 2) * dt),
            "max_abs_u": float(np.max(np.abs(ro.u[:, j]))),
            "chattering": chattering(ro.u[:, j], dt),
        }
        if np.all(np.isfinite(ro.mu[:, j])) and np.any(ro.mu[:, j] != 0.0):
            a.update(estimate_quality(ro.d_true[:, j], ro.mu[:, j], ro.var[:, j]))
        axes[name] = a
    out = {
        "scenario": sc.name,
        "controller": ro.controller,
        "duration": float(ro.steps * dt),
        "dt": dt,
        "status": ro.status,
        "thresholds": {"position": mc.position_threshold, "velocity": mc.velocity_threshold},
        "axes": axes,
        "e_ss_norm": float(np.linalg.norm(e[-1])),
        "ev_ss_norm": float(np.linalg.norm(ev[-1])),
        "steps": ro.steps,
        "wall_s": ro.wall_s,
        "realtime_factor": float(ro.steps * dt / ro.wall_s) if ro.wall_s > 0 else None,
        "versions": versions(),
    }
    task = task_metrics(ro)
    if task is not None:
        out["task"] = task
    if ro.controller_ns is not None:
        out["timing"] = controller_timing(ro.controller_ns, dt, sc.simulation.controller_budget)
    if ro.controller_params.get("law") == LAW_25:  # the fixed-time bound applies to law (25) only
        out["bound"] = bound_check(out, sc.controllers.nfttsm, sc.n)
    return out


def estimate_quality(truth: np.ndarray, mean: np.ndarray, var: np.ndarray) -> dict:
    """How well the controller's estimate μ of d (GP mean, or ESO state z3) matches the true d.

    d_rmse: RMSE of μ against the true d; d_rmse_ratio: that over RMS(d) (1 = no better than
    predicting zero); d_in_2sigma: fraction of steps with |μ - d| <= 2σ (None without a variance).
    """
    err = mean - truth
    rmse = float(np.sqrt(np.mean(err**2)))
    rms = float(np.sqrt(np.mean(truth**2)))
    has_var = bool(np.any(var > 0))
    std = np.sqrt(np.maximum(var, 0.0))
    return {
        "d_rmse": rmse,
        "d_rmse_ratio": rmse / rms if rms > 0 else None,
        "d_in_2sigma": float(np.mean(np.abs(err) <= 2.0 * std)) if has_var else None,
    }


def format_table(metrics: dict) -> str:
    """A plain-text per-axis table with the thresholds it used."""
    th = metrics["thresholds"]
    lines = [
        f"{metrics['scenario']} / {metrics['controller']}: {metrics['steps']} steps, "
        f"{metrics['duration']:.3f} s simulated in {metrics['wall_s']:.2f} s wall ({metrics['status']})",
        f"thresholds: position {_fmt_list(th['position'])}, velocity {_fmt_list(th['velocity'])}",
        f"{'axis':<6}{'IAE':>11}{'ITAE':>11}{'Tp (s)':>9}{'Tv (s)':>9}{'e_ss':>11}{'ev_ss':>11}{'max|u|':>10}",
    ]
    for name, a in metrics["axes"].items():
        lines.append(
            f"{name:<6}{a['IAE']:>11.4g}{a['ITAE']:>11.4g}{_fmt_t(a['Tp']):>9}{_fmt_t(a['Tv']):>9}"
            f"{a['e_ss']:>11.3g}{a['ev_ss']:>11.3g}{a['max_abs_u']:>10.4g}"
        )
        if "d_rmse" in a:
            band = "" if a["d_in_2sigma"] is None else f", {100 * a['d_in_2sigma']:.1f}% of steps inside +/-2 sigma"
            lines.append(f"{'':<6}estimate of d: RMSE {a['d_rmse']:.4g} ({_fmt_ratio(a['d_rmse_ratio'])} of RMS d){band}")
    lines.append(f"|e(T)| = {metrics['e_ss_norm']:.4g}, |e'(T)| = {metrics['ev_ss_norm']:.4g}")
    if "task" in metrics:
        lines.append(format_task(metrics["task"]))
    b = metrics.get("bound")
    if b:
        said = {True: "max Tp within it", False: "max Tp NOT within it", None: "undetermined (run shorter than T_max)"}
        lines.append(f"fixed-time bound T_max = {b['T_max']:.4g} s (θ = {b['theta']:g}, ψ = {b['psi']:g}): {said[b['within']]}")
    tm = metrics.get("timing")
    if tm and tm["controller_us"]:
        us = tm["controller_us"]
        lines.append(
            f"controller (estimator + law) per step: p50 {us['p50']:.1f} µs, p99 {us['p99']:.1f} µs, max {us['max']:.1f} µs; "
            f"p99 = {100 * tm['controller_p99_of_dt']:.2f} % of dt"
        )
    note = budget_line(metrics)
    if note:
        lines.append(note)
    return "\n".join(lines)


def _fmt_t(v: float | None) -> str:
    return "never" if v is None else f"{v:.3f}"


def _fmt_ratio(v: float | None) -> str:
    return "n/a" if v is None else f"{v:.3f}"


def _fmt_list(v: list[float]) -> str:
    return ", ".join(f"{x:g}" for x in v)


METRIC_COLUMNS = ("IAE", "ITAE", "Tp", "Tv", "e_ss", "ev_ss", "effort_u2", "max_abs_u", "chattering")


def markdown_table(all_metrics: list[dict]) -> str:
    """One Markdown table, a row per controller and axis."""
    head = (
        "| controller | axis | IAE | ITAE | Tp (s) | Tv (s) | e_ss | ev_ss | ∫u² dt | max abs u | chattering "
        "| controller µs p50 / p99 | p99 % of dt |"
    )
    lines = [head, "|" + "---|" * 13]
    for m in all_metrics:
        cells = timing_cells(m)
        for i, (axis, a) in enumerate(m["axes"].items()):
            us, of_dt = cells if i == 0 else ("", "")
            lines.append(
                f"| {m['controller']} | {axis} | {a['IAE']:.4g} | {a['ITAE']:.4g} | {_fmt_t(a['Tp'])} | "
                f"{_fmt_t(a['Tv'])} | {a['e_ss']:.3g} | {a['ev_ss']:.3g} | {a['effort_u2']:.4g} | "
                f"{a['max_abs_u']:.4g} | {a['chattering']:.4g} | {us} | {of_dt} |"
            )
    th = all_metrics[0]["thresholds"] if all_metrics else {"position": [], "velocity": []}
    lines.append("")
    lines.append(
        f"Tp / Tv: last time |δ1| > {_fmt_list(th['position'])} / |δ2| > {_fmt_list(th['velocity'])}; "
        "e_ss, ev_ss: |δ1|, |δ2| at the end; chattering: RMS of u minus its 20 ms moving average over the second half; "
        "controller µs: per-step time of the estimator + law (! = p99 over simulation.controller_budget of dt)."
    )
    tasks = [m for m in all_metrics if "task" in m]
    if tasks:
        ts = tasks[0]["task"]
        lines += [
            "",
            f"Task space (frame '{ts['frame']}', forward kinematics of each run's q; maxima over t >= {ts['settle_time']:g} s):",
            "",
            "| controller | position error max (mm) | position IAE (m s) | orientation error max (rad) "
            "| orientation IAE (rad s) |",
            "|---|---|---|---|---|",
        ]
        for m in tasks:
            t = m["task"]
            pmax = "n/a" if t["position_max"] is None else f"{t['position_max'] * 1e3:.4g}"
            omax = t.get("orientation_max")
            lines.append(
                f"| {m['controller']} | {pmax} | {t['position_IAE']:.4g} | {'n/a' if omax is None else f'{omax:.3g}'} | "
                f"{t.get('orientation_IAE', float('nan')):.4g} |"
            )
    return "\n".join(lines)
