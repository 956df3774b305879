"""gpnft: GP-compensated non-singular fixed-time terminal sliding-mode control in MuJoCo.

The Python API (see ``gpnft.api`` and docs/api.md) is available from the package itself::

    import gpnft
    sc = gpnft.load_scenario("arm", {"simulation.duration": 2.0})
    result = gpnft.run(sc, "nfttsm")

Names are imported on first use, so ``import gpnft`` (and the CLI) start fast. The package's
layers are its subpackages (docs/architecture.md): ``config`` -> ``plants``, ``controllers``, ``gp``
-> ``sim`` -> ``studies`` -> ``api``/``cli``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .versions import __version__

_API = (
    "load_scenario",
    "scenario_from_dict",
    "build_plant",
    "make_controller",
    "simulate",
    "compute_metrics",
    "run",
    "compare",
    "collect",
    "train",
    "load_dataset",
    "save_dataset",
    "load_model",
    "save_model",
    "write_metrics",
    "write_recording",
    "one_blas_thread",
)
_TYPES = {
    "Scenario": "config",
    "Plant": "plants.base",
    "Rollout": "sim.loop",
    "RunResult": "sim.runner",
    "Controller": "controllers.base",
    "StepInput": "controllers.base",
    "CONTROLLER_NAMES": "controllers",
    "Dataset": "gp.dataset",
    "GPModel": "gp.exact",
    "GpnftError": "errors",
    "ConfigError": "errors",
    "DataError": "errors",
    "ModelError": "errors",
}
__all__ = [
    "__version__",
    "load_scenario",
    "scenario_from_dict",
    "build_plant",
    "make_controller",
    "simulate",
    "compute_metrics",
    "run",
    "compare",
    "collect",
    "train",
    "load_dataset",
    "save_dataset",
    "load_model",
    "save_model",
    "write_metrics",
    "write_recording",
    "one_blas_thread",
    "Scenario",
    "Plant",
    "Rollout",
    "RunResult",
    "Controller",
    "StepInput",
    "CONTROLLER_NAMES",
    "Dataset",
    "GPModel",
    "GpnftError",
    "ConfigError",
    "DataError",
    "ModelError",
]

if TYPE_CHECKING:
    from .api import (
        build_plant,
        collect,
        compare,
        compute_metrics,
        load_dataset,
        load_model,
        load_scenario,
        make_controller,
        run,
        save_dataset,
        save_model,
        scenario_from_dict,
        simulate,
        train,
        write_metrics,
        write_recording,
    )
    from .config import Scenario
    from .controllers import CONTROLLER_NAMES
    from .controllers.base import Controller, StepInput
    from .errors import ConfigError, DataError, GpnftError, ModelError
    from .gp.dataset import Dataset
    from .gp.exact import GPModel
    from .plants.base import Plant
    from .sim.loop import Rollout
    from .sim.runner import RunResult


def __getattr__(name: str) -> Any:
    import importlib

    if name in _API:
        return getattr(importlib.import_module(".api", __name__), name)
    if name in _TYPES:
        return getattr(importlib.import_module(f".{_TYPES[name]}", __name__), name)
    raise AttributeError(f"module 'gpnft' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
