"""Loading a scenario in full: the configuration layer's typed, model-free build, then the rules
of its plant kind that need the model (joint names and count, ranges, torque limits), then the
Monte Carlo draws against the finished scenario, then the checks families above this layer
register (``config.load_checks.SCENARIO_CHECKS``: the GP method, wired in ``gpnft/catalogue.py``).
This is ``gpnft.load_scenario``.

The plants layer does not import ``gp`` (the two are peers): the GP family's check of
``gp.method`` reaches the loader through that registry, which loads the built-in catalogue when
first read."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from ..config import Scenario, parse_scenario, read_raw, scenarios, set_override
from ..config.distributions import validate_draws
from ..config.load_checks import SCENARIO_CHECKS
from ..controllers.registry import check_combinations
from ..errors import GpnftError
from ..files import atomic_path
from .kinds import PLANT_KINDS


def scenario_from_dict(data: Any, source: str = "<memory>") -> Scenario:
    """Validate a raw mapping (as read from YAML) into a :class:`Scenario`."""
    info = None
    plant_raw = data.get("plant") if isinstance(data, dict) else None
    name = plant_raw.get("kind") if isinstance(plant_raw, dict) else None
    kind = PLANT_KINDS.get(name) if isinstance(name, str) else None
    if kind is not None and kind.prepare_raw is not None:
        data, info = kind.prepare_raw(data, source)
    sc = parse_scenario(data, source)
    if kind is not None and kind.check is not None:
        sc = kind.check(sc, info)
    validate_draws(sc, source)
    check_combinations(sc)
    for check in SCENARIO_CHECKS.values():
        check(sc)
    return sc


def load_scenario(path: str | Path, overrides: list[str] | tuple[str, ...] = ()) -> Scenario:
    """Read and validate a scenario YAML file (or a shipped scenario by name, e.g. ``"arm"``; an
    existing file wins); ``overrides`` are ``field.path=value`` strings.

    A file may start from another with ``extends: base.yaml``; its fields are merged over the
    base's, and a GP model trained for the base is accepted by it (``Scenario.lineage``).
    """
    path = scenarios.resolve(path)
    source = str(path)
    data, lineage = read_raw(path)
    for ov in overrides:
        set_override(data, ov, source)
    sc = scenario_from_dict(data, source)
    return dataclasses.replace(sc, lineage=[sc.name, *lineage[1:]])


def init_scenario(name: str, folder: Path, force: bool = False) -> Path:
    """Write ``folder/<name>.yaml``, an editable copy of shipped scenario ``name``.

    Refuses to overwrite an existing file unless ``force``. The copy is checked before it is
    put in place: loaded from its new folder it must give the same scenario as the original.
    """
    text = scenarios.copy_text(name)
    dest = Path(folder) / f"{name}{scenarios.SUFFIX}"
    if dest.exists() and not force:
        raise GpnftError(f"{dest} exists; pass --force to overwrite it")
    if dest.exists() and not dest.is_file():
        raise GpnftError(f"{dest} exists and is not a file")
    original = load_scenario(scenarios.packaged(name))
    with atomic_path(dest) as tmp:
        tmp.write_text(text, encoding="utf-8")
        copy = load_scenario(tmp)
        copy = dataclasses.replace(copy, source=original.source, extends=original.extends)
        differ = [
            f.name for f in dataclasses.fields(original) if f.compare and getattr(copy, f.name) != getattr(original, f.name)
        ]
        if differ:
            raise GpnftError(
                f"the copy of {name} in {dest.parent} does not load as the shipped scenario does "
                f"(differs in: {', '.join(differ)}); nothing written"
            )
    return dest
