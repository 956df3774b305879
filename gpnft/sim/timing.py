"""Controller latency: per-step compute time (estimator + law) against the control period.

The loop times ``controller.compute`` with ``time.perf_counter_ns`` (monotonic, ns), apart from
MuJoCo's step, the sensor model and the recording; this module turns those times into the
``timing`` block of ``metrics.json`` and the one-line flag for a run over its budget.
"""

from __future__ import annotations

import numpy as np

DEFAULT_BUDGET = 0.1  # p99 of the controller's time as a fraction of dt above which a run is flagged


def controller_timing(ns: np.ndarray, dt: float, budget: float = DEFAULT_BUDGET) -> dict:
    """p50, p99 and max of the per-step controller time (µs; linear-interpolated percentiles), and
    p99 / dt. ``ns``: (steps,) int nanoseconds; ``dt``: control period (s); ``budget``: fraction of dt."""
    if len(ns) == 0:
        return {"controller_us": None, "controller_p99_of_dt": None, "budget_of_dt": budget, "over_budget": False}
    us = np.asarray(ns, dtype=float) / 1e3
    p50, p99 = np.percentile(us, [50.0, 99.0], method="linear")
    of_dt = float(p99) * 1e-6 / dt
    return {
        "controller_us": {"p50": float(p50), "p99": float(p99), "max": float(us.max())},
        "controller_p99_of_dt": of_dt,
        "budget_of_dt": budget,
        "over_budget": bool(of_dt > budget),
    }


def budget_line(metrics: dict) -> str | None:
    """One line flagging a run whose controller p99 exceeded its budget (None if within it or not timed)."""
    tm = metrics.get("timing")
    if not tm or not tm.get("over_budget"):
        return None
    return (
        f"note: {metrics['scenario']} / {metrics['controller']}: controller p99 {tm['controller_us']['p99']:.1f} µs = "
        f"{100 * tm['controller_p99_of_dt']:.1f} % of dt, over the budget of {100 * tm['budget_of_dt']:g} % "
        "(simulation.controller_budget)"
    )


def timing_cells(metrics: dict) -> tuple[str, str]:
    """The p50 / p99 µs and p99 % of dt cells of a run or compare table ('-' when not timed)."""
    tm = metrics.get("timing")
    if not tm or not tm.get("controller_us"):
        return "-", "-"
    us = tm["controller_us"]
    flag = " !" if tm["over_budget"] else ""
    return f"{us['p50']:.1f} / {us['p99']:.1f}", f"{100 * tm['controller_p99_of_dt']:.1f}{flag}"
