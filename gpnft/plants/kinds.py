"""The plant kinds, declared once: what ``plant.kind`` may be, which sections ``plant.truth`` and
``plant.nominal`` are, how the truth and nominal specs are built, and what loading a scenario of
that kind does beyond the model-free checks of the configuration layer.

The configuration layer (sections, loading, schema), :class:`~gpnft.plants.base.Plant`,
``gpnft describe`` and the docs' table (docs/architecture.md, tested) read :data:`PLANT_KINDS`;
a new kind is its own module (spec builder, sections) plus one entry here.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from ..config import ArmParams, ChaserParams, MjcfNominal, MjcfTruth, Scenario
from ..config.formula import Formula
from ..config.sections import register_plant_sections
from .benchmarks import PAYLOAD_RADIUS, CWTerms, arm_spec, chaser_spec
from .mjcf import FRICTION_VELOCITY, build_specs, check_scenario_ranges, prepare_raw
from .payload import unit_inertia


@dataclass
class PlantSpecs:
    """What a kind's builder returns: the truth and nominal specs and what the simulation needs beside them."""

    truth: mujoco.MjSpec
    nominal: mujoco.MjSpec
    payload_formula: str | None = None  # payload mass (kg), a formula of t
    payload_unit_inertia: float = unit_inertia(PAYLOAD_RADIUS)  # kg m^2 per kg of payload
    cw: CWTerms | None = None  # Clohessy-Wiltshire terms of the truth (applied to cw_body) and of the nominal
    cw_nominal: CWTerms | None = None
    cw_body: str = "chaser"
    nominal_passive: dict = field(default_factory=dict)  # NominalModel's damping, frictionloss, friction_velocity
    preparation: list[str] = field(default_factory=list)  # what was done to a file (servo conversions, held joints)
    own_limits: bool = False  # plant.actuator_limit: null keeps the model's own limits (else: unlimited)


@dataclass(frozen=True)
class PlantKind:
    """One ``plant.kind``.

    ``build(scenario, with_payload) -> PlantSpecs``; ``truth``/``nominal``: the section classes of
    ``plant.truth``/``plant.nominal``. ``prepare_raw(data, source) -> (data, info)`` fills what a
    file may leave out for this kind (e.g. axes from the model's joints) before the typed build;
    ``check(scenario, info) -> scenario`` runs the rules that need the model after it. Both optional.
    """

    name: str
    description: str
    build: Callable[[Scenario, bool], PlantSpecs]
    truth: type
    nominal: type
    prepare_raw: Callable[[dict, str], tuple[dict, Any]] | None = None
    check: Callable[[Scenario, Any], Scenario] | None = None


def _arm(sc: Scenario, with_payload: bool) -> PlantSpecs:
    true_p, nom_p = sc.param_objects()
    payload = sc.plant.payload_mass if with_payload else None
    initial = None if payload is None else float(Formula(payload)(np.zeros(1))[0])
    return PlantSpecs(arm_spec(true_p, initial), arm_spec(nom_p), payload_formula=payload)


def _chaser(sc: Scenario, with_payload: bool) -> PlantSpecs:
    true_p, nom_p = sc.param_objects()
    return PlantSpecs(chaser_spec(true_p), chaser_spec(nom_p), cw=CWTerms.of(true_p), cw_nominal=CWTerms.of(nom_p))


def _mjcf(sc: Scenario, with_payload: bool) -> PlantSpecs:
    b = build_specs(sc, with_payload)
    passive = {"damping": b.nominal_damping, "frictionloss": b.nominal_frictionloss, "friction_velocity": FRICTION_VELOCITY}
    return PlantSpecs(
        b.truth,
        b.nominal,
        payload_formula=b.payload_mass,
        payload_unit_inertia=b.payload_unit_inertia,
        nominal_passive=passive,
        preparation=b.info.prep.lines(),
        own_limits=True,
    )


def _mjcf_check(sc: Scenario, info) -> Scenario:
    check_scenario_ranges(sc, info)
    return dataclasses.replace(sc, plant=dataclasses.replace(sc.plant, model=str(info.path)))


PLANT_KINDS: dict[str, PlantKind] = {
    k.name: k
    for k in (
        PlantKind(
            "two_link_arm", "the paper's two-link arm in a vertical plane (models/two_link_arm.xml)", _arm, ArmParams, ArmParams
        ),
        PlantKind(
            "cw_chaser",
            "the paper's 300 kg chaser in Clohessy-Wiltshire relative motion (models/chaser.xml)",
            _chaser,
            ChaserParams,
            ChaserParams,
        ),
        PlantKind(
            "mjcf",
            "any fixed-base MJCF arm (plant.model): servos become torque motors, unlisted joints are held",
            _mjcf,
            MjcfTruth,
            MjcfNominal,
            prepare_raw,
            _mjcf_check,
        ),
    )
}


def register(kind: PlantKind) -> PlantKind:
    """Declare a plant kind: loading, the schema, :class:`~gpnft.plants.base.Plant` and describe see it."""
    PLANT_KINDS[kind.name] = kind
    register_plant_sections(kind.name, kind.truth, kind.nominal, kind.description)
    return kind


for _k in list(PLANT_KINDS.values()):
    register(_k)
