"""Build gp-nfttsm's compensator from the scenario's ``gp`` section: exact, sparse, online."""

from __future__ import annotations

from pathlib import Path

from ..config import Scenario
from ..errors import DataError, GpnftError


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
    """``gp.method`` exact | sparse (``gp.size`` = M) and ``gp.online``; see docs/gp-speed.md.

    ``model_path``: a model file, a loaded model (GPModel, SparseGP, OnlineGP) or None.

    Online with a model uses the model's sparse posterior (M = ``gp.size``) as prior; online
    without one is a cold start.
    """
    from .exact import GPModel
    from .online import OnlineGP
    from .sparse import SparseGP

    g = scenario.gp
    model = None
    if model_path is not None:
        given = not isinstance(model_path, (str, Path))  # a model object (Python API), not a file
        model = model_path if given else load_model(model_path)
        if given:
            model_path = "the model"
        if isinstance(model, OnlineGP):
            if model.prior is not None:
                model.prior.check_compatible(scenario, str(model_path))
            model.variance_every = g.variance_every
            return model
        model.check_compatible(scenario, str(model_path))
    elif not g.online:
        raise GpnftError(f"controller '{controller}' needs a trained model: pass --model MODEL.npz (or set gp.online: true)")
    if g.online:
        prior = SparseGP.from_exact(model, g.size) if isinstance(model, GPModel) else model
        comp = OnlineGP(
            prior,
            g.features,
            scenario.axes,
            g.phase_periods,
            budget=g.budget,
            forgetting=g.forgetting,
            signal_std=g.online_signal_std,
            noise_std=g.online_noise_std,
            length_scale=g.online_length_scale,
            cold_length_scale=g.cold_length_scale,
            seed=g.seed,
            capacity=scenario.steps,
            source=scenario.source,
        )
    elif g.method == "sparse" and isinstance(model, GPModel):
        comp = SparseGP.from_exact(model, g.size)
    else:
        comp = model
    comp.variance_every = g.variance_every
    return comp
