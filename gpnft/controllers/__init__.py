"""Controllers behind one interface, and the registry the CLI uses."""

from __future__ import annotations

from .base import Controller, StepInput
from .nfttsm import NFTTSM
from .pid import PID

__all__ = ["Controller", "StepInput", "NFTTSM", "PID", "CONTROLLER_NAMES", "make_controller"]

CONTROLLER_NAMES = ("gp-nfttsm", "nfttsm", "eso-ntsm", "anftsm", "pid", "oracle-nfttsm")
