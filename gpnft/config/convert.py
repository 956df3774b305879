"""YAML values -> typed dataclasses, from their type hints: one ConfigError per problem, naming the
file, the dotted field path and what is allowed; unknown keys are errors."""

from __future__ import annotations

import dataclasses
import types
import typing
from typing import Any, Literal

from ..errors import ConfigError
from .checks import MAX_ABS_NUMBER, format_number

INTERNAL_FIELDS = ("source", "raw", "lineage")  # set by the loader, never read from a file


def resolved(tp: Any) -> Any:
    """The type a value is built as: ``tp``, or the type a registry assembles for it now (a class with
    ``__config_type__``, e.g. ``ControllersConfig`` from the registered controller sections, the ``gp``
    slot's class with the sections of the registered GP methods), followed until it names itself."""
    while isinstance(tp, type):
        assemble = getattr(tp, "__config_type__", None)
        nxt = assemble() if assemble is not None else tp
        if nxt is tp:
            break
        tp = nxt
    return tp


def _type_name(tp: Any) -> str:
    tp = resolved(tp)
    origin = typing.get_origin(tp)
    if tp is float:
        return "a number"
    if tp is int:
        return "an integer"
    if tp is bool:
        return "true or false"
    if tp is str:
        return "a string"
    if tp is dict or origin is dict:
        return "a mapping"
    if origin is Literal:
        return "one of " + ", ".join(repr(a) for a in typing.get_args(tp))
    if origin is list:
        return f"a list of {_type_name(typing.get_args(tp)[0]).removeprefix('a ')}s"
    if dataclasses.is_dataclass(tp):
        return "a mapping"
    return str(tp)


def _convert(tp: Any, value: Any, source: str, path: str) -> Any:
    tp = resolved(tp)
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        inner = [a for a in args if a is not type(None)]
        return _convert(_union_member(inner, value), value, source, path)
    if dataclasses.is_dataclass(tp):
        return build(tp, value, source, path)
    if origin is Literal:
        if value not in args:
            raise ConfigError(source, path, f"got {show(value)}, allowed: {_type_name(tp)[7:]}")
        return value
    if origin is list:
        (item,) = args
        if item is float and _is_number(_yaml11_float(value)):
            return [_convert(float, value, source, path)]
        if not isinstance(value, list) or not value:
            raise ConfigError(source, path, f"expected {_type_name(tp)}, got {show(value)}")
        return [_convert(item, v, source, f"{path}[{i}]") for i, v in enumerate(value)]
    if tp is float:
        value = _yaml11_float(value)
        if not _is_number(value):
            raise ConfigError(source, path, f"expected a number, got {show(value)}")
        try:
            v = float(value)
        except OverflowError:  # an integer too large for a float
            v = float("inf")
        if not abs(v) <= MAX_ABS_NUMBER:
            err = ConfigError(
                source,
                path,
                f"must be a finite number in [-{format_number(MAX_ABS_NUMBER)}, {format_number(MAX_ABS_NUMBER)}], "
                f"got {show(value)}",
            )
            err.value = value  # the field's own range, when it has one, is the better message (see _build)
            raise err
        return v
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(source, path, f"expected an integer, got {show(value)}")
        if abs(value) > 2**63:
            raise ConfigError(source, path, f"must be in [-2**63, 2**63], got {show(value)}")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(source, path, f"expected true or false, got {show(value)}")
        return value
    if tp is str:
        if not isinstance(value, (str, int, float)) or isinstance(value, bool):
            raise ConfigError(source, path, f"expected a string, got {show(value)}")
        return str(value)
    if tp is dict:
        if not isinstance(value, dict):
            raise ConfigError(source, path, f"expected a mapping, got {show(value)}")
        return value
    if origin is dict:
        if not isinstance(value, dict):
            raise ConfigError(source, path, f"expected a mapping, got {show(value)}")
        item = args[1]
        return {str(k): _convert(item, v, source, f"{path}.{k}") for k, v in value.items()}
    raise TypeError(f"unsupported config type {tp}")


def _union_member(args: list, value: Any) -> Any:
    """The member of a union a value is meant for: a mapping goes to a dataclass, a list to a list
    type, anything else to the first member that is neither (else the first member)."""
    if isinstance(value, dict):
        wanted = [a for a in args if dataclasses.is_dataclass(a) or a is dict]
    elif isinstance(value, list):
        wanted = [a for a in args if typing.get_origin(a) is list]
    else:
        wanted = [a for a in args if typing.get_origin(a) is not list and not dataclasses.is_dataclass(a)]
    return (wanted or args)[0]


def show(value: Any, limit: int = 80) -> str:
    """repr(value), shortened for one-line messages."""
    if isinstance(value, int) and value.bit_length() > 200:
        return f"<an integer of {value.bit_length()} bits>"
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _yaml11_float(v: Any) -> Any:
    """YAML 1.1 reads '1e-3' (no dot) as a string; accept it as the number it means."""
    if isinstance(v, str):
        try:
            return float(v)
        except ValueError:
            return v
    return v


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def build(cls: type, data: Any, source: str, path: str) -> Any:
    if not isinstance(data, dict):
        raise ConfigError(source, path or "<top>", f"expected a mapping, got {show(data)}")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.name not in INTERNAL_FIELDS}
    unknown = sorted(set(data) - set(fields), key=str)
    if unknown:
        where = f"{path}.{unknown[0]}" if path else unknown[0]
        raise ConfigError(source, where, f"unknown field (allowed: {', '.join(fields)})")
    kwargs = {}
    for name, f in fields.items():
        sub = f"{path}.{name}" if path else name
        if name not in data:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ConfigError(source, sub, f"missing (expected {_type_name(hints[name])})")
            continue
        check = f.metadata.get("check")
        try:
            value = _convert(hints[name], data[name], source, sub)
        except ConfigError as exc:
            allowed = getattr(check, "allowed", None)
            if allowed is None or not hasattr(exc, "value"):
                raise
            raise ConfigError(source, exc.field, f"{allowed}, got {show(exc.value)}") from None
        if check is not None and value is not None:
            msg = check(value)
            if msg:
                raise ConfigError(source, sub, f"{msg}, got {show(value)}")
        kwargs[name] = value
    return cls(**kwargs)


def broadcast(obj: Any, n: int, source: str, path: str) -> Any:
    """Broadcast length-1 vectors to the number of axes n and check every vector's length."""
    if not dataclasses.is_dataclass(obj):
        return obj
    hints = typing.get_type_hints(type(obj))
    changes = {}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        sub = f"{path}.{f.name}" if path else f.name
        tp = hints[f.name]
        if dataclasses.is_dataclass(value):
            changes[f.name] = broadcast(value, n, source, sub)
        elif (
            isinstance(value, list) and value and isinstance(value[0], float) and _is_vec(tp) and f.metadata.get("per_axis", True)
        ):
            if len(value) == 1:
                changes[f.name] = value * n
            elif len(value) != n:
                raise ConfigError(source, sub, f"expected 1 or {n} values (one per axis), got {len(value)}")
    return dataclasses.replace(obj, **changes) if changes else obj


def _is_vec(tp: Any) -> bool:
    union = typing.get_origin(tp) in (typing.Union, types.UnionType)
    args = [a for a in typing.get_args(tp) if a is not type(None)] if union else [tp]
    return any(typing.get_origin(a) is list and typing.get_args(a) == (float,) for a in args)
