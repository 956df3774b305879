"""A GP model of any method: a file read by its ``format``, a model written by its method, and the GP model a
run's estimator uses (the scenario's ``gp`` section on a trained model). All three look the method up in
the registry (gpnft/gp/methods.py); none lists the methods."""

from __future__ import annotations

from pathlib import Path

from ..config import Scenario
from ..errors import DataError, GpnftError
from . import methods
from .methods import GPModelProtocol


def load_model(path: str | Path) -> GPModelProtocol:
    """A model file of any registered method (exact ``gpnft-gp/1``, sparse, online, ...), by its ``format``."""
    from .io import FILE_KINDS, load_npz

    meta = load_npz(path, {})[1]
    fmt = meta.get("format")
    m = methods.for_format(fmt)
    if m is None:
        what = "a gpnft dataset" if meta.get("kind") == FILE_KINDS["dataset"][1] else f"format {fmt!r}"
        raise DataError(f"{path}: not a gpnft model ({what}; expected format one of {', '.join(methods.formats())})")
    return m.load(path)


def save_model(model: GPModelProtocol, path: str | Path) -> Path:
    """Write ``model`` with its method's saver (its file format); GpnftError if no method's model class it is."""
    m = methods.for_model(model)
    if m is None:
        raise GpnftError(f"save_model: not a gpnft GP model: {type(model).__name__}")
    return m.save(model, path)


def make_gp_model(scenario: Scenario, model_path, controller: str = "gp-nfttsm") -> GPModelProtocol:
    """The GP model of ``controller``'s estimator (gp-nfttsm, ...): the scenario's GP method on a model.

    ``model_path``: a model file, a loaded model (GPModel, SparseGP, OnlineGP, ...) or None. A model of a
    method that ``resumes`` (a saved online GP) continues from its saved state, whatever ``gp.method`` says.
    """
    model = None
    if model_path is not None:
        given = not isinstance(model_path, (str, Path))  # a model object (Python API), not a file
        model = model_path if given else load_model(model_path)
        if given:
            model_path = "the model"
        model.check_compatible(scenario, str(model_path))
        own = methods.for_model(model)
        if own is not None and own.resumes:
            model.variance_every = scenario.gp.variance_every
            return model
    return methods.build(scenario, model, controller)
