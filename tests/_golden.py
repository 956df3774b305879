"""Stored references (golden files) compared bit for bit only in the environment that reproduces them.

Every golden file has a sidecar ``<name>.env.json`` holding the environment in which it is reproduced
bit for bit: the versions of the libraries that shape the numbers (mujoco, numpy, scipy, scikit-learn,
numba, llvmlite), Python's minor version, the machine and the BLAS libraries loaded (OpenBLAS picks its
kernels by CPU). In that environment a check is exact. In any other one (a newcomer's
``pip install -e ".[test]"`` picks the newest versions the pins allow, e.g. mujoco 4.2 where
constraints.txt has 4.0.1) it compares within a tolerance derived from a *measured* cross-version
difference (see each test's constant and docs/testing.md, "Golden files"), and says so with a
:class:`GoldenToleranceWarning` in the test run's warnings summary. Regenerate the sidecar with the
reference: ``python -m tests._golden PATH`` in the environment that wrote or verified it.
"""

from __future__ import annotations

import json
import platform
import sys
import warnings
from collections.abc import Iterable, Mapping
from pathlib import Path

import numpy as np

from gpnft.versions import installed_version

LIBRARIES = ("mujoco", "numpy", "scipy", "scikit-learn", "numba", "llvmlite")


class GoldenToleranceWarning(UserWarning):
    """A golden check ran within its measured tolerance instead of bit for bit (another environment)."""


def environment() -> dict[str, str]:
    """What decides whether a stored float array is reproduced bit for bit."""
    import scipy.linalg  # noqa: F401 - loads scipy's BLAS, so threadpoolctl sees it
    from threadpoolctl import threadpool_info

    blas = sorted(
        f"{i.get('internal_api')} {i.get('version')} {i.get('architecture')}"
        for i in threadpool_info()
        if i.get("user_api") == "blas"
    )
    return {
        **{d: installed_version(d) for d in LIBRARIES},
        "python": ".".join(platform.python_version_tuple()[:2]),
        "machine": f"{platform.system()} {platform.machine()}",
        "blas": "; ".join(blas),
    }


def sidecar(reference: Path) -> Path:
    reference = Path(reference)
    return reference.with_name(f"{reference.name.split('.')[0]}.env.json")


def reference_environment(reference: Path) -> dict[str, str]:
    """The environment the sidecar of ``reference`` records (empty if it has none: never bit for bit)."""
    path = sidecar(reference)
    if not path.exists():
        return {}
    return json.loads(path.read_text())["environment"]


def differences(here: Mapping[str, str], there: Mapping[str, str]) -> list[str]:
    """``["mujoco 4.2.0 (reference: 4.0.1)", ...]``; empty when every recorded entry matches."""
    keys = sorted(set(here) | set(there))
    return [f"{k} {here.get(k, '-')} (reference: {there.get(k, '-')})" for k in keys if here.get(k) != there.get(k)]


def exact_here(reference: Path, what: str) -> bool:
    """True when this environment is the one that reproduces ``reference`` bit for bit; otherwise warns
    (one :class:`GoldenToleranceWarning` naming what differs) and returns False."""
    diff = differences(environment(), reference_environment(reference))
    if diff:
        warnings.warn(
            GoldenToleranceWarning(
                f"{what}: compared within its measured cross-version tolerance, not bit for bit: "
                f"this environment differs from the reference's ({'; '.join(diff)})"
            ),
            stacklevel=2,
        )
    return not diff


def array_differences(
    ref: Mapping, new: Mapping, keys: Iterable[str], exact: bool, rtol: Mapping[str, float] | float
) -> list[str]:
    """Keys whose arrays differ: bit for bit (NaN where NaN) when ``exact``, else NaN where NaN, same
    shape and dtype, and max |new - ref| <= rtol * max |ref| (the array's scale; rtol per key prefix)."""
    bad = []
    for k in keys:
        a, b = np.asarray(ref[k]), np.asarray(new[k])
        if exact or a.dtype.kind not in "fc":
            if a.shape != b.shape or not np.array_equal(a, b, equal_nan=a.dtype.kind in "fc"):
                bad.append(k)
            continue
        tol = rtol if isinstance(rtol, float) else next(v for p, v in rtol.items() if k.startswith(p) or p == "")
        if a.shape != b.shape or b.dtype != a.dtype or not np.array_equal(np.isnan(a), np.isnan(b)):
            bad.append(k)
            continue
        fin, inf = np.isfinite(a), np.isinf(a)
        if not (np.array_equal(inf, np.isinf(b)) and np.array_equal(a[inf], b[inf])):  # +-inf in the same places
            bad.append(k)
            continue
        if fin.any():
            scale = float(np.max(np.abs(a[fin])))
            err = float(np.max(np.abs(a[fin] - b[fin])))
            if not err <= tol * scale:
                bad.append(f"{k} (max |diff| {err:.3g} > {tol:g} x {scale:.3g})")
    return bad


def printed_match(ref: str, new: str, exact: bool) -> bool:
    """A number stored as printed (``f"{x:.6g}"``): the same text when ``exact``, else within one unit of
    the reference's last printed digit (non-numbers and non-finite values: the same text)."""
    if exact or ref == new:
        return ref == new
    try:
        a, b = float(ref), float(new)
    except ValueError:
        return False
    if not (np.isfinite(a) and np.isfinite(b)):
        return False
    digits = len(ref.lower().split("e")[0].replace("-", "").replace(".", "").lstrip("0")) or 1
    unit = 10.0 ** (np.floor(np.log10(abs(a))) - digits + 1) if a != 0 else 0.0
    return abs(a - b) <= unit * (1 + 1e-9)


def write_sidecar(reference: Path, note: str) -> Path:
    path = sidecar(reference)
    path.write_text(json.dumps({"note": note, "environment": environment()}, indent=1) + "\n")
    return path


if __name__ == "__main__":  # python -m tests._golden REFERENCE [NOTE]: record this environment beside it
    ref = Path(sys.argv[1])
    print(write_sidecar(ref, sys.argv[2] if len(sys.argv) > 2 else "reproduced bit for bit in this environment"))
