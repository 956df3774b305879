"""Field checks and the physical/numerical ranges a scenario accepts (SI units).

A dataclass field declares its check as ``field(metadata=check(within(lo, hi)))``; the converter
(:mod:`gpnft.config.convert`) calls it and reports its ``allowed`` text, the schema exports its
``json_schema``.
"""

from __future__ import annotations

from typing import Any


def positive(v: Any) -> str | None:
    vals = v if isinstance(v, list) else [v]
    return None if all(x > 0 for x in vals) else "must be > 0"


def nonneg(v: Any) -> str | None:
    vals = v if isinstance(v, list) else [v]
    return None if all(x >= 0 for x in vals) else "must be >= 0"


def check(fn):
    return {"check": fn}


def format_number(x: float) -> str:
    """A number for messages: 1e6, 1e-6, 0.5, 20 (integers in full)."""
    if isinstance(x, int):
        return str(x)
    return f"{x:g}".replace("e+0", "e").replace("e+", "e").replace("e-0", "e-")


def within(lo: float, hi: float, lo_open: bool = True) -> Any:
    """A check that every value lies in (lo, hi] (or [lo, hi] with ``lo_open=False``)."""
    text = f"{'(' if lo_open else '['}{format_number(lo)}, {format_number(hi)}]"

    def check(v: Any) -> str | None:
        vals = v if isinstance(v, list) else [v]
        flat = [x for row in vals for x in (row if isinstance(row, list) else [row])]
        ok = all((x > lo if lo_open else x >= lo) and x <= hi for x in flat)
        return None if ok else f"must be in {text}"

    check.allowed = f"must be in {text}"
    check.json_schema = {"exclusiveMinimum" if lo_open else "minimum": lo, "maximum": hi}  # for gpnft.config.schema
    return check


def magnitude(hi: float) -> Any:
    """A check that every value (of a number, list or list of lists) lies in [-hi, hi]."""

    def check(v: Any) -> str | None:
        vals = v if isinstance(v, list) else [v]
        flat = [x for row in vals for x in (row if isinstance(row, list) else [row])]
        return None if all(abs(x) <= hi for x in flat) else f"must be in [-{format_number(hi)}, {format_number(hi)}]"

    check.allowed = f"must be in [-{format_number(hi)}, {format_number(hi)}]"
    check.json_schema = {"minimum": -hi, "maximum": hi}
    return check


# Physical and numerical ranges accepted at load (SI units). Wide enough for any sensible robot or
# spacecraft, narrow enough that MuJoCo and numpy never see overflowing or meaningless values.
MAX_ABS_NUMBER = 1e12  # any number in a scenario
MASS_RANGE = (1e-3, 1e6)  # kg, closed
LENGTH_RANGE = (1e-3, 100.0)  # m, closed
DT_RANGE = (1e-6, 1.0)  # s, closed
MAX_DURATION = 1e6  # s
MAX_STEPS = 10_000_000  # duration / dt: memory grows with it (about 1 kB per step for 7 joints)
MAX_STATE = 1e6  # |q0|, |q0'| (rad, m, rad/s, m/s)
MAX_ACTUATOR_LIMIT = 1e9  # N or N m
MAX_PASSIVE = 1e6  # joint damping (N m s/rad) and friction loss (N m) added to an MJCF
SCALE_RANGE = (1e-3, 1e3)  # nominal mass/inertia scales of an MJCF, closed
MAX_SAMPLES = 1_000_000  # collect.samples
MAX_GP_POINTS = 20_000  # gp.max_points: exact GP training holds an N x N matrix
MAX_SEED = 2**32 - 1  # scikit-learn's random_state limit
