"""Build controllers by name and run them, writing metrics.json and a recording."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from ..config import Scenario
from ..controllers import Controller
from ..controllers.registry import build
from ..gp.models import make_gp_model
from ..plants.base import Plant
from .loop import Rollout, simulate
from .metrics import compute_metrics

if TYPE_CHECKING:
    from ..gp.exact import GPModel


def make_controller(name: str, scenario: Scenario, model_path: str | Path | GPModel | None = None) -> Controller:
    """The controller ``name`` (gpnft/controllers/registry.py) with the scenario's parameters; a
    controller with a GP estimator needs a model: a file path or a loaded model (or ``gp.online``)."""
    return build(name, scenario, model_path, make_gp=make_gp_model)


@dataclass
class RunResult:
    rollout: Rollout
    metrics: dict


def run_controller(
    scenario: Scenario,
    controller: Controller,
    plant: Plant | None = None,
    duration: float | None = None,
    progress: Callable[[int], None] | None = None,
    on_chunk: Callable[[Rollout, int], bool | None] | None = None,
) -> RunResult:
    ro = simulate(scenario, controller, plant=plant, duration=duration, progress=progress, on_chunk=on_chunk)
    est = controller.estimator
    if est is not None:
        info = est.info()
        if info is not None:
            ro.extras["gp"] = info
        series = est.series(ro.steps)
        if series:
            ro.extras.setdefault("series", {}).update(series)
    return RunResult(ro, compute_metrics(ro))
