"""Rules across fields that need no plant model: each controller section's own rules (declared
beside its law), finite formulas over the horizon, sensor limits."""

from __future__ import annotations

import dataclasses
import re
from typing import Any

import numpy as np

from ..errors import ConfigError
from .checks import MASS_RANGE, MAX_ABS_NUMBER, MAX_STEPS, format_number
from .formula import Formula, FormulaError
from .sections import Scenario, SensorsConfig, TaskReference


def check_rules(rules: list[tuple[str, Any, str]], path: str, source: str, why: str) -> None:
    """Check (name, predicate, message) rules in order; predicates are called lazily, so a
    rule may divide by a parameter an earlier rule has shown to be non-zero."""
    for name, ok, msg in rules:
        if not ok():
            raise ConfigError(source, f"{path}.{name}", f"{msg} ({why})")


def check_controller_sections(controllers, source: str) -> None:
    """Each configured ``controllers.<section>``'s rules across fields (its class's ``check(source)``,
    declared beside the law that reads it), in the order of the scenario's fields."""
    for f in dataclasses.fields(controllers):
        check = getattr(getattr(controllers, f.name), "check", None)
        if check is not None:
            check(source)


AXIS_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]{0,31}")
_ORDER_TEXT = ("", "its first derivative ", "its second derivative ")
_CHUNK = 1_000_000  # time points evaluated at once by the horizon checks


def _first_bad_time(f: Formula, order: int, t: np.ndarray, lo: float, hi: float) -> tuple[float, float] | None:
    """The first time (s) on the grid where the formula's derivative of ``order`` leaves [lo, hi]
    (NaN included), and the value there; None if there is none."""
    for i in range(0, len(t), _CHUNK):
        tc = t[i : i + _CHUNK]
        v = f.derivative(tc, order)
        bad = ~((v >= lo) & (v <= hi))
        if bad.any():
            k = int(np.argmax(bad))
            return float(tc[k]), float(v[k])
    return None


def check_horizon(sc: Scenario, source: str) -> None:
    """Every formula (and each derivative the loop uses) is finite over the simulated horizon."""
    sim = sc.simulation
    steps = sc.steps
    if steps > MAX_STEPS:
        raise ConfigError(
            source,
            "simulation.duration",
            f"with dt = {format_number(sim.dt)} s this is {steps} steps, at most {MAX_STEPS} are allowed",
        )
    t = np.arange(steps) * sim.dt
    window = f"over the horizon [0, {format_number(sim.duration)}] s"
    big = MAX_ABS_NUMBER
    checks = [("disturbance", i, f, 0) for i, f in enumerate(sc.disturbance_formulas())]
    checks += [("reference", i, f, o) for i, f in enumerate(sc.reference_formulas()) for o in range(3)]
    task = sc.task_reference
    if task is not None:
        checks += [(f"reference.{k}", i, Formula(text), o) for k, i, text in _task_formulas(task) for o in range(3)]
    for name, i, f, order in checks:
        bad = _first_bad_time(f, order, t, -big, big)
        if bad is not None:
            raise ConfigError(
                source,
                f"{name}[{i}]",
                f"{_ORDER_TEXT[order]}must stay finite and within +-{format_number(big)} {window}; "
                f"at t = {bad[0]:.6g} s it is {bad[1]:.6g}",
            )
    payload = _payload_formula(sc)
    if payload is not None:
        lo, hi = MASS_RANGE
        where, text = payload
        bad = _first_bad_time(Formula(text), 0, t, lo, hi)
        if bad is not None:
            raise ConfigError(
                source,
                where,
                f"must stay in [{format_number(lo)}, {format_number(hi)}] kg {window}; at t = {bad[0]:.6g} s it is {bad[1]:.6g}",
            )


def _payload_formula(sc: Scenario) -> tuple[str, str] | None:
    """(field path, formula) of the scenario's payload mass, if it carries one."""
    if sc.plant.payload_mass is not None:
        return "plant.payload_mass", sc.plant.payload_mass
    truth = sc.param_objects()[0]
    payload = getattr(truth, "payload", None)
    return ("plant.truth.payload.mass", payload.mass) if payload is not None else None


def _task_formulas(task: TaskReference) -> list[tuple[str, int, str]]:
    out = [("position", i, text) for i, text in enumerate(task.position)]
    if isinstance(task.orientation, list):
        out += [("orientation", i, text) for i, text in enumerate(task.orientation)]
    return out


def check_task_reference(task: TaskReference, kind: str, source: str) -> None:
    """A task-space reference: an mjcf plant, 3 position formulas, hold/free or 4 quaternion formulas."""
    if kind != "mjcf":
        raise ConfigError(source, "reference", "a task-space reference (frame, position) needs plant.kind: mjcf")
    if len(task.position) != 3:
        raise ConfigError(source, "reference.position", f"expected 3 formulas of t (x, y, z in m), got {len(task.position)}")
    if isinstance(task.orientation, str) and task.orientation not in ("hold", "free"):
        raise ConfigError(
            source,
            "reference.orientation",
            f"got {task.orientation!r}, allowed: hold, free, or 4 quaternion formulas (w, x, y, z)",
        )
    if isinstance(task.orientation, list) and len(task.orientation) != 4:
        raise ConfigError(
            source, "reference.orientation", f"expected 4 quaternion formulas (w, x, y, z), got {len(task.orientation)}"
        )
    for k, i, text in _task_formulas(task):
        try:
            Formula(text)
        except FormulaError as exc:
            raise ConfigError(source, f"reference.{k}[{i}]", str(exc)) from None


def check_sensors(c: SensorsConfig, dt: float, source: str) -> None:
    if c.velocity == "difference" and any(v > 0 for v in c.velocity_noise):
        why = "must be 0 with velocity: difference (the velocity comes from the measured position)"
        raise ConfigError(source, "sensors.velocity_noise", why)
    nyquist = 0.5 / dt
    for name in ("velocity_cutoff_hz", "acceleration_cutoff_hz"):
        if getattr(c, name) >= nyquist:
            raise ConfigError(source, f"sensors.{name}", f"must be below the Nyquist frequency 1/(2 dt) = {nyquist:g} Hz")
