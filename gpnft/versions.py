"""Versions of gpnft and the libraries that shape its results, for metrics files and recordings."""

from __future__ import annotations

from functools import cache

__version__ = "0.1.0"  # the package's version: read by hatch (pyproject.toml) and re-exported as gpnft.__version__

# distribution names whose versions are recorded beside every result
DISTRIBUTIONS = ("mujoco", "numpy", "scipy", "scikit-learn", "rerun-sdk", "numba")


@cache  # installed versions do not change while a process runs (a lookup costs ~30 ms)
def installed_version(dist: str) -> str:
    """The installed distribution's version, or "not installed"."""
    from importlib import metadata  # here, so ``import gpnft`` (which reads __version__) stays fast

    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return "not installed"


def versions() -> dict[str, str]:
    """``{"gpnft": ..., "mujoco": ..., ..., "python": ..., "kernels": ...}``; read from the installed
    metadata (no imports). ``kernels``: "compiled" when the per-step kernels run (gpnft/kernels), else "numpy"."""
    import platform

    from .kernels.jit import enabled

    return {
        "gpnft": __version__,
        **{d: installed_version(d) for d in DISTRIBUTIONS},
        "python": platform.python_version(),
        "kernels": "compiled" if enabled() else "numpy",
    }
