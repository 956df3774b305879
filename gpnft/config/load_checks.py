"""Checks a full scenario load runs last (``gpnft.load_scenario``, :mod:`gpnft.plants.scenario`), after
the plant kind's own and the Monte Carlo draws: rules of the families that sit above the plants layer
or beside it, which the loader cannot import (the GP family's check of ``gp.method``; plants and gp are
peers). A family registers its check here, in the configuration layer every family imports;
``gpnft/catalogue.py`` does it for the built-ins. Read when asked: the first read loads the catalogue.
"""

from __future__ import annotations

from collections.abc import Callable

from .registries import Catalogue
from .sections import Scenario

# name -> check(scenario): raises a one-line error to refuse; run in registration order
SCENARIO_CHECKS: Catalogue = Catalogue("scenario checks")


def register_scenario_check(name: str, check: Callable[[Scenario], None]) -> None:
    """Run ``check(scenario)`` at the end of every full scenario load."""
    SCENARIO_CHECKS.register(name, check)
