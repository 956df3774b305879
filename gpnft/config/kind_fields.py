"""What each plant kind takes of the plant section, as the kind declares it (gpnft/plants/kinds.py
registers it beside the kind's sections): the optional ``plant`` fields only some kinds accept, what
a kind that refuses one says instead, and whether the kind takes a task-space reference.

The configuration layer knows no kind by name: ``parse_scenario`` refuses a field set on a kind that
does not take it with the owners' own one-line message, and ``check_task_reference`` asks
:func:`task_space_kinds`. A field no kind declares is common to every kind.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field

from ..errors import ConfigError
from .registries import Catalogue
from .sections import PLANT_SECTIONS, PlantConfig


@dataclass(frozen=True)
class KindFields:
    """One kind's part of the plant section.

    ``fields``: plant field -> the refusal any other kind gives when it is set, where ``{kinds}``
    becomes the kinds that take it (``"applies to plant.kind: {kinds} only (...)"``); ``hints``: a
    plant field this kind refuses -> what it takes instead (appended in parentheses);
    ``task_space``: the kind takes a task-space reference (``reference: {frame, position}``).
    """

    fields: Mapping[str, str] = field(default_factory=dict)
    hints: Mapping[str, str] = field(default_factory=dict)
    task_space: bool = False


NONE = KindFields()
KIND_FIELDS: Catalogue = Catalogue("plant kinds' fields")


def register_kind_fields(kind: str, fields: KindFields) -> None:
    """Declare what plant kind ``kind`` takes of the plant section (gpnft/plants/kinds.py)."""
    KIND_FIELDS.register(kind, fields)


def _declared(kind: str) -> KindFields:
    return KIND_FIELDS.get(kind, NONE) if kind in PLANT_SECTIONS else NONE  # a kind removed keeps no say


def task_space_kinds() -> list[str]:
    """The registered kinds that take a task-space reference, in registration order."""
    return [k for k in PLANT_SECTIONS if _declared(k).task_space]


def check_plant_fields(plant: PlantConfig, source: str) -> None:
    """Refuse a kind-specific plant field set (not at its default) on a kind that does not take it."""
    owners: dict[str, list[str]] = {}
    refusals: dict[str, str] = {}
    for kind in PLANT_SECTIONS:
        for name, refusal in _declared(kind).fields.items():
            owners.setdefault(name, []).append(kind)
            refusals.setdefault(name, refusal)
    if not owners:
        return
    defaults = {
        f.name: f.default if f.default is not dataclasses.MISSING else f.default_factory()
        for f in dataclasses.fields(PlantConfig)
        if f.default is not dataclasses.MISSING or f.default_factory is not dataclasses.MISSING
    }
    hints = _declared(plant.kind).hints
    for name in defaults:  # the plant section's order
        if name not in owners or plant.kind in owners[name] or getattr(plant, name) == defaults[name]:
            continue
        message = refusals[name].replace("{kinds}", ", ".join(owners[name]))
        if name in hints:
            message += f" ({hints[name]})"
        raise ConfigError(source, f"plant.{name}", message)
