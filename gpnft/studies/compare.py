"""Run several controllers on one scenario and tabulate them side by side."""

from __future__ import annotations

import contextlib
import csv
import io
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from ..config import Scenario
from ..errors import GpnftError
from ..files import write_json, write_text
from ..plants.base import Plant
from ..sim.bound import verdict
from ..sim.metrics import METRIC_COLUMNS, markdown_table
from ..sim.runner import RunResult, make_controller, run_controller

if TYPE_CHECKING:
    from ..recording import LiveTarget


def default_controllers(sc: Scenario, has_model: bool) -> tuple[list[str], list[str]]:
    """Controllers that apply to the scenario, and notes on those skipped."""
    from ..controllers import registry

    names, skipped = [], []
    for spec in registry.CONTROLLERS.values():
        if not spec.compare_default:
            continue
        if registry.needs_gp(spec) and not has_model and not sc.gp.online:  # online: a cold start needs none
            skipped.append(f"{spec.name} skipped: it needs a trained model (--model MODEL.npz)")
            continue
        missing = registry.missing_section(spec, sc)
        if missing is not None:
            skipped.append(f"{spec.name} skipped: controllers.{missing} is not in {sc.source}")
            continue
        names.append(spec.name)
    return names, skipped


def table_csv(all_metrics: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["controller", "axis", *METRIC_COLUMNS, "status", *TIMING_COLUMNS])
    for m in all_metrics:
        tm = m.get("timing") or {}
        us = tm.get("controller_us") or {}
        timing = [f"{v:.6g}" if v is not None else "" for v in (us.get("p50"), us.get("p99"), tm.get("controller_p99_of_dt"))]
        for axis, a in m["axes"].items():
            cells = ("" if a[c] is None else f"{a[c]:.6g}" for c in METRIC_COLUMNS)
            w.writerow([m["controller"], axis, *cells, m["status"], *timing])
    return buf.getvalue()


TIMING_COLUMNS = ("controller_us_p50", "controller_us_p99", "controller_p99_of_dt")  # per run, on each axis row


def bound_note(all_metrics: list[dict]) -> str:
    """A line on whether each law (25) run's Tp stayed below the fixed-time bound T_max."""
    runs = [m for m in all_metrics if m.get("bound")]
    if not runs:
        return ""
    b = runs[0]["bound"]
    verdicts = ", ".join(f"{m['controller']} {verdict(m['bound']['within'])}" for m in runs)
    return (
        f"\nFixed-time bound of (25) (docs/theory.md#bound, θ = {b['theta']:g}, ψ = {b['psi']:g}): T1 = {b['T1']:.4g} s, "
        f"T2 = {b['T2']:.4g} s, T_max = {b['T_max']:.4g} s. Tp <= T_max on every axis: {verdicts}.\n"
    )


def compare(
    sc: Scenario,
    controllers: list[str],
    out: Path,
    model_path: str | Path | None = None,
    record: bool = True,
    progress_factory: Callable[[int, str], Callable[[int], None]] | None = None,
    live: LiveTarget | None = None,
) -> list[RunResult]:
    """Run each controller, write <out>/<c>/metrics.json, table.md, table.csv and compare.rrd.

    With ``live``, the runs are streamed to a Rerun viewer while they simulate and compare.rrd is
    written from the same stream.
    """
    if not controllers:
        raise GpnftError("no controller to compare")
    built = [make_controller(name, sc, model_path) for name in controllers]  # fail before running any
    plant = Plant(sc)
    steps = sc.steps
    results = []
    stream = live.open(out / "compare.rrd" if record else None, sc, plant.model, built) if live else None
    with stream or contextlib.nullcontext():
        _run_all(sc, built, plant, out, steps, progress_factory, stream, results)
        metrics = [r.metrics for r in results]
        md = f"# {sc.name}: {', '.join(controllers)}\n\n{markdown_table(metrics)}\n{bound_note(metrics)}"
        write_text(out / "table.md", md)
        write_text(out / "table.csv", table_csv(metrics))
        gp_info = next((r.rollout.extras["gp"] for r in results if "gp" in r.rollout.extras), None)
        if stream is not None:
            stream.finish([r.rollout for r in results], md, gp_info)
        elif record:
            from ..recording import write_recording

            write_recording(out / "compare.rrd", [r.rollout for r in results], plant.model, md, gp_info)
    return results


def _run_all(sc, built, plant, out, steps, progress_factory, stream, results) -> None:
    for i, ctrl in enumerate(built):
        bar = progress_factory(steps, f"{sc.name}/{ctrl.name}") if progress_factory else None
        try:
            res = run_controller(sc, ctrl, plant=plant, progress=bar, on_chunk=stream.on_chunk(i) if stream else None)
        finally:
            if bar is not None and hasattr(bar, "close"):
                bar.close()
        write_json(out / ctrl.name / "metrics.json", res.metrics)
        results.append(res)
