"""Controllers behind one interface; `gpnft.sim.runner.make_controller` builds them by name."""

from __future__ import annotations

from .base import Controller, StepInput
from .nfttsm import NFTTSM
from .pid import PID

__all__ = ["Controller", "StepInput", "NFTTSM", "PID", "CONTROLLER_NAMES"]

CONTROLLER_NAMES = ("gp-nfttsm", "nfttsm", "eso-ntsm", "anftsm", "pid", "oracle-nfttsm", "tde-nfttsm")
