"""Shared pieces of the property-based tests: bounded settings and hostile values."""

from __future__ import annotations

import copy
import functools
import tempfile
from pathlib import Path

from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

from gpnft.config import read_raw as _read_raw

ROOT = Path(__file__).resolve().parent.parent
CONFIGS = ROOT / "configs"


def bounded(max_examples: int) -> settings:
    """Deterministic (derandomize), no example database in the repository, no per-example deadline."""
    return settings(
        max_examples=max_examples,
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    )


@functools.cache
def _resolved(name: str) -> dict:
    data, _ = _read_raw(CONFIGS / f"{name}.yaml")
    data.pop("extends", None)
    plant = data.get("plant", {})
    if plant.get("kind") == "mjcf":
        plant["model"] = str((ROOT / "models" / plant["model"]).resolve())
    return data


def resolved(name: str) -> dict:
    """A shipped scenario as one mapping: ``extends`` merged, the MJCF path made absolute, so a
    mutated copy can be written anywhere (a fresh copy each call)."""
    return copy.deepcopy(_resolved(name))


def fresh_dir(base: Path) -> Path:
    """A new empty folder per example (hypothesis reuses the test's fixtures across examples)."""
    return Path(tempfile.mkdtemp(dir=base))


HOSTILE_FORMULAS = [
    "__import__('os').system('echo pwned')",
    "open('x').read()",
    "t.__class__",
    "t**t",
    "1/(t - 0.01)",
    "exp(1000*t)",
    "sqrt(-1 - t)",
    "1e308*1e308",
    "(" * 80 + "t" + ")" * 80,
    "sin(" * 40 + "t" + ")" * 40,
    "*".join(["cos(t)"] * 60),
    "-" * 400 + "t",
    "9" * 400,
    "t" * 3000,
    "",
    "nan",
    "lambda: 0",
    "[1, 2]",
    "0.0*t + 1",
]

EXTREME_NUMBERS = [0, -1, 1, -0.0, 1e308, -1e308, 1e-308, 5e-324, 10**400, 2**63, -(2**63) - 1, 1e12, 1e13, 1e-6, 1e-7]

leaf_values = st.one_of(
    st.sampled_from(EXTREME_NUMBERS),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.booleans(),
    st.none(),
    st.text(max_size=20),
    st.sampled_from(HOSTILE_FORMULAS),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=9),
    st.lists(st.sampled_from(EXTREME_NUMBERS), max_size=4),
    st.just({}),
    st.just([]),
    st.dictionaries(st.text(max_size=5), st.integers(), max_size=3),
)


def paths_of(data, prefix=()) -> list[tuple]:
    """Every key path of a nested mapping (sections and leaves; list items by index)."""
    out = []
    if isinstance(data, dict):
        for k, v in data.items():
            out.append((*prefix, k))
            out += paths_of(v, (*prefix, k))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            out.append((*prefix, i))
            out += paths_of(v, (*prefix, i))
    return out


@st.composite
def mutated_scenario(draw, names=("arm", "rendezvous", "arm_load", "arm7")) -> tuple[str, dict]:
    """A shipped scenario with 1-3 mutations: a field deleted, set to a hostile value, or an
    unknown field added."""
    name = draw(st.sampled_from(names))
    data = resolved(name)
    for _ in range(draw(st.integers(1, 3))):
        paths = paths_of(data)
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        node = data
        for key in path[:-1]:
            node = node[key]
        kind = draw(st.sampled_from(["set", "set", "set", "delete", "unknown"]))
        if kind == "delete":
            del node[path[-1]]
        elif kind == "unknown" and isinstance(node, dict):
            node[draw(st.text(min_size=1, max_size=8))] = draw(leaf_values)
        else:
            node[path[-1]] = draw(leaf_values)
    return name, data
