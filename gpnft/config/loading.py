"""Reading a scenario: YAML text (safe_load, bounded) -> raw mapping (``extends`` merged,
``--set`` overrides applied) -> typed :class:`Scenario` with the model-free rules checked.

The rules that need the plant's model (joint names and count, ranges, torque limits) run in the
plants layer (:mod:`gpnft.plants.scenario`), which is what ``gpnft.load_scenario`` calls.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

import yaml

from ..errors import ConfigError
from . import scenarios
from .convert import broadcast, build, show
from .formula import Formula, FormulaError
from .rules import AXIS_NAME, check_controller_sections, check_horizon, check_sensors, check_task_reference
from .sections import PLANT_SECTIONS, SCENARIO_SECTIONS, Scenario


def parse_scenario(data: Any, source: str = "<memory>") -> Scenario:
    """A raw mapping (as read from YAML, after the plant kind's ``prepare_raw``) as a typed
    :class:`Scenario`, with every rule checked that needs no plant model."""
    data = _broadcast_formulas(data)
    sc = build(Scenario, data, source, "")
    if sc.plant.kind not in PLANT_SECTIONS:
        raise ConfigError(source, "plant.kind", f"got {show(sc.plant.kind)}, allowed: {', '.join(map(repr, PLANT_SECTIONS))}")
    n = sc.n
    if n < 1:
        raise ConfigError(source, "axes", "expected at least one axis name")
    if len(set(sc.axes)) != n:
        raise ConfigError(source, "axes", "axis names must be unique")
    for i, a in enumerate(sc.axes):
        if not AXIS_NAME.fullmatch(a):
            raise ConfigError(source, f"axes[{i}]", f"got {show(a)}, allowed: 1-32 letters, digits, '_', '.', '-'")
    task = sc.task_reference
    if task is not None:
        check_task_reference(task, sc.plant.kind, source)
    for name in ("disturbance",) if task is not None else ("disturbance", "reference"):
        lst = getattr(sc, name)
        if len(lst) != n:
            raise ConfigError(source, name, f"expected {n} formulas (one per axis), got {len(lst)}")
        for i, text in enumerate(lst):
            try:
                Formula(text, {"q0": 0.0, "i": 0.0})
            except FormulaError as exc:
                raise ConfigError(source, f"{name}[{i}]", str(exc)) from None
    if sc.plant.kind != "mjcf":
        for name, unset in (("joints", None), ("hold", {}), ("servos", "torque"), ("base", "refuse")):
            if getattr(sc.plant, name) != unset:
                raise ConfigError(
                    source, f"plant.{name}", "applies to plant.kind: mjcf only (an MJCF model's joints and actuators)"
                )
    if sc.plant.payload_mass is not None:
        if sc.plant.kind != "two_link_arm":
            also = " (an mjcf plant takes plant.truth.payload: {body, mass})" if sc.plant.kind == "mjcf" else ""
            raise ConfigError(source, "plant.payload_mass", f"only the two_link_arm carries a payload_mass{also}")
        try:
            Formula(sc.plant.payload_mass)
        except FormulaError as exc:
            raise ConfigError(source, "plant.payload_mass", str(exc)) from None
    sc = dataclasses.replace(broadcast(sc, n, source, ""), source=source, raw=data)
    sc.param_objects()  # validates plant.true / plant.nominal
    check_controller_sections(sc.controllers, source)
    if sc.simulation.dt > sc.simulation.duration:
        raise ConfigError(source, "simulation.dt", "must not exceed simulation.duration")
    check_horizon(sc, source)
    for slot in SCENARIO_SECTIONS:  # the sections higher layers declare (gp), with their own rules
        check = getattr(getattr(sc, slot), "check", None)
        if check is not None:
            check(source)
    check_sensors(sc.sensors, sc.simulation.dt, source)
    ranges = {}
    for rng in ("q_range", "qd_range", "u_range"):
        value = getattr(sc.collect, rng)
        if value is not None and len(value) == 2 and all(len(v) in (1, n) for v in value):
            value = [v * n if len(v) == 1 else v for v in value]
            ranges[rng] = value
        if value is not None and (len(value) != 2 or any(len(v) != n for v in value)):
            raise ConfigError(source, f"collect.{rng}", f"expected [[low x{n}], [high x{n}]] (or [low, high] scalars)")
        if value is not None and any(lo > hi for lo, hi in zip(*value, strict=True)):
            raise ConfigError(source, f"collect.{rng}", "every low must be <= its high")
    tr = sc.collect.t_range
    if tr is not None and (len(tr) != 2 or tr[0] > tr[1]):
        raise ConfigError(source, "collect.t_range", "expected [low, high] with low <= high (s)")
    if ranges:
        sc = dataclasses.replace(sc, collect=dataclasses.replace(sc.collect, **ranges))
    return sc


def _broadcast_formulas(data: Any) -> Any:
    """A single formula (a string or a one-item list) for disturbance/reference applies to every axis."""
    if not isinstance(data, dict) or not isinstance(data.get("axes"), list):
        return data
    n = len(data["axes"])
    out = dict(data)
    for key in ("disturbance", "reference"):
        v = data.get(key)
        if isinstance(v, (str, int, float)) and not isinstance(v, bool):
            out[key] = [str(v)] * n
        elif isinstance(v, list) and len(v) == 1 and n > 1:
            out[key] = v * n
    return out


def set_override(data: dict, assignment: str, source: str) -> None:
    """Apply ``a.b.c=value`` (value parsed as YAML) to a raw config mapping in place."""
    if "=" not in assignment:
        raise ConfigError(source, assignment, "an override must look like field.path=value")
    key, text = assignment.split("=", 1)
    parts = key.strip().split(".")
    node = data
    for p in parts[:-1]:
        if not isinstance(node.get(p), dict):
            node[p] = {} if p not in node or node[p] is None else node[p]
            if not isinstance(node[p], dict):
                raise ConfigError(source, key, "cannot set a field inside a non-mapping")
        node = node[p]
    try:
        value = yaml.safe_load(text)
    except (yaml.YAMLError, RecursionError, ValueError):
        raise ConfigError(source, key, f"cannot read value {show(text)}") from None
    if _too_many_values(value, MAX_CONFIG_VALUES):
        raise ConfigError(source, key, f"the value expands to more than {MAX_CONFIG_VALUES} values")
    node[parts[-1]] = value


def _deep_merge(base: dict, top: dict) -> dict:
    out = dict(base)
    for k, v in top.items():
        out[k] = _deep_merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


MAX_CONFIG_BYTES = 1_000_000  # a scenario is a few kB
MAX_CONFIG_VALUES = 100_000  # values after expanding YAML aliases


def _read_text(path: Path) -> str:
    """The file's text: UTF-8, at most MAX_CONFIG_BYTES, else a one-line ConfigError."""
    source = str(path)
    try:
        with open(path, "rb") as fh:
            raw = fh.read(MAX_CONFIG_BYTES + 1)
    except OSError as exc:
        raise ConfigError(source, "<file>", f"cannot read: {exc.strerror or exc}") from None
    if len(raw) > MAX_CONFIG_BYTES:
        raise ConfigError(source, "<file>", f"larger than {MAX_CONFIG_BYTES} bytes; a scenario file is a few kB of YAML")
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise ConfigError(source, "<file>", "is UTF-16 text; save it as UTF-8")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(source, "<file>", f"not UTF-8 text (invalid byte at offset {exc.start}; binary file?)") from None
    if "\x00" in text:
        raise ConfigError(source, "<file>", "not a text file (it contains NUL bytes)")
    return text


def _parse_yaml(text: str, source: str) -> Any:
    """yaml.safe_load with every failure (syntax, nesting, alias bombs) as a one-line ConfigError."""
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark else "<file>"
        raise ConfigError(source, where, "not valid YAML") from None
    except RecursionError:
        raise ConfigError(source, "<file>", "nested too deeply to be a scenario") from None
    except ValueError as exc:  # e.g. an integer literal with more digits than Python converts
        raise ConfigError(source, "<file>", f"not valid YAML ({str(exc).splitlines()[0][:80]})") from None
    if _too_many_values(data, MAX_CONFIG_VALUES):
        raise ConfigError(source, "<file>", f"expands to more than {MAX_CONFIG_VALUES} values (YAML aliases?)")
    return data


def _too_many_values(data: Any, limit: int) -> bool:
    """Whether ``data`` has more than ``limit`` nodes counting every alias expansion (stops early,
    so self-referencing and exponentially aliased documents are cheap to reject)."""
    count, stack = 0, [data]
    while stack:
        node = stack.pop()
        count += 1
        if count > limit:
            return True
        if isinstance(node, dict):
            stack.extend(node.keys())
            stack.extend(node.values())
        elif isinstance(node, list):
            stack.extend(node)
    return False


def read_raw(path: Path, chain: tuple[str, ...] = ()) -> tuple[dict, list[str]]:
    """Read a YAML mapping, resolving ``extends: other.yaml`` (relative to the file) or ``extends: NAME``
    (a shipped scenario) by a deep merge."""
    source = str(path)
    data = _parse_yaml(_read_text(path), source)
    if not isinstance(data, dict):
        raise ConfigError(source, "<top>", "expected a mapping of sections")
    lineage = [str(data.get("name", path.stem))]
    base_name = data.get("extends")
    if base_name is not None:
        if not isinstance(base_name, str):
            raise ConfigError(source, "extends", "expected the file name or scenario name of a base scenario")
        base_path = scenarios.resolve_extends(path, base_name)
        if str(base_path) in chain:
            raise ConfigError(source, "extends", f"circular: {base_name} extends this file again")
        base, base_lineage = read_raw(base_path, chain + (str(path.resolve()),))
        base.pop("extends", None)
        data = _deep_merge(base, data)
        lineage += base_lineage
    return data, lineage


def describe_shipped() -> list[tuple[str, str]]:
    """(name, one-line description) of every shipped scenario, ``extends`` resolved."""
    out = []
    for name in scenarios.names():
        data, _ = read_raw(scenarios.scenarios_dir() / f"{name}{scenarios.SUFFIX}")
        out.append((name, " ".join(str(data.get("description", "")).split())))
    return out
