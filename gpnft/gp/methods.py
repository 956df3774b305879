"""The GP methods: what ``gp.method`` may be, what a method's model offers, and the registry.

A method registers itself beside its code (``register(GPMethod(...))`` at the end of
gpnft/gp/exact.py, sparse.py and online.py; a user's module or a test the same way): its name, the
``gp`` fields it reads, ``fit`` (its model for a run, from the trained exact GP or a model of its
own) and its model class, which satisfies :class:`GPModelProtocol` and so brings the file
``format``, ``save`` and ``load``. ``gpnft.load_model`` (a file's ``format`` to its method's
loader), ``gpnft.save_model`` (a model's class to its method's saver), the run's model
(gpnft/gp/models.py), data collection's GP rounds, ``gpnft schema`` (the ``gp.method`` enum), the
config check of ``gp.method`` (:func:`check_method`) and the table in docs/gp-speed.md
(tests/test_gp_methods.py) all read :data:`GP_METHODS` when asked. Its first read imports the
built-in methods' modules (:data:`BUILTIN_METHODS`), so the order is exact, sparse, online, then any
method registered later.
"""

from __future__ import annotations

import dataclasses
import importlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, Protocol

from ..config import Scenario
from ..config.registries import Catalogue
from ..controllers.estimators import StepGP
from ..errors import ConfigError, GpnftError
from .config import METHOD_SECTIONS, GPConfig


class GPModelProtocol(StepGP, Protocol):
    """What a GP method's model offers: the per-step protocol the loop calls (:class:`StepGP`:
    ``prepare``, ``predict_step``, ``after_step`` when it ``learns``, ``info``, ``series``), plus
    batch prediction, the compatibility check against a scenario and its file.

    Fitting is the method's (:attr:`GPMethod.fit`): every method is trained through ``gpnft.train``
    (the exact GP's hyperparameters by maximum likelihood, gpnft/gp/exact.py) and fits its own
    model on that one (the sparse posterior, the online GP's prior), or is that model (exact).
    """

    format: ClassVar[str]  # its file format, the ``format`` of the file's metadata (e.g. "gpnft-gp-sparse/1")
    meta: dict  # axes, features, phase_periods, scenario, ...

    def predict(self, Xq: Any, return_var: bool = True) -> tuple[Any, Any]:
        """Mean (m, n) and variance (m, n) of d at raw inputs (m, F), allocating (tests and reports)."""
        raise NotImplementedError

    def check_compatible(self, scenario: Scenario, path: str) -> None:
        """DataError unless the model fits the scenario's axes and GP inputs (``path`` names it)."""
        raise NotImplementedError

    def save(self, path: str | Path) -> Path:
        """Write the model as a pickle-free ``.npz`` with ``meta["format"] == format`` (atomically)."""
        raise NotImplementedError

    @classmethod
    def load(cls, path: str | Path) -> GPModelProtocol:
        """Read and validate a file of this format (one DataError line on any failure)."""
        raise NotImplementedError


@dataclass(frozen=True)
class GPMethod:
    """One ``gp.method``.

    ``fit(scenario, model) -> GPModelProtocol``: the method's model for a run, from a loaded model (the
    exact GPModel of ``gpnft train``, a model of this method, or None). ``model``: the class of the
    method's own model (its ``format``, ``save`` and ``load``). ``resumes``: a model of this method
    given to a run continues as itself whatever ``gp.method`` says (the online GP's learnt state).
    ``section``: a frozen dataclass of the method's own parameters, read as ``gp.<name>`` (optional in a
    scenario, None when absent; its ``check(source)`` runs with the gp section's rules), in the schema too.
    """

    name: str
    description: str
    fields: tuple[str, ...]  # the gp.* fields it reads beyond the offline GP's own
    fit: Callable[[Scenario, Any], GPModelProtocol]
    model: type
    needs_model: bool = True
    offline: str | None = None  # the method data collection's GP rounds use instead (None: this one)
    resumes: bool = False
    section: type | None = None  # its own parameters, a frozen dataclass read as gp.<name> (None: none)

    @property
    def format(self) -> str:
        return self.model.format

    def load(self, path: str | Path) -> GPModelProtocol:
        return self.model.load(path)

    def save(self, model: GPModelProtocol, path: str | Path) -> Path:
        return model.save(path)


BUILTIN_METHODS = "gpnft.gp.online"  # imports gpnft.gp.sparse, which imports gpnft.gp.exact: each registers at its end


class _Methods(Catalogue):
    """The GP-method registry: its first read imports the built-in methods' modules (:data:`BUILTIN_METHODS`).

    They are loaded here, in this layer, not by gpnft/catalogue.py: a method's module imports this one,
    and loading them while the catalogue is being imported would meet this module half-initialised.
    """

    def _load(self) -> dict[str, Any]:
        importlib.import_module(BUILTIN_METHODS)
        return self._items


GP_METHODS: Catalogue = _Methods("GP methods")  # name -> GPMethod, in registration order


def register(method: GPMethod) -> GPMethod:
    """Add a GP method (its module calls this at import); a format another method has is refused.

    A method from outside the package loads the built-ins first, so it comes after them (a built-in one
    registers while they load: each of exact, sparse, online imports the one before it).
    """
    if not method.model.__module__.startswith("gpnft."):
        GP_METHODS._load()
    if method.section is not None and method.name in {f.name for f in dataclasses.fields(GPConfig)}:
        raise GpnftError(f"GP method '{method.name}': its section would be gp.{method.name}, a field of the gp section")
    taken = [m.name for m in GP_METHODS._items.values() if method.format == m.format and m.name != method.name]
    if taken:
        raise GpnftError(f"GP method '{method.name}': format {method.format!r} is already method '{taken[0]}''s")
    GP_METHODS.register(method.name, method)
    METHOD_SECTIONS.pop(method.name, None)
    if method.section is not None:
        METHOD_SECTIONS[method.name] = method.section
    return method


def unregister(name: str) -> None:
    del GP_METHODS[name]
    METHOD_SECTIONS.pop(name, None)


def for_format(fmt: Any) -> GPMethod | None:
    """The method whose model files have format ``fmt``, or None."""
    return next((m for m in GP_METHODS.values() if m.format == fmt), None)


def for_model(model: Any) -> GPMethod | None:
    """The method whose model class ``model`` is an instance of, or None."""
    return next((m for m in GP_METHODS.values() if isinstance(model, m.model)), None)


def formats() -> list[str]:
    return [m.format for m in GP_METHODS.values()]


def annotate_schema(schema: dict) -> dict:
    """The scenario JSON Schema with ``gp.method``'s enum: the registry's names (the config layer,
    below this one, cannot list them)."""
    for name, d in schema.get("definitions", {}).items():
        if name.split(".")[0] == "GPConfig" and "method" in d.get("properties", {}):
            d["properties"]["method"].update(type="string", enum=list(GP_METHODS))
    return schema


def method_of(sc: Scenario) -> GPMethod:
    """The scenario's GP method (``gp.online: true`` is ``gp.method: online``); one-line ConfigError if unknown."""
    check_method(sc)
    return GP_METHODS["online" if sc.gp.online else sc.gp.method]


def check_method(sc: Scenario) -> None:
    if sc.gp.method not in GP_METHODS:
        raise ConfigError(sc.source, "gp.method", f"got '{sc.gp.method}', allowed: {', '.join(GP_METHODS)}")


def offline_predictor(sc: Scenario, model) -> GPModelProtocol:
    """The predictor of data collection's GP rounds: gp.method's (or its ``offline`` stand-in's) on ``model``,
    at the model's own variance schedule."""
    check_method(sc)
    m = GP_METHODS[sc.gp.method]
    return GP_METHODS[m.offline or m.name].fit(sc, model)


def build(sc: Scenario, model, controller: str = "gp-nfttsm") -> GPModelProtocol:
    """The GP model of ``controller``'s estimator for a scenario and a loaded model (or None)."""
    m = method_of(sc)
    if model is None and m.needs_model:
        raise GpnftError(f"controller '{controller}' needs a trained model: pass --model MODEL.npz (or set gp.online: true)")
    gp = m.fit(sc, model)
    gp.variance_every = sc.gp.variance_every
    return gp
