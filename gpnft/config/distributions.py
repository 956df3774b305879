"""What a Monte Carlo sample draws: distribution strings for config fields.

A draw is a small expression parsed with :mod:`ast` against a whitelist, never ``eval``:
numbers, ``pi``, ``+ - * / **``, the names ``value`` (the field's configured value) and
``truth`` (for a ``plant.nominal.*`` field: the same field of ``plant.truth``), and the
distributions

- ``uniform(a, b)``: a real number in [a, b)
- ``normal(mu, sigma)``: Gaussian with mean mu and standard deviation sigma >= 0
- ``loguniform(a, b)``: exp(uniform(ln a, ln b)), 0 < a < b
- ``integers(a, b)``: an integer in [a, b)
- ``choice(x1, x2, ...)``: one of the listed numbers, each equally likely

e.g. ``truth * uniform(0.7, 1.3)`` or ``value + normal(0, 0.05)``. A target is a dotted
config path (``plant.nominal.m1``, ``simulation.q0``, ``simulation.q0[1]``,
``collect.seed``, ``disturbance``). On a vector field every element gets its own draw;
on a formula of t (``disturbance``, ``reference``) ``value`` stands for the formula, so
``value * uniform(0.5, 1.5)`` scales the disturbance amplitude. Each target becomes one
``--set`` override with the drawn value, so a sample is rerun exactly by ``gpnft run --set ...``.
"""

from __future__ import annotations

import ast
import dataclasses
import json
import math
import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from .formula import Formula, FormulaError

DISTRIBUTIONS = ("uniform", "normal", "loguniform", "integers", "choice")
NAMES = ("value", "truth", "pi")
_BINOPS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**"}
_PATH = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*(\[\d+\])?$")


class DrawError(ValueError):
    """A distribution string or its target is not allowed, or a draw produced an unusable value."""


# ----------------------------------------------------------------------------- expressions


def _check(node: ast.AST) -> None:
    """Raise DrawError unless every node of the tree is on the whitelist."""
    if isinstance(node, ast.Expression):
        return _check(node.body)
    if isinstance(node, ast.Constant):
        if isinstance(node.value, bool) or not isinstance(node.value, (int, float)):
            raise DrawError(f"'{ast.unparse(node)}' is not a number")
        return None
    if isinstance(node, ast.Name):
        if node.id not in NAMES:
            raise DrawError(f"unknown name '{node.id}' (allowed: {', '.join(NAMES)})")
        return None
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        return _check(node.operand)
    if isinstance(node, ast.BinOp) and type(node.op) in _BINOPS:
        _check(node.left)
        return _check(node.right)
    if isinstance(node, ast.Call):
        name = node.func.id if isinstance(node.func, ast.Name) else ast.unparse(node.func)
        if name not in DISTRIBUTIONS:
            raise DrawError(f"'{name}' is not a distribution (allowed: {', '.join(DISTRIBUTIONS)})")
        if node.keywords:
            raise DrawError(f"{name}() takes positional arguments only")
        want = None if name == "choice" else 2
        if (want is not None and len(node.args) != want) or (want is None and not node.args):
            raise DrawError(f"{name}() takes {'at least one' if want is None else 'exactly two'} argument(s)")
        for a in node.args:
            _check(a)
        consts = [_constant(a) for a in node.args]
        if want is not None and None not in consts:
            _check_params(name, *consts)
        return None
    raise DrawError(f"'{ast.unparse(node)}' is not allowed in a distribution")


def _constant(node: ast.AST) -> float | None:
    """The value of a subtree without names or distributions, else None."""
    if isinstance(node, ast.Constant):
        return float(node.value)
    if isinstance(node, ast.Name) and node.id == "pi":
        return math.pi
    if isinstance(node, ast.UnaryOp):
        v = _constant(node.operand)
        return None if v is None else (-v if isinstance(node.op, ast.USub) else v)
    if isinstance(node, ast.BinOp):
        a, b = _constant(node.left), _constant(node.right)
        if a is None or b is None:
            return None
        return _binop(type(node.op), a, b)
    return None


def _binop(op: type, a: float, b: float) -> float:
    try:
        if op is ast.Add:
            return a + b
        if op is ast.Sub:
            return a - b
        if op is ast.Mult:
            return a * b
        if op is ast.Div:
            return a / b
        return a**b
    except (ZeroDivisionError, OverflowError, ValueError) as exc:
        raise DrawError(f"arithmetic error: {exc}") from None


def _check_params(name: str, a: float, b: float) -> None:
    if not (math.isfinite(a) and math.isfinite(b)):
        raise DrawError(f"{name}() needs finite arguments, got {a:g}, {b:g}")
    if name in ("uniform", "integers") and not a < b:
        raise DrawError(f"{name}(a, b) needs a < b, got {a:g}, {b:g}")
    if name == "integers" and not (float(a).is_integer() and float(b).is_integer()):
        raise DrawError(f"integers(a, b) needs whole numbers, got {a:g}, {b:g}")
    if name == "loguniform" and not 0 < a < b:
        raise DrawError(f"loguniform(a, b) needs 0 < a < b, got {a:g}, {b:g}")
    if name == "normal" and b < 0:
        raise DrawError(f"normal(mu, sigma) needs sigma >= 0, got {b:g}")


def _draw(name: str, args: list[float], rng: np.random.Generator) -> float:
    if name == "choice":
        return args[int(rng.integers(len(args)))]
    _check_params(name, *args)
    a, b = args
    if name == "uniform":
        return float(rng.uniform(a, b))
    if name == "normal":
        return float(rng.normal(a, b))
    if name == "loguniform":
        return float(math.exp(rng.uniform(math.log(a), math.log(b))))
    return int(rng.integers(int(a), int(b)))


@dataclass(frozen=True)
class Distribution:
    """A parsed distribution string; see the module docstring for the grammar."""

    text: str
    tree: ast.Expression
    names: frozenset[str]

    @classmethod
    def parse(cls, text: Any) -> Distribution:
        if isinstance(text, bool) or not isinstance(text, (str, int, float)):
            raise DrawError("expected a distribution string such as 'uniform(0.7, 1.3)'")
        text = str(text)
        if len(text) > 500:
            raise DrawError("distribution string longer than 500 characters")
        try:
            tree = ast.parse(text, mode="eval")
        except SyntaxError as exc:
            raise DrawError(f"cannot parse '{text}': {exc.msg}") from None
        _check(tree)
        names = frozenset(n.id for n in ast.walk(tree) if isinstance(n, ast.Name) and n.id != "pi")
        return cls(text, tree, names)

    def sample(self, rng: np.random.Generator, value: float | None = None, truth: float | None = None) -> float | int:
        """One draw, with ``value`` and ``truth`` bound; distributions consume ``rng`` left to right."""
        env = {"value": value, "truth": truth}

        def ev(node: ast.AST) -> float:
            if isinstance(node, ast.Expression):
                return ev(node.body)
            if isinstance(node, ast.Constant):
                return node.value
            if isinstance(node, ast.Name):
                return math.pi if node.id == "pi" else env[node.id]
            if isinstance(node, ast.UnaryOp):
                v = ev(node.operand)
                return -v if isinstance(node.op, ast.USub) else v
            if isinstance(node, ast.BinOp):
                return _binop(type(node.op), ev(node.left), ev(node.right))
            return _draw(node.func.id, [ev(a) for a in node.args], rng)

        return ev(self.tree)

    def sample_formula(self, rng: np.random.Generator, formula: str) -> str:
        """A formula of t: this expression with ``value`` standing for ``formula`` and numbers drawn."""

        def render(node: ast.AST) -> str:
            if isinstance(node, ast.Expression):
                return render(node.body)
            if isinstance(node, ast.Constant):
                return _number_text(node.value)
            if isinstance(node, ast.Name):
                return f"({formula})" if node.id == "value" else "pi"
            if isinstance(node, ast.UnaryOp):
                return f"(-{render(node.operand)})" if isinstance(node.op, ast.USub) else render(node.operand)
            if isinstance(node, ast.BinOp):
                return f"({render(node.left)} {_BINOPS[type(node.op)]} {render(node.right)})"
            return _number_text(self.sample_call(node, rng))

        return render(self.tree)

    def sample_call(self, node: ast.Call, rng: np.random.Generator) -> float | int:
        return Distribution(ast.unparse(node), ast.Expression(node), frozenset()).sample(rng)


# ----------------------------------------------------------------------------- targets


@dataclass(frozen=True)
class Target:
    """A config field a draw writes: its dotted path, an optional element index, and its kind."""

    path: str
    index: int | None
    kind: str  # "number", "integer", "vector", "formula", "formulas", "unset"
    value: Any
    truth: Any = None


def _lookup(obj: Any, parts: list[str]) -> Any:
    for p in parts:
        if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
            names = [f.name for f in dataclasses.fields(obj) if f.name not in ("source", "raw", "lineage")]
            if p not in names:
                raise DrawError(f"no config field '{p}' here (allowed: {', '.join(names)})")
            obj = getattr(obj, p)
        elif isinstance(obj, dict):
            if p not in obj:
                raise DrawError(f"no config field '{p}' here (present: {', '.join(map(str, obj)) or 'none'})")
            obj = obj[p]
        else:
            raise DrawError(f"cannot go into '{p}': the field above it is not a section")
    return obj


def _is_num(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _is_formula(v: Any) -> bool:
    if not isinstance(v, str):
        return False
    try:
        Formula(v)
    except FormulaError:
        return False
    return True


def _kind(v: Any) -> str:
    if v is None:
        return "unset"
    if isinstance(v, int) and not isinstance(v, bool):
        return "integer"
    if _is_num(v):
        return "number"
    if isinstance(v, list) and v and all(_is_num(x) for x in v):
        return "vector"
    if _is_formula(v):
        return "formula"
    if isinstance(v, list) and v and all(_is_formula(x) for x in v):
        return "formulas"
    raise DrawError(f"holds {v!r}: only numbers, lists of numbers and formulas of t can be drawn")


def resolve_target(scenario: Any, key: str, dist: Distribution) -> Target:
    """Where ``key`` points in the validated scenario, and whether ``dist`` can be drawn there."""
    if not isinstance(key, str) or not _PATH.match(key):
        raise DrawError("a target must be a dotted config path such as plant.nominal.m1 or simulation.q0[1]")
    index = None
    if key.endswith("]"):
        key, idx = key[:-1].split("[")
        index = int(idx)
    parts = key.split(".")
    if parts[0] == "montecarlo":
        raise DrawError("the montecarlo section itself cannot be drawn")
    value = _lookup(scenario, parts)
    kind = _kind(value)
    if index is not None:
        if kind not in ("vector", "formulas"):
            raise DrawError("an element index [i] needs a list field")
        if index >= len(value):
            raise DrawError(f"index {index} is out of range (the list has {len(value)} elements)")
        value = value[index]
        kind = "number" if kind == "vector" else "formula"
    truth = None
    if "truth" in dist.names:
        if parts[:2] != ["plant", "nominal"] or len(parts) < 3:
            raise DrawError("'truth' is defined only for plant.nominal.* fields")
        try:
            truth = _lookup(scenario, ["plant", "truth", *parts[2:]])
        except DrawError:
            raise DrawError(f"'truth' needs plant.truth.{'.'.join(parts[2:])}, which is not in the config") from None
        if index is not None:
            truth = truth[index] if isinstance(truth, list) and index < len(truth) else None
        if _kind(truth) not in ("number", "integer", "vector") or (_kind(truth) == "vector") != (kind == "vector"):
            raise DrawError(f"'truth' (plant.truth.{'.'.join(parts[2:])}) must be a number like the field")
    if kind in ("formula", "formulas") and "truth" in dist.names:
        raise DrawError("'truth' cannot be used on a formula")
    if kind in ("formula", "formulas") and _value_in_call(dist.tree):
        raise DrawError("on a formula, 'value' (the formula) cannot be a distribution's argument")
    if kind == "unset" and dist.names:
        raise DrawError("the field is not set in the config, so 'value'/'truth' mean nothing here")
    return Target(key, index, kind, value, truth)


def _value_in_call(tree: ast.AST) -> bool:
    return any(
        isinstance(n, ast.Name) and n.id == "value" for c in ast.walk(tree) if isinstance(c, ast.Call) for n in ast.walk(c)
    )


def _number_text(v: float | int) -> str:
    """A number as YAML 1.1 reads it back exactly (repr, with a dot before any exponent)."""
    if isinstance(v, (int, np.integer)) and not isinstance(v, bool):
        return str(int(v))
    text = repr(float(v))
    if "e" in text and "." not in text:
        text = text.replace("e", ".0e")
    return text


def _finite(v: float | int, key: str) -> float | int:
    if not math.isfinite(v):
        raise DrawError(f"{key}: the draw gave {v}")
    return v


def _one(t: Target, dist: Distribution, rng: np.random.Generator, value: Any, truth: Any, key: str) -> Any:
    if t.kind in ("formula", "formulas"):
        return dist.sample_formula(rng, value)
    v = _finite(dist.sample(rng, value, truth), key)
    if t.kind == "integer":
        if not float(v).is_integer():
            raise DrawError(f"{key}: the field takes an integer, the draw gave {v!r}")
        return int(v)
    return float(v)


def draw_overrides(scenario: Any, draws: dict[str, str], seed: int) -> list[str]:
    """The ``field=value`` overrides of one sample: every draw in order, from ``default_rng(seed)``.

    Raises DrawError (a bad draw: a distribution's parameters out of range, a non-finite or
    non-integer result) naming the target.
    """
    rng = np.random.default_rng(seed)
    values: dict[str, Any] = {}
    for key, text in draws.items():
        dist = Distribution.parse(text)
        t = resolve_target(scenario, key, dist)
        try:
            if t.index is not None:
                full = list(values.get(t.path, _lookup(scenario, t.path.split("."))))
                full[t.index] = _one(t, dist, rng, t.value, t.truth, key)
                values[t.path] = full
            elif t.kind in ("vector", "formulas"):
                truths = t.truth if isinstance(t.truth, list) else [t.truth] * len(t.value)
                kind = "number" if t.kind == "vector" else "formula"
                el = dataclasses.replace(t, kind=kind)
                values[t.path] = [_one(el, dist, rng, v, tr, key) for v, tr in zip(t.value, truths, strict=True)]
            else:
                values[t.path] = _one(t, dist, rng, t.value, t.truth, key)
        except DrawError as exc:
            msg = str(exc)
            raise DrawError(msg if msg.startswith(key) else f"{key}: {msg}") from None
    return [f"{path}={_yaml_text(v)}" for path, v in values.items()]


def _yaml_text(v: Any) -> str:
    if isinstance(v, list):
        return "[" + ", ".join(_yaml_text(x) for x in v) + "]"
    if isinstance(v, str):
        return json.dumps(v)
    return _number_text(v)


def flatten(draws: Any, prefix: str = "") -> dict[str, Any]:
    """A nested or dotted mapping of targets -> distributions as one flat ``{dotted.path: text}``."""
    out: dict[str, Any] = {}
    for k, v in draws.items():
        key = f"{prefix}.{k}" if prefix else str(k)
        if isinstance(v, dict):
            out.update(flatten(v, key))
        else:
            out[key] = v
    return out


def validate_draws(scenario: Any, source: str) -> None:
    """Parse every ``montecarlo.draw`` entry and resolve its target once, at config load.

    Raises ConfigError naming the file and the field ``montecarlo.draw.<target>``.
    """
    from ..errors import ConfigError

    for key, text in flatten(scenario.montecarlo.draw).items():
        try:
            resolve_target(scenario, key, Distribution.parse(text))
        except DrawError as exc:
            raise ConfigError(source, f"montecarlo.draw.{key}", str(exc)) from None
