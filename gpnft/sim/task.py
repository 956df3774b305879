"""Task-space tracking of a run with a task-space reference: the frame's actual path by forward
kinematics of the run's q, its errors, and their metrics (max over t >= metrics.task_settle_time, IAE)."""

from __future__ import annotations

import numpy as np

from ..plants.kinds import task_solution
from .loop import Rollout


def task_tracking(ro: Rollout) -> dict | None:
    """{"frame", "target" (K, 3) m, "actual" (K, 3) m, "position_error" (K,) m, "orientation_error"
    (K,) rad or None}, or None if the scenario's reference is per joint. Cached in ``ro.extras["task"]``."""
    if ro.scenario.task_reference is None:
        return None
    if "task" in ro.extras:
        return ro.extras["task"]
    sol = task_solution(ro.scenario, np.arange(ro.steps) * ro.dt) if ro.steps else None
    if sol is None:
        return None
    e_p, e_o, actual = sol.actual(ro.q)
    out = {"frame": sol.frame, "target": sol.position[: ro.steps], "actual": actual}
    out.update(position_error=e_p, orientation_error=e_o)
    ro.extras["task"] = out
    labels, cols = ["position_m"], [e_p]
    if e_o is not None:
        labels.append("orientation_rad")
        cols.append(e_o)
    ro.extras.setdefault("series", {})["/task/error"] = (labels, np.stack(cols, axis=1))
    return out


def task_metrics(ro: Rollout) -> dict | None:
    """Position error max over t >= T_s (m), its IAE (m s) and final value; the same for the orientation (rad)."""
    tr = task_tracking(ro)
    if tr is None:
        return None
    ts = ro.scenario.metrics.task_settle_time
    after = ro.t >= ts
    out = {"frame": tr["frame"], "settle_time": ts}
    for name, e in (("position", tr["position_error"]), ("orientation", tr["orientation_error"])):
        if e is None:
            continue
        out[f"{name}_max"] = float(np.max(e[after])) if after.any() else None
        out[f"{name}_IAE"] = float(np.sum(e) * ro.dt)
        out[f"{name}_final"] = float(e[-1])
    return out


def format_task(m: dict) -> str:
    """One line of task-space metrics for the run's table."""
    text = (
        f"task frame '{m['frame']}': position error max {_mm(m['position_max'])} for t >= {m['settle_time']:g} s, "
        f"IAE {m['position_IAE']:.4g} m s, final {m['position_final'] * 1e3:.3g} mm"
    )
    if "orientation_max" in m:
        o = m["orientation_max"]
        text += f"; orientation error max {'n/a' if o is None else f'{o:.3g} rad'}, IAE {m['orientation_IAE']:.4g} rad s"
    return text


def _mm(v: float | None) -> str:
    return "n/a" if v is None else f"{v * 1e3:.4g} mm"
