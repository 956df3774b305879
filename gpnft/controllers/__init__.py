"""Controllers behind one interface: laws × estimators of d, each registered in its own module.

The imports below are the built-in catalogue's order (laws (25), (41), (42), PID; the estimators;
the named pairs): a package's ``__init__`` runs before any of its modules, so the registries list
them in this order whichever module a caller imports first.
"""

from __future__ import annotations

# registration order: law (25) with the estimators of estimators.py, (41), (42), PID, the rest
# isort: off
from . import nfttsm, eso_ntsm, anftsm, pid, oracle, presets  # noqa: F401
# isort: on
from .base import Controller, StepInput
from .nfttsm import NFTTSM
from .pid import PID
from .registry import CONTROLLER_NAMES  # a live view of the registry's names (registered later: included)

__all__ = ["Controller", "StepInput", "NFTTSM", "PID", "CONTROLLER_NAMES"]
