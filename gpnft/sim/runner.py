"""Build controllers by name and run them, writing metrics.json and a recording."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from ..config import Scenario
from ..controllers import CONTROLLER_NAMES, NFTTSM, PID, Controller
from ..errors import GpnftError
from ..plants.base import Plant
from .loop import Rollout, simulate
from .metrics import compute_metrics

if TYPE_CHECKING:
    from ..gp.exact import GPModel


def make_controller(name: str, scenario: Scenario, model_path: str | Path | GPModel | None = None) -> Controller:
    """The controller ``name`` with the scenario's parameters (gp-nfttsm needs a model: a file
    path or a loaded :class:`~gpnft.gp.exact.GPModel`)."""
    cc = scenario.controllers
    if name == "nfttsm":
        return NFTTSM(cc.nfttsm)
    if name == "pid":
        return PID(cc.pid)
    if name == "gp-nfttsm":
        from ..gp.compensator import make_compensator

        return NFTTSM(cc.nfttsm, compensator=make_compensator(scenario, model_path), name="gp-nfttsm")
    if name == "oracle-nfttsm":
        from ..controllers.oracle import OneStepLateTruth

        return NFTTSM(cc.nfttsm, compensator=OneStepLateTruth(), name="oracle-nfttsm")
    if name == "tde-nfttsm":
        from ..controllers.oracle import TimeDelayEstimate

        return NFTTSM(cc.nfttsm, compensator=TimeDelayEstimate(), name="tde-nfttsm")
    if name == "eso-ntsm":
        from ..controllers.eso_ntsm import ESONTSM

        if cc.eso_ntsm is None:
            raise GpnftError(f"{scenario.source}: controllers.eso_ntsm is not configured")
        return ESONTSM(cc.eso_ntsm)
    if name == "anftsm":
        from ..controllers.anftsm import ANFTSM

        if cc.anftsm is None:
            raise GpnftError(f"{scenario.source}: controllers.anftsm is not configured")
        return ANFTSM(cc.anftsm)
    raise GpnftError(f"unknown controller '{name}' (allowed: {', '.join(CONTROLLER_NAMES)})")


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
    compensator = getattr(controller, "compensator", None)
    if compensator is not None and hasattr(compensator, "info"):
        ro.extras["gp"] = compensator.info()
    if compensator is not None and hasattr(compensator, "series"):
        ro.extras.setdefault("series", {}).update(compensator.series(ro.steps))
    return RunResult(ro, compute_metrics(ro))
