"""The plant kinds, declared once: what ``plant.kind`` may be and what loading a scenario of that
kind does beyond the model-free checks of the configuration layer."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..config import Scenario


@dataclass(frozen=True)
class PlantKind:
    """One ``plant.kind``.

    ``prepare_raw(data, source) -> (data, info)`` fills what a file may leave out for this kind
    (e.g. axes from the model's joints) before the typed build; ``check(scenario, info) ->
    scenario`` runs the rules that need the model after it. Both are optional.
    """

    name: str
    description: str
    prepare_raw: Callable[[dict, str], tuple[dict, Any]] | None = None
    check: Callable[[Scenario, Any], Scenario] | None = None


def _mjcf_prepare(data: dict, source: str):
    from .mjcf import prepare_raw

    return prepare_raw(data, source)


def _mjcf_check(sc: Scenario, info) -> Scenario:
    import dataclasses

    from .mjcf import check_scenario_ranges

    check_scenario_ranges(sc, info)
    return dataclasses.replace(sc, plant=dataclasses.replace(sc.plant, model=str(info.path)))


PLANT_KINDS: dict[str, PlantKind] = {
    k.name: k
    for k in (
        PlantKind("two_link_arm", "the paper's two-link arm in a vertical plane (models/two_link_arm.xml)"),
        PlantKind("cw_chaser", "the paper's 300 kg chaser in Clohessy-Wiltshire relative motion (models/chaser.xml)"),
        PlantKind("mjcf", "any fully actuated, torque-controlled MJCF arm (plant.model)", _mjcf_prepare, _mjcf_check),
    )
}
