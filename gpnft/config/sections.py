"""The scenario's sections: frozen dataclasses whose type hints and field metadata are the schema.

Nothing here reads files or knows a plant's model; :mod:`gpnft.config.loading` builds these from
a YAML mapping and checks the rules that need no model, the plants layer the ones that do.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field, make_dataclass
from functools import cache
from typing import Any, Literal

from .checks import (
    DT_RANGE,
    MAX_ACTUATOR_LIMIT,
    MAX_DURATION,
    MAX_SAMPLES,
    MAX_SEED,
    MAX_STATE,
    magnitude,
    nonneg,
    positive,
    within,
)
from .checks import check as _check
from .convert import build, resolved
from .formula import Formula
from .registries import Catalogue

Vec = list[float]


# the plant kinds' sections, declared once in gpnft/plants/kinds.py (which registers them here):
# kind -> (plant.truth class, plant.nominal class, one-line description). Its first read imports
# the built-in families (gpnft/config/registries.py), so the configuration layer alone knows them.
PLANT_SECTIONS: Catalogue = Catalogue("plant kinds")


def register_plant_sections(kind: str, truth: type, nominal: type, description: str) -> None:
    """Declare a plant kind's ``plant.truth`` and ``plant.nominal`` sections (gpnft/plants/kinds.py)."""
    PLANT_SECTIONS.register(kind, (truth, nominal, description))


@dataclass(frozen=True)
class PlantConfig:
    kind: str  # one of PLANT_SECTIONS (gpnft/plants/kinds.py)
    model: str
    truth: dict = field(default_factory=dict)
    nominal: dict = field(default_factory=dict)
    actuator_limit: Vec | None = field(default=None, metadata=_check(within(0.0, MAX_ACTUATOR_LIMIT)))
    payload_mass: str | None = None
    # for the kinds that declare them (config.kind_fields; docs/your-own-robot.md): the controlled joints
    # (default: every hinge/slide driven by its own actuator), the values the others are held at (default:
    # keyframe 'home', else qpos0), whether servos become torque motors ("torque") or are refused
    # ("refuse"), and whether a free joint at the root (a floating or mobile base) is welded to the world
    # at its keyframe pose ("fixed") or refused
    joints: list[str] | None = None
    hold: dict = field(default_factory=dict)
    servos: Literal["torque", "refuse"] = "torque"
    base: Literal["fixed", "refuse"] = "refuse"


@dataclass(frozen=True)
class TaskReference:
    """``reference`` in the task space of a site or body of the model (a plant kind that takes one):
    joint references come from inverse kinematics on the true kinematics at load (gpnft/plants/cartesian.py).

    ``position``: 3 formulas of t (m, world frame). ``orientation``: ``hold`` (the frame's orientation
    at the start posture), ``free`` (position only), or 4 formulas of a quaternion (w, x, y, z; world
    frame). ``posture``: the null-space target of a redundant arm, a keyframe name or one value per axis.
    """

    frame: str
    position: list[str]
    orientation: str | list[str] = "hold"
    posture: str | Vec = "home"


@dataclass(frozen=True)
class SimulationConfig:
    dt: float = field(metadata=_check(within(*DT_RANGE, lo_open=False)))
    duration: float = field(metadata=_check(within(0.0, MAX_DURATION)))
    q0: Vec = field(metadata=_check(magnitude(MAX_STATE)))
    qd0: Vec = field(metadata=_check(magnitude(MAX_STATE)))
    scene_hz: float = field(default=50.0, metadata=_check(within(0.0, 1e4)))
    record_hz: float | None = field(default=None, metadata=_check(within(0.0, 1e7)))
    # p99 of the controller's per-step compute time above which a run is flagged, fraction of dt
    controller_budget: float = field(default=0.1, metadata=_check(within(0.0, 1e3)))


@dataclass(frozen=True)
class CombinationConfig:
    """A controller named by the config: a control law and an estimator of d (docs/controllers.md)."""

    law: str
    estimator: str
    description: str = ""


@dataclass(frozen=True)
class ControllerSection:
    """A ``controllers.<name>`` section a control law or estimator declares in its own module
    (:func:`controller_section`): its dataclass, and whether every scenario must have it."""

    name: str
    cls: type
    required: bool = False


# name -> ControllerSection, registered by the modules that read them (gpnft/controllers/*.py); its
# first read imports the built-in families (gpnft/config/registries.py)
CONTROLLER_SECTIONS: Catalogue = Catalogue("controller sections")


def controller_section(name: str, *, required: bool = False):
    """Class decorator: the dataclass is the scenario's ``controllers.<name>`` section.

    Its fields (type hints, defaults, ``check`` metadata) are the section's schema; a method
    ``check(self, source)`` (optional) runs the rules across its fields at load, raising
    :class:`~gpnft.errors.ConfigError`. ``required``: every scenario must configure it.
    """

    def declare(cls: type) -> type:
        CONTROLLER_SECTIONS.register(name, ControllerSection(name, cls, required))
        return cls

    return declare


class ControllersConfig:
    """``controllers``: one section per registered controller section, and ``combinations``.

    The type a scenario's ``controllers`` mapping is built as is assembled from
    :data:`CONTROLLER_SECTIONS` when asked (:meth:`assembled`): a frozen dataclass with a field per
    section (the required ones first, the others default to None; in the order registered), then
    ``combinations``. A section
    registered later is in the next one assembled. This class itself is the name scenarios and
    the JSON Schema refer to; its instances are of the assembled type.
    """

    @staticmethod
    def assembled() -> type:
        return _assembled_controllers(tuple(CONTROLLER_SECTIONS.values()))

    @classmethod
    def __get_pydantic_core_schema__(cls, source: Any, handler: Any) -> Any:
        return handler.generate_schema(cls.assembled())

    __config_type__ = assembled


@cache
def _assembled_controllers(sections: tuple[ControllerSection, ...]) -> type:
    ordered = [s for s in sections if s.required] + [s for s in sections if not s.required]
    fields: list[tuple] = [
        (s.name, s.cls) if s.required else (s.name, s.cls | None, field(default=None)) for s in ordered
    ]
    # name -> {law, estimator} (gpnft/controllers/registry.py)
    fields.append(("combinations", dict[str, CombinationConfig] | None, field(default=None)))
    doc = "The scenario's controller sections: " + ", ".join(s.name for s in ordered) + ", and combinations."
    return assembled_dataclass("ControllersConfig", ControllersConfig, fields, doc)


def assembled_dataclass(name: str, owner: type, fields: list[tuple], doc: str, bases: tuple[type, ...] = ()) -> type:
    """A frozen dataclass made from registered sections (``make_dataclass``), standing for ``owner`` (the
    importable class whose ``__config_type__`` assembles it). It has no importable name of its own, so it
    pickles as its values, rebuilt in the type ``owner`` assembles in the unpickling process."""
    namespace = {"__reduce__": _reduce_assembled, "_assembled_for": owner}
    cls = make_dataclass(name, fields, bases=bases, frozen=True, namespace=namespace)
    cls.__module__ = owner.__module__
    cls.__doc__ = doc
    return cls


def _reduce_assembled(self):
    return _rebuild_assembled, (type(self)._assembled_for, {f.name: getattr(self, f.name) for f in dataclasses.fields(self)})


def _rebuild_assembled(owner: type, values: dict):
    """Unpickling: the same values in the type ``owner`` assembles here (built-in sections register in every process)."""
    return resolved(owner)(**values)


# scenario field -> the section class a higher layer declares for it (``gp``: gpnft/gp/config.py); its
# first read imports the built-in families (gpnft/config/registries.py)
SCENARIO_SECTIONS: Catalogue = Catalogue("scenario sections")


def scenario_section(slot: str):
    """Class decorator: the dataclass is the scenario's ``<slot>`` section (a field of :class:`Scenario`
    typed by a :class:`RegisteredSection`). A method ``check(self, source)`` runs its cross-field rules."""

    def declare(cls: type) -> type:
        SCENARIO_SECTIONS.register(slot, cls)
        return cls

    return declare


class RegisteredSection:
    """A scenario field whose section class is declared by the layer that reads it (:func:`scenario_section`):
    values are built as, and the JSON Schema shows, the class registered for :attr:`slot`."""

    slot = ""

    @classmethod
    def __config_type__(cls) -> type:
        return SCENARIO_SECTIONS[cls.slot]

    @classmethod
    def __get_pydantic_core_schema__(cls, source: Any, handler: Any) -> Any:
        return handler.generate_schema(resolved(cls))

    @classmethod
    def default(cls) -> Any:
        return resolved(cls)()


class GPSection(RegisteredSection):
    """``gp``: the GP's inputs, training and per-step method (declared in gpnft/gp/config.py)."""

    slot = "gp"


@dataclass(frozen=True)
class CollectConfig:
    """Algorithm 1: how training data are generated."""

    samples: int = field(default=1005, metadata=_check(within(2, MAX_SAMPLES, lo_open=False)))
    strategy: Literal["rollout", "uniform"] = "rollout"
    seed: int = field(default=0, metadata=_check(within(0, MAX_SEED, lo_open=False)))
    # the data-collection controller: a name of gpnft/controllers/registry.py (or of controllers.combinations),
    # checked by the full load (gpnft/plants/scenario.py), the registry sitting above this layer
    controller: str = "nfttsm"
    rounds: int = field(default=1, metadata=_check(within(0, 20)))
    q_range: list[Vec] | None = field(default=None, metadata=_check(magnitude(MAX_STATE)))
    qd_range: list[Vec] | None = field(default=None, metadata=_check(magnitude(MAX_STATE)))
    u_range: list[Vec] | None = field(default=None, metadata=_check(magnitude(MAX_ACTUATOR_LIMIT)))
    t_range: Vec | None = field(default=None, metadata={"per_axis": False, "check": within(0.0, MAX_DURATION, lo_open=False)})
    # with sensors.enabled: labels rebuilt offline by a zero-phase Savitzky-Golay fit (gpnft/sim/smoothing.py)
    smooth_labels: bool = True
    smooth_window: float = field(default=0.1, metadata=_check(within(0.0, MAX_DURATION)))  # s
    smooth_polyorder: int = field(default=3, metadata=_check(within(1, 6, lo_open=False)))


@dataclass(frozen=True)
class MetricsConfig:
    position_threshold: Vec = field(metadata=_check(positive))
    velocity_threshold: Vec = field(metadata=_check(positive))
    # a task-space reference's position/orientation error maxima are taken over t >= this (s)
    task_settle_time: float = field(default=2.0, metadata=_check(within(0.0, MAX_DURATION, lo_open=False)))


@dataclass(frozen=True)
class SensorsConfig:
    """Measurement model of q, q', q'' (gpnft/plants/sensors.py); the paper's exact signals unless ``enabled``.

    Position: q + N(0, position_noise²), then rounded to the encoder resolution (2π/counts_per_rev
    rad on hinge joints, 1/counts_per_metre m on slide joints; 0 = not quantised). Velocity:
    ``direct`` = q' + N(0, velocity_noise²), ``difference`` = backward difference of the measured
    position; either then through a first-order low-pass at velocity_cutoff_hz (0 = none).
    Acceleration: backward difference of the measured velocity, low-pass at acceleration_cutoff_hz.
    Every signal is delay_steps control steps old.
    """

    enabled: bool = False
    seed: int = 0
    counts_per_rev: float = field(default=0.0, metadata=_check(nonneg))
    counts_per_metre: float = field(default=0.0, metadata=_check(nonneg))
    position_noise: Vec = field(default_factory=lambda: [0.0], metadata=_check(nonneg))
    velocity: Literal["direct", "difference"] = "direct"
    velocity_noise: Vec = field(default_factory=lambda: [0.0], metadata=_check(nonneg))
    velocity_cutoff_hz: float = field(default=0.0, metadata=_check(nonneg))
    acceleration_cutoff_hz: float = field(default=0.0, metadata=_check(nonneg))
    delay_steps: int = field(default=0, metadata=_check(nonneg))


@dataclass(frozen=True)
class MonteCarloConfig:
    """``gpnft montecarlo``: what each sample draws and what counts as a success.

    ``draw`` maps config paths to distribution strings (grammar in gpnft/config/distributions.py),
    e.g. ``plant.nominal.m1: truth * uniform(0.7, 1.3)``; nested mappings mean dotted paths.
    A controller succeeds on an axis when its run is ok, Tp <= ``tp_max`` (s; any finite Tp
    when unset) and |e(T)| <= ``e_max`` (per axis; unchecked when unset). ``warm_start``: "none"
    (default): every sample's GP training from the cold start; "pilot" starts it from the
    hyperparameters of one pilot GP trained before the samples on the undrawn scenario (faster, but
    not lossless: docs/gp-speed.md).
    """

    draw: dict = field(default_factory=dict)
    controllers: list[str] | None = None
    tp_max: float | None = field(default=None, metadata=_check(positive))
    e_max: Vec | None = field(default=None, metadata=_check(positive))
    worst: int = field(default=5, metadata=_check(positive))
    format: Literal["csv", "parquet"] = "csv"
    # pilot: the study first trains one GP on round 1 of the undrawn scenario; every sample's first
    # training starts from its hyperparameters (a warm start, deterministic whatever the scheduling).
    # Off by default: it can end in a worse local optimum (docs/gp-speed.md, "Monte Carlo cost")
    warm_start: Literal["pilot", "none"] = "none"


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    axes: list[str]
    plant: PlantConfig
    simulation: SimulationConfig
    disturbance: list[str]
    reference: list[str] | TaskReference  # per-axis formulas of t, or a task-space path
    controllers: ControllersConfig
    metrics: MetricsConfig
    gp: GPSection = field(default_factory=GPSection.default)
    collect: CollectConfig = field(default_factory=CollectConfig)
    sensors: SensorsConfig = field(default_factory=SensorsConfig)
    montecarlo: MonteCarloConfig = field(default_factory=MonteCarloConfig)
    extends: str | None = None
    source: str = "<memory>"
    raw: dict = field(default_factory=dict, compare=False, repr=False)
    lineage: list[str] = field(default_factory=list)

    @property
    def n(self) -> int:
        return len(self.axes)

    @property
    def steps(self) -> int:
        """Control steps over the horizon: round(simulation.duration / simulation.dt)."""
        return self.steps_in()

    def steps_in(self, duration: float | None = None) -> int:
        """Control steps in ``duration`` s (default, or when 0: simulation.duration)."""
        return int(round((duration or self.simulation.duration) / self.simulation.dt))

    def param_objects(self) -> tuple[Any, Any]:
        """``plant.truth`` and ``plant.nominal`` built as the sections their plant kind declares."""
        truth, nominal, _ = PLANT_SECTIONS[self.plant.kind]
        return build(truth, self.plant.truth, self.source, "plant.truth"), build(
            nominal, self.plant.nominal, self.source, "plant.nominal"
        )

    def axis_names(self, i: int) -> dict[str, float]:
        """Per-axis constants a reference or disturbance formula may use: q0 (the axis' start), i (its index)."""
        return {"q0": float(self.simulation.q0[i]), "i": float(i)}

    @property
    def task_reference(self) -> TaskReference | None:
        """The task-space reference, or None when the reference is per-axis formulas."""
        return self.reference if isinstance(self.reference, TaskReference) else None

    def reference_formulas(self) -> list[Formula]:
        """The per-axis reference formulas ([] for a task-space reference: its q_d comes from IK)."""
        if self.task_reference is not None:
            return []
        return [Formula(s, self.axis_names(i)) for i, s in enumerate(self.reference)]

    def disturbance_formulas(self) -> list[Formula]:
        return [Formula(s, self.axis_names(i)) for i, s in enumerate(self.disturbance)]
