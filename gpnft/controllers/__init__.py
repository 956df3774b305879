"""Controllers behind one interface: laws × estimators of d, declared in ``registry.py``."""

from __future__ import annotations

from .base import Controller, StepInput
from .nfttsm import NFTTSM
from .pid import PID
from .registry import CONTROLLERS

__all__ = ["Controller", "StepInput", "NFTTSM", "PID", "CONTROLLER_NAMES"]

CONTROLLER_NAMES = tuple(CONTROLLERS)
