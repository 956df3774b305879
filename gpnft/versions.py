"""Versions of gpnft and the libraries that shape its results, for metrics files and recordings."""

from __future__ import annotations

import platform
from functools import cache
from importlib import metadata

# distribution names whose versions are recorded beside every result
DISTRIBUTIONS = ("mujoco", "numpy", "scipy", "scikit-learn", "rerun-sdk", "numba")


@cache  # installed versions do not change while a process runs (a lookup costs ~30 ms)
def installed_version(dist: str) -> str:
    """The installed distribution's version, or "not installed"."""
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "not installed"


def versions() -> dict[str, str]:
    """``{"gpnft": ..., "mujoco": ..., ..., "python": ..., "kernels": ...}``; read from the installed
    metadata (no imports). ``kernels``: "compiled" when the per-step kernels run (gpnft/kernels), else "numpy"."""
    from . import __version__
    from .kernels.jit import enabled

    return {
        "gpnft": __version__,
        **{d: installed_version(d) for d in DISTRIBUTIONS},
        "python": platform.python_version(),
        "kernels": "compiled" if enabled() else "numpy",
    }
