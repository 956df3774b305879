"""The plant kinds, declared once: what ``plant.kind`` may be, which sections ``plant.truth`` and
``plant.nominal`` are, how the truth and nominal specs are built, what loading a scenario of that
kind does beyond the model-free checks of the configuration layer, and the hooks the rest of the
package asks the kind for: its external forces, its task-space reference, its part of a recording
(camera, entities), the plant fields it takes, what was done to its model.

The configuration layer (sections, plant fields, task space, schema), :class:`~gpnft.plants.base.Plant`,
the loop (``sim.hooks``), the recording, the CLI, ``gpnft describe`` and the docs' table
(docs/architecture.md, tested) read :data:`PLANT_KINDS` when they need it; no module outside
``plants/`` names a kind. A new kind is its own module (spec builder, sections, hooks) plus one
:func:`register` call (each built-in's is below, beside its builder).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import mujoco
import numpy as np

from ..config import Scenario
from ..config.formula import Formula
from ..config.kind_fields import KIND_FIELDS, KindFields, register_kind_fields
from ..config.sections import PLANT_SECTIONS, register_plant_sections
from . import chaser
from .benchmarks import PAYLOAD_RADIUS, ArmParams, ChaserParams, CWTerms, arm_spec, chaser_spec
from .mjcf import FRICTION_VELOCITY, build_specs, check_scenario_ranges, inspect_model, model_options, prepare_raw, scenario_task
from .mjcf_sections import MjcfNominal, MjcfTruth
from .payload import payload_forces, unit_inertia
from .scene import DEFAULT_SCENE, KindScene


@dataclass
class PlantSpecs:
    """What a kind's builder returns: the truth and nominal specs and what the simulation needs beside them."""

    truth: mujoco.MjSpec
    nominal: mujoco.MjSpec
    payload_formula: str | None = None  # payload mass (kg), a formula of t
    payload_unit_inertia: float = unit_inertia(PAYLOAD_RADIUS)  # kg m^2 per kg of payload
    # generalised forces Cm q' + Gm q the MJCF does not model (N or N m; e.g. Clohessy-Wiltshire terms), of the
    # truth (the kind's external_forces applies them; Plant.true_mass_and_bias adds them) and of the nominal
    # (added into NominalModel's C0 q' + g0)
    extra_bias: CWTerms | None = None
    nominal_extra_bias: CWTerms | None = None
    nominal_passive: dict = field(default_factory=dict)  # NominalModel's damping, frictionloss, friction_velocity
    preparation: list[str] = field(default_factory=list)  # what was done to a file (servo conversions, held joints)
    own_limits: bool = False  # plant.actuator_limit: null keeps the model's own limits (else: unlimited)
    kind_data: Any = None  # what the kind's own hooks need beside the models (its force's parameters...): Plant.kind_data


@dataclass(frozen=True)
class PlantKind:
    """One ``plant.kind``.

    ``build(scenario, with_payload) -> PlantSpecs``; ``truth``/``nominal``: the section classes of
    ``plant.truth``/``plant.nominal``. ``prepare_raw(data, source) -> (data, info)`` fills what a
    file may leave out for this kind (e.g. axes from the model's joints) before the typed build;
    ``check(scenario, info) -> scenario`` runs the rules that need the model after it. Both optional.

    The hooks, all optional (keyword arguments):

    - ``external_forces(plant, t, source) -> forces(k) | None``: built once per run (``t``: the run's
      time grid), ``forces(k)`` writes step k's forces beyond u_d(t) into MuJoCo's buffers (``plant.data``,
      ``plant.model``) before ``mj_step``; it must not allocate (it runs every step);
    - ``task_reference(scenario, t) -> TaskSolution``: the kind takes a task-space reference
      (``reference: {frame, position}``) and solves it into joint references on ``t`` (None: the run's grid);
    - ``camera``: the 3D view's eye (``position``, ``look_target``, ``eye_up``; default from the model's extent);
    - ``scene``: a :class:`~gpnft.plants.scene.KindScene`, the kind's own entities in a recording;
    - ``plant_fields``: the optional ``plant`` fields only this kind takes -> the one-line refusal any other
      kind gives when one is set (``{kinds}``: the kinds that take it); ``field_hints``: a field this kind
      refuses -> what it takes instead;
    - ``preparation(scenario) -> lines``: what was done to the model (announced once at the start of a run).
    """

    name: str
    description: str
    build: Callable[[Scenario, bool], PlantSpecs]
    truth: type
    nominal: type
    prepare_raw: Callable[[dict, str], tuple[dict, Any]] | None = None
    check: Callable[[Scenario, Any], Scenario] | None = None
    external_forces: Callable[[Any, np.ndarray, str], Callable[[int], None] | None] | None = None
    task_reference: Callable[[Scenario, np.ndarray | None], Any] | None = None
    camera: dict | None = field(default=None, hash=False)
    scene: KindScene = DEFAULT_SCENE
    plant_fields: Mapping[str, str] = field(default_factory=dict, hash=False)
    field_hints: Mapping[str, str] = field(default_factory=dict, hash=False)
    preparation: Callable[[Scenario], list[str]] | None = None


def _arm(sc: Scenario, with_payload: bool) -> PlantSpecs:
    true_p, nom_p = sc.param_objects()
    payload = sc.plant.payload_mass if with_payload else None
    initial = None if payload is None else float(Formula(payload)(np.zeros(1))[0])
    return PlantSpecs(arm_spec(true_p, initial), arm_spec(nom_p), payload_formula=payload)


def _chaser(sc: Scenario, with_payload: bool) -> PlantSpecs:
    true_p, nom_p = sc.param_objects()
    return PlantSpecs(
        chaser_spec(true_p), chaser_spec(nom_p), extra_bias=CWTerms.of(true_p), nominal_extra_bias=CWTerms.of(nom_p)
    )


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


def _mjcf_preparation(sc: Scenario) -> list[str]:
    return inspect_model(sc.plant.model, model_options(sc), sc.source).prep.lines()


PLANT_KINDS: dict[str, PlantKind] = {}  # name -> declaration, in registration order (read when asked)


def register(kind: PlantKind) -> PlantKind:
    """Declare a plant kind: loading, the schema, :class:`~gpnft.plants.base.Plant`, the loop, the
    recording and describe see it from now on. Returns ``kind`` (``KIND = register(PlantKind(...))``)."""
    PLANT_KINDS[kind.name] = kind
    register_plant_sections(kind.name, kind.truth, kind.nominal, kind.description)
    register_kind_fields(kind.name, KindFields(kind.plant_fields, kind.field_hints, kind.task_reference is not None))
    return kind


def unregister(name: str) -> None:
    """Remove a kind registered by :func:`register` (tests, a user's module taking its kind back)."""
    del PLANT_KINDS[name], PLANT_SECTIONS[name], KIND_FIELDS[name]


def kind_of(sc: Scenario) -> PlantKind:
    """The declaration of the scenario's plant kind."""
    return PLANT_KINDS[sc.plant.kind]


def task_solution(sc: Scenario, t: np.ndarray | None = None) -> Any:
    """The scenario's task-space reference as joint references on ``t`` (default: the run's grid)."""
    return kind_of(sc).task_reference(sc, t)


def preparation(sc: Scenario) -> list[str]:
    """What was done to the scenario's model, one line each (empty for most kinds)."""
    prepare = kind_of(sc).preparation
    return [] if prepare is None else prepare(sc)


# the built-in kinds, each registered beside its builder (this order is the order every listing shows)
register(
    PlantKind(
        "two_link_arm",
        "the paper's two-link arm in a vertical plane (models/two_link_arm.xml)",
        _arm,
        ArmParams,
        ArmParams,
        external_forces=payload_forces,
        camera={"position": [0.25, -1.0, 0.35], "look_target": [0.25, 0.0, 0.25], "eye_up": [0.0, 0.0, 1.0]},  # x-z plane from -y
        plant_fields={"payload_mass": "only the {kinds} carries a payload_mass"},
    )
)
register(
    PlantKind(
        "cw_chaser",
        "the paper's 300 kg chaser in Clohessy-Wiltshire relative motion (models/chaser.xml)",
        _chaser,
        ChaserParams,
        ChaserParams,
        external_forces=chaser.cw_forces,
        camera=chaser.CAMERA,
        scene=chaser.RendezvousScene(),
    )
)
_MJCF_ONLY = "applies to plant.kind: {kinds} only (an MJCF model's joints and actuators)"
register(
    PlantKind(
        "mjcf",
        "any fixed-base MJCF arm (plant.model): servos become torque motors, unlisted joints are held",
        _mjcf,
        MjcfTruth,
        MjcfNominal,
        prepare_raw,
        _mjcf_check,
        external_forces=payload_forces,
        task_reference=scenario_task,
        plant_fields=dict.fromkeys(("joints", "hold", "servos", "base"), _MJCF_ONLY),
        field_hints={"payload_mass": "an mjcf plant takes plant.truth.payload: {body, mass}"},
        preparation=_mjcf_preparation,
    )
)
