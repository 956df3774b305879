"""Controllers behind one interface: laws × estimators of d, declared in ``registry.py``."""

from __future__ import annotations

from .base import Controller, StepInput
from .nfttsm import NFTTSM
from .pid import PID
from .registry import CONTROLLER_NAMES  # a live view of the registry's names (registered later: included)

__all__ = ["Controller", "StepInput", "NFTTSM", "PID", "CONTROLLER_NAMES"]
