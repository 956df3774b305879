"""The registries of controllers: control laws, estimators of d, and the named pairs.

A controller is a control law combined with an estimate of the lumped disturbance d
(gpnft/controllers/estimators.py). Each is declared once, in the module that defines it, by one
call of this module (:func:`register_law` in nfttsm.py, eso_ntsm.py, anftsm.py, pid.py;
:func:`register_estimator` in estimators.py and oracle.py; the named pairs in presets.py); the
section of parameters a law reads is declared beside it with ``config.controller_section``.
The tables are :class:`~gpnft.config.registries.Catalogue` objects: their first read imports every
built-in family (gpnft/catalogue.py), so no reader depends on what was imported before it. They hold

- the **laws**: name, equation, config section (``controllers.<section>``), factory, the gain knobs
  ``gpnft front`` scales, and the estimators the law can use;
- the **estimators**: name, factory, whether they need a GP model, the sections they read;
- the **controllers**: a name for a (law, estimator) pair with a one-line description; a
  scenario may add its own pairs under ``controllers.combinations`` (``{name: {law, estimator}}``).

``run``, ``compare``, ``front``, ``sweep``, ``montecarlo``, the CLI help and the docs table all read
these tables. A controller that is not a law × estimator pair registers a factory of its own
(:func:`register` with ``factory=``; docs/adding-a-controller.md).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..config.registries import Catalogue, Names
from ..errors import ConfigError, GpnftError


@dataclass(frozen=True)
class Law:
    """A control law: ``factory(section_config, estimator_or_None, name)`` -> Controller."""

    name: str
    equation: str
    section: str
    factory: Callable[[Any, Any, str], Any]
    knobs: dict[str, tuple[str, ...]]  # knob -> fields of the section, scaled together (the first is the default)
    estimators: Sequence[str]  # the names it takes; ALL_ESTIMATORS: every estimator registered, now or later
    description: str


@dataclass(frozen=True)
class EstimatorKind:
    """An estimator of d: ``factory(scenario, gp)`` -> Estimator or None (no estimate).

    ``gp`` is the GP model built for the controller when ``needs_gp`` (else None): the GP layer sits
    above this one, so :func:`build` receives the function that makes it (``make_gp``).
    """

    name: str
    factory: Callable[[Any, Any, str], Any]
    needs_gp: bool
    sections: tuple[str, ...]
    description: str


@dataclass(frozen=True)
class ControllerSpec:
    """A controller name: a (law, estimator) pair, or a controller with a ``factory(scenario, model)`` of its own."""

    name: str
    description: str
    law: str | None = None
    estimator: str = "none"
    factory: Callable[[Any, Any], Any] | None = None  # (scenario, gp or None) -> Controller
    sections: tuple[str, ...] = ()  # own factory: the config sections it reads
    knobs: dict[str, tuple[str, ...]] = field(default_factory=dict)  # own factory: knob -> "section.field" paths
    needs_gp: bool = False  # own factory: whether it needs a GP model
    compare_default: bool = False  # run by ``gpnft compare`` without --controllers


LAWS: Catalogue = Catalogue("control laws")  # name -> Law
ESTIMATORS: Catalogue = Catalogue("estimators of d")  # name -> EstimatorKind
CONTROLLERS: Catalogue = Catalogue("controllers")  # name -> ControllerSpec
# live views of the names (a name registered later is in them): never a copy taken at import
ALL_ESTIMATORS = Names(ESTIMATORS)
CONTROLLER_NAMES = Names(CONTROLLERS)


def register_law(law: Law) -> Law:
    """Declare a control law (in the module that defines it)."""
    LAWS.register(law.name, law)
    return law


def register_estimator(kind: EstimatorKind) -> EstimatorKind:
    """Declare an estimator of d (in the module that defines it): every law whose ``estimators`` is
    :data:`ALL_ESTIMATORS` accepts it, whenever it is registered."""
    ESTIMATORS.register(kind.name, kind)
    return kind


def register(spec: ControllerSpec) -> ControllerSpec:
    """Add a controller name (an existing name is replaced: a test may register and remove its own)."""
    if spec.factory is None:
        _check_pair(spec.law, spec.estimator, f"controller '{spec.name}'")
    CONTROLLERS.register(spec.name, spec)
    return spec


def unregister(name: str) -> None:
    if name in CONTROLLERS:
        del CONTROLLERS[name]


def _check_pair(law: str | None, estimator: str, what: str) -> None:
    if law not in LAWS:
        raise GpnftError(f"{what}: unknown law {law!r} (allowed: {', '.join(LAWS)})")
    takes = LAWS[law].estimators
    if estimator not in takes:
        raise GpnftError(f"{what}: law {law!r} takes the estimators {', '.join(takes)}, not {estimator!r}")


# ----------------------------------------------------------------------------- lookups


def names(scenario=None) -> list[str]:
    """Every controller name: the registered ones, then the scenario's ``controllers.combinations``."""
    extra = list((getattr(scenario.controllers, "combinations", None) or {}) if scenario is not None else {})
    return [*CONTROLLERS, *(n for n in extra if n not in CONTROLLERS)]


def lookup(name: str, scenario=None) -> ControllerSpec:
    """The declaration of ``name`` (one-line :class:`GpnftError` listing the names when unknown)."""
    combos = (getattr(scenario.controllers, "combinations", None) or {}) if scenario is not None else {}
    clash = next((c for c in combos if c in CONTROLLERS), None)
    if clash is not None:
        where = f"{scenario.source}: controllers.combinations.{clash}"
        raise GpnftError(f"{where}: '{clash}' is a built-in controller; choose another name")
    if name in CONTROLLERS:
        return CONTROLLERS[name]
    if name in combos:
        c = combos[name]
        _check_pair(c.law, c.estimator, f"{scenario.source}: controllers.combinations.{name}")
        return ControllerSpec(name, c.description or f"law {c.law} with estimator {c.estimator}", c.law, c.estimator)
    raise GpnftError(f"unknown controller '{name}' (allowed: {', '.join(names(scenario))})")


def check_combinations(scenario) -> None:
    """Every ``controllers.combinations`` entry names a known law and an estimator it takes, and no preset;
    ``collect.controller`` names a controller."""
    for name in getattr(scenario.controllers, "combinations", None) or {}:
        lookup(name, scenario)
    collect = getattr(scenario, "collect", None)
    if collect is not None and collect.controller not in names(scenario):
        allowed = ", ".join(map(repr, names(scenario)))
        raise ConfigError(scenario.source, "collect.controller", f"got {collect.controller!r}, allowed: {allowed}")


def sections(spec: ControllerSpec) -> tuple[str, ...]:
    """The ``controllers.<section>`` entries the controller reads."""
    if spec.factory is not None:
        return spec.sections
    return (LAWS[spec.law].section, *(s for s in ESTIMATORS[spec.estimator].sections if s != LAWS[spec.law].section))


def needs_gp(spec: ControllerSpec) -> bool:
    """Whether the controller needs a GP model (offline file, or the online GP)."""
    return spec.needs_gp if spec.factory is not None else ESTIMATORS[spec.estimator].needs_gp


def needs_model(name: str, scenario=None) -> bool:
    return needs_gp(lookup(name, scenario))


def knobs(spec: ControllerSpec) -> dict[str, tuple[str, ...]]:
    """knob -> the "section.field" paths ``gpnft front`` scales together (the first knob is the default)."""
    if spec.factory is not None:
        return spec.knobs
    law = LAWS[spec.law]
    return {k: tuple(f"{law.section}.{f}" for f in fields) for k, fields in law.knobs.items()}


def missing_section(spec: ControllerSpec, scenario) -> str | None:
    """The first section the controller reads that the scenario does not configure, or None."""
    for s in sections(spec):
        if getattr(scenario.controllers, s, None) is None:
            return s
    return None


def build(name: str, scenario, model: str | Path | Any | None = None, make_gp: Callable | None = None):
    """The controller ``name`` with the scenario's parameters.

    ``model``: a GP model file or object, for the controllers that need a GP; ``make_gp(scenario,
    model, name)`` turns it into the per-step GP (``gpnft.gp.models.make_gp_model``, which
    ``gpnft.sim.runner.make_controller`` passes).
    """
    spec = lookup(name, scenario)
    s = missing_section(spec, scenario)
    if s is not None:
        raise GpnftError(f"{scenario.source}: controllers.{s} is not configured (controller '{name}' needs it)")
    gp = None
    if needs_gp(spec):
        if make_gp is None:
            raise GpnftError(f"controller '{name}' needs a GP: build it with gpnft.sim.runner.make_controller")
        gp = make_gp(scenario, model, name)
    if spec.factory is not None:
        return spec.factory(scenario, gp)
    est = ESTIMATORS[spec.estimator].factory(scenario, gp)
    law = LAWS[spec.law]
    return law.factory(getattr(scenario.controllers, law.section), est, name)


def markdown_table() -> str:
    """The docs table: every controller, its law, estimator, front knobs and description."""
    lines = ["| controller | law | estimator | knobs of `gpnft front` | needs a GP | what |", "|---|---|---|---|---|---|"]
    for spec in CONTROLLERS.values():
        law = f"{spec.law} {LAWS[spec.law].equation}".strip() if spec.law else "own"
        k = ", ".join(f"`{n}`" for n in knobs(spec)) or "-"
        gp = "yes" if needs_gp(spec) else "no"
        lines.append(f"| `{spec.name}` | {law} | {spec.estimator} | {k} | {gp} | {spec.description} |")
    return "\n".join(lines)


def describe_controllers(scenario) -> str:
    """Markdown for ``gpnft describe``: every controller (registered or the scenario's own), the
    law, estimator and sections it reads, whether this scenario configures them; then each
    configured ``controllers.<section>`` with its values."""
    lines = ["## Controllers", "", "| controller | law | estimator | reads | needs a GP | in this scenario |"]
    lines.append("|---|---|---|---|---|---|")
    for name in names(scenario):
        spec = lookup(name, scenario)
        missing = missing_section(spec, scenario)
        law = f"{spec.law} {LAWS[spec.law].equation}".strip() if spec.law else "own"
        reads = ", ".join(f"controllers.{s}" for s in sections(spec)) or "-"
        runs = "yes" if missing is None else f"no: controllers.{missing} not configured"
        lines.append(f"| `{name}` | {law} | {spec.estimator} | {reads} | {'yes' if needs_gp(spec) else 'no'} | {runs} |")
    for f in dataclasses.fields(scenario.controllers):
        section = getattr(scenario.controllers, f.name)
        if section is None or not dataclasses.is_dataclass(section):
            continue
        values = ", ".join(f"{k} = {_short(v)}" for k, v in dataclasses.asdict(section).items())
        lines += ["", f"`controllers.{f.name}`: {values}"]
    return "\n".join(lines)


def _short(v: Any) -> str:
    if isinstance(v, list):
        return "[" + ", ".join(_short(x) for x in v) + "]"
    return f"{v:g}" if isinstance(v, float) else str(v)


def annotate_schema(schema: dict) -> dict:
    """The scenario JSON Schema (gpnft.config.schema) with the registry's names: the laws and estimators
    a ``controllers.combinations`` entry may take (the config layer, below this one, cannot list them)."""
    for name, d in schema.get("definitions", {}).items():
        if name.split(".")[0] == "CombinationConfig":
            props = d.get("properties", {})
            for field_name, names_ in (("law", list(LAWS)), ("estimator", list(ESTIMATORS))):
                if field_name in props:
                    props[field_name] = {"title": field_name, "enum": names_}
        if name.split(".")[0] == "CollectConfig" and "controller" in d.get("properties", {}):
            prop = d["properties"]["controller"]  # a registered name, or one of the file's controllers.combinations
            prop["description"] = "a controller: " + help_text()
    return schema


def help_text() -> str:
    return ", ".join(CONTROLLERS) + " (or a controllers.combinations entry of the config)"
