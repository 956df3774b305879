"""Safe formula strings of time for u_d(t), q_d(t) and payload masses.

A formula is parsed with :mod:`ast` against a whitelist (numbers, ``t``, ``pi``, ``e``,
``+ - * / **``, and the functions in :data:`FUNCTIONS`) and compiled into a small tree that is
evaluated with numpy over whole time grids. Nothing is ever passed to ``eval``. The tree can
be differentiated symbolically, which gives exact q_d'(t) and q_d''(t).
"""

from __future__ import annotations

import ast
import math
from dataclasses import dataclass

import numpy as np

FUNCTIONS = ("sin", "cos", "exp", "tanh", "sign", "abs", "sqrt")
CONSTANTS = {"pi": math.pi, "e": math.e}
MAX_LENGTH = 2000  # characters
MAX_DEPTH = 100  # nesting levels of the parsed formula (a sum of k terms nests k deep)
MAX_TREE_DEPTH = 300  # nesting levels of either derivative (bounds the recursion of evaluation)
MAX_TERMS = 20_000  # evaluated nodes of the formula or of either derivative (bounds the cost of a grid evaluation)


class FormulaError(ValueError):
    """The formula uses something outside the whitelist or is malformed."""


@dataclass(frozen=True)
class Node:
    op: str  # "const", "t", "add", "sub", "mul", "div", "pow", "neg", or a function name
    args: tuple = ()
    value: float = 0.0


ZERO = Node("const", value=0.0)
ONE = Node("const", value=1.0)


def _const(v: float) -> Node:
    return Node("const", value=float(v))


def _is_const(n: Node, v: float | None = None) -> bool:
    return n.op == "const" and (v is None or n.value == v)


def _add(a: Node, b: Node) -> Node:
    if _is_const(a, 0.0):
        return b
    if _is_const(b, 0.0):
        return a
    if _is_const(a) and _is_const(b):
        return _const(a.value + b.value)
    return Node("add", (a, b))


def _sub(a: Node, b: Node) -> Node:
    if _is_const(b, 0.0):
        return a
    if _is_const(a) and _is_const(b):
        return _const(a.value - b.value)
    return Node("sub", (a, b))


def _mul(a: Node, b: Node) -> Node:
    if _is_const(a, 0.0) or _is_const(b, 0.0):
        return ZERO
    if _is_const(a, 1.0):
        return b
    if _is_const(b, 1.0):
        return a
    if _is_const(a) and _is_const(b):
        return _const(a.value * b.value)
    return Node("mul", (a, b))


def _div(a: Node, b: Node) -> Node:
    if _is_const(a, 0.0):
        return ZERO
    if _is_const(b, 1.0):
        return a
    return Node("div", (a, b))


def _neg(a: Node) -> Node:
    if _is_const(a):
        return _const(-a.value)
    return Node("neg", (a,))


_BINOPS = {ast.Add: "add", ast.Sub: "sub", ast.Mult: "mul", ast.Div: "div", ast.Pow: "pow"}


def _build(node: ast.AST, names: dict[str, float] | None = None) -> Node:
    if isinstance(node, ast.Expression):
        return _build(node.body, names)
    if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
        try:
            value = float(node.value)  # an integer literal beyond 1.8e308 overflows here
        except OverflowError:
            value = math.inf
        if not abs(value) < math.inf:
            raise FormulaError("a number in the formula is too large")
        return _const(value)
    if isinstance(node, ast.Name):
        if node.id == "t":
            return Node("t")
        if node.id in CONSTANTS:
            return _const(CONSTANTS[node.id])
        if names and node.id in names:
            return _const(names[node.id])
        allowed = ", ".join(["t", "pi", "e", *(names or {})])
        raise FormulaError(f"unknown name '{node.id}' (allowed: {allowed})")
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        inner = _build(node.operand, names)
        return _neg(inner) if isinstance(node.op, ast.USub) else inner
    if isinstance(node, ast.BinOp) and type(node.op) in _BINOPS:
        a, b = _build(node.left, names), _build(node.right, names)
        op = _BINOPS[type(node.op)]
        if op == "pow":
            if not _is_const(b):
                raise FormulaError("only constant exponents are allowed in '**'")
            return Node("pow", (a, b))
        return {"add": _add, "sub": _sub, "mul": _mul, "div": _div}[op](a, b)
    if isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
            name = getattr(node.func, "id", "?")
            raise FormulaError(f"function '{name}' is not allowed (allowed: {', '.join(FUNCTIONS)})")
        if len(node.args) != 1 or node.keywords:
            raise FormulaError(f"{node.func.id}() takes exactly one argument")
        return Node(node.func.id, (_build(node.args[0], names),))
    raise FormulaError(f"'{ast.unparse(node)}' is not allowed in a formula")


def parse(text: str | float | int, names: dict[str, float] | None = None) -> Node:
    """Parse a formula of ``t`` (a number is a constant formula); ``names`` are extra constants."""
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        return _const(text)
    if not isinstance(text, str):
        raise FormulaError("expected a number or a formula string")
    if len(text) > MAX_LENGTH:
        raise FormulaError(f"formula longer than {MAX_LENGTH} characters")
    if "\x00" in text:  # ast.parse raises ValueError for it on some Python versions, SyntaxError on others
        raise FormulaError("a formula cannot contain NUL characters")
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError as exc:
        shown = text if len(text) <= 60 else text[:57] + "..."
        raise FormulaError(f"cannot parse '{shown}': {exc.msg}") from None
    except (RecursionError, MemoryError):
        raise FormulaError(f"formula nested more than {MAX_DEPTH} levels deep") from None
    if _ast_depth(tree) > MAX_DEPTH:
        raise FormulaError(f"formula nested more than {MAX_DEPTH} levels deep")
    return _build(tree, names)


def _ast_depth(tree: ast.AST) -> int:
    deepest, stack = 0, [(tree, 1)]
    while stack:
        node, depth = stack.pop()
        deepest = max(deepest, depth)
        if deepest > MAX_DEPTH:
            break
        stack.extend(
            (c, depth + 1) for c in ast.iter_child_nodes(node) if not isinstance(c, (ast.expr_context, ast.operator, ast.unaryop))
        )
    return deepest


def depth(n: Node) -> int:
    """Nesting depth of a tree, computed without recursion."""
    deepest, stack = 0, [(n, 1)]
    while stack:
        m, d = stack.pop()
        deepest = max(deepest, d)
        stack.extend((a, d + 1) for a in m.args)
    return deepest


def terms(n: Node, limit: int = MAX_TERMS) -> int:
    """The number of nodes an evaluation of ``n`` visits (shared subtrees counted each time),
    counted up to just past ``limit``."""
    memo: dict[int, int] = {}

    def count(m: Node) -> int:
        key = id(m)
        if key not in memo:
            total = 1
            for a in m.args:
                total += count(a)
                if total > limit:
                    break
            memo[key] = total
        return memo[key]

    return count(n)


def evaluate(n: Node, t: np.ndarray) -> np.ndarray:
    """Evaluate the tree over a time grid ``t`` (s); returns an array shaped like ``t``."""
    op = n.op
    if op == "const":
        return np.full_like(t, n.value, dtype=float)
    if op == "t":
        return np.asarray(t, dtype=float).copy()
    vals = tuple(map(evaluate, n.args, (t,) * len(n.args)))
    if op == "add":
        return vals[0] + vals[1]
    if op == "sub":
        return vals[0] - vals[1]
    if op == "mul":
        return vals[0] * vals[1]
    if op == "div":
        return vals[0] / vals[1]
    if op == "pow":
        return np.power(vals[0], n.args[1].value)
    if op == "neg":
        return -vals[0]
    if op == "abs":
        return np.abs(vals[0])
    return getattr(np, op)(vals[0])


def diff(n: Node) -> Node:
    """Symbolic derivative d/dt. ``sign`` and ``abs`` are differentiated almost everywhere."""
    op = n.op
    if op == "const":
        return ZERO
    if op == "t":
        return ONE
    a = n.args[0]
    if op == "add":
        return _add(diff(a), diff(n.args[1]))
    if op == "sub":
        return _sub(diff(a), diff(n.args[1]))
    if op == "mul":
        b = n.args[1]
        return _add(_mul(diff(a), b), _mul(a, diff(b)))
    if op == "div":
        b = n.args[1]
        return _div(_sub(_mul(diff(a), b), _mul(a, diff(b))), Node("pow", (b, _const(2.0))))
    if op == "pow":
        k = n.args[1].value
        if k == 0:
            return ZERO
        return _mul(_mul(_const(k), Node("pow", (a, _const(k - 1.0)))), diff(a))
    if op == "neg":
        return _neg(diff(a))
    da = diff(a)
    if _is_const(da, 0.0):
        return ZERO
    if op == "sin":
        return _mul(Node("cos", (a,)), da)
    if op == "cos":
        return _neg(_mul(Node("sin", (a,)), da))
    if op == "exp":
        return _mul(n, da)
    if op == "tanh":
        return _mul(_sub(ONE, Node("pow", (n, _const(2.0)))), da)
    if op == "sqrt":
        return _div(da, _mul(_const(2.0), n))
    if op == "abs":
        return _mul(Node("sign", (a,)), da)
    if op == "sign":
        return ZERO
    raise FormulaError(f"cannot differentiate '{op}'")


class Formula:
    """A parsed formula with cached first and second derivatives."""

    def __init__(self, text: str | float | int, names: dict[str, float] | None = None):
        self.text = str(text)
        self.node = parse(text, names)
        self.d1 = diff(self.node)
        too_complex = FormulaError(
            f"formula too complex: it or a derivative has more than {MAX_TERMS} terms or {MAX_TREE_DEPTH} levels"
        )
        if depth(self.d1) > MAX_TREE_DEPTH or terms(self.d1) > MAX_TERMS:
            raise too_complex
        self.d2 = diff(self.d1)
        if depth(self.d2) > MAX_TREE_DEPTH or terms(self.d2) > MAX_TERMS or terms(self.node) > MAX_TERMS:
            raise too_complex

    def __call__(self, t: np.ndarray) -> np.ndarray:
        """Values on the time grid ``t`` (s); overflow gives inf/NaN silently (callers check)."""
        with np.errstate(all="ignore"):
            return evaluate(self.node, np.asarray(t, dtype=float))

    def derivative(self, t: np.ndarray, order: int) -> np.ndarray:
        """The ``order``-th (0, 1, 2) time derivative on the grid ``t``."""
        node = (self.node, self.d1, self.d2)[order]
        with np.errstate(all="ignore"):
            return evaluate(node, np.asarray(t, dtype=float))
