"""Build gp-nfttsm's compensator from the scenario's ``gp`` section: exact, sparse, online."""

from __future__ import annotations

from pathlib import Path

from ..config import Scenario
from ..errors import DataError


def load_model(path: str | Path):
    """A model file of any kind: exact (gpnft-gp/1), sparse or online, by its ``format``."""
    from .exact import load_gp
    from .io import FILE_KINDS, FORMAT, load_npz
    from .online import ONLINE_FORMAT, load_online
    from .sparse import SPARSE_FORMAT, load_sparse

    meta = load_npz(path, {})[1]
    fmt = meta.get("format")
    loaders = {FORMAT: load_gp, SPARSE_FORMAT: load_sparse, ONLINE_FORMAT: load_online}
    if fmt not in loaders:
        what = "a gpnft dataset" if meta.get("kind") == FILE_KINDS["dataset"][1] else f"format {fmt!r}"
        raise DataError(f"{path}: not a gpnft model ({what}; expected format one of {', '.join(loaders)})")
    return loaders[fmt](path)


def make_compensator(scenario: Scenario, model_path, controller: str = "gp-nfttsm"):
    """The GP estimate of ``controller`` (gp-nfttsm, ...): the scenario's GP method (gpnft/gp/methods.py) on a model.

    ``model_path``: a model file, a loaded model (GPModel, SparseGP, OnlineGP) or None. A saved
    online GP continues learning from its saved state, whatever ``gp.method`` says.
    """
    from . import methods
    from .online import OnlineGP

    model = None
    if model_path is not None:
        given = not isinstance(model_path, (str, Path))  # a model object (Python API), not a file
        model = model_path if given else load_model(model_path)
        if given:
            model_path = "the model"
        if isinstance(model, OnlineGP):
            if model.prior is not None:
                model.prior.check_compatible(scenario, str(model_path))
            model.variance_every = scenario.gp.variance_every
            return model
        model.check_compatible(scenario, str(model_path))
    return methods.build(scenario, model, controller)
