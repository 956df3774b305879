"""The GP methods, declared once: what ``gp.method`` may be, which ``gp`` fields each reads, and how
``gp-nfttsm``'s compensator is built from a scenario and a trained model.

``make_compensator`` (gpnft/gp/compensator.py), data collection's GP rounds, the CLI's ``gpnft
schema`` (its ``gp.method`` enum), the config check of ``gp.method`` (:func:`check_method`) and
the table in docs/gp-speed.md (tests/test_gp_methods.py) all read :data:`GP_METHODS`. A new
method is its own module plus one :class:`GPMethod` entry here.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..config import Scenario
from ..errors import ConfigError, GpnftError


@dataclass(frozen=True)
class GPMethod:
    """One ``gp.method``: ``build(scenario, model) -> compensator`` (the Compensator protocol of
    gpnft/controllers/nfttsm.py); ``model`` is a loaded exact GPModel, a SparseGP, or None."""

    name: str
    description: str
    fields: tuple[str, ...]  # the gp.* fields it reads beyond the offline GP's own
    build: Callable[[Scenario, Any], Any]
    needs_model: bool = True
    offline: str | None = None  # the method data collection's GP rounds use instead (None: this one)


def _exact(sc: Scenario, model):
    return model


def _sparse(sc: Scenario, model):
    from .exact import GPModel
    from .sparse import SparseGP

    return SparseGP.from_exact(model, sc.gp.size) if isinstance(model, GPModel) else model


def _online(sc: Scenario, model):
    from .online import OnlineGP

    g = sc.gp
    prior = _sparse(sc, model) if model is not None else None
    return OnlineGP(
        prior,
        g.features,
        sc.axes,
        g.phase_periods,
        budget=g.budget,
        forgetting=g.forgetting,
        signal_std=g.online_signal_std,
        noise_std=g.online_noise_std,
        units=g.online_units,
        length_scale=g.online_length_scale,
        cold_length_scale=g.cold_length_scale,
        seed=g.seed,
        capacity=sc.steps,
        source=sc.source,
    )


GP_METHODS: dict[str, GPMethod] = {
    m.name: m
    for m in (
        GPMethod("exact", "the trained GP itself: O(N) mean, O(N^2) variance per step (the paper's predictor)", (), _exact),
        GPMethod(
            "sparse",
            "VFE/DTC predictor with at most gp.size inducing points per output: O(M F + M^2) per step",
            ("size",),
            _sparse,
        ),
        GPMethod(
            "online",
            "learns d from every step's label during the run (shared random Fourier features on the sparse model "
            "as prior, or a cold start without a model)",
            (
                "size",
                "budget",
                "forgetting",
                "online_signal_std",
                "online_noise_std",
                "online_units",
                "online_length_scale",
                "cold_length_scale",
                "seed",
            ),
            _online,
            needs_model=False,
            offline="sparse",
        ),
    )
}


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


def offline_predictor(sc: Scenario, model) -> Any:
    """The predictor of data collection's GP rounds: gp.method's (or its ``offline`` stand-in's) on ``model``,
    at the model's own variance schedule."""
    check_method(sc)
    m = GP_METHODS[sc.gp.method]
    return GP_METHODS[m.offline or m.name].build(sc, model)


def build(sc: Scenario, model, controller: str = "gp-nfttsm") -> Any:
    """The GP estimate of ``controller`` for a scenario and a loaded model (or None)."""
    m = method_of(sc)
    if model is None and m.needs_model:
        raise GpnftError(f"controller '{controller}' needs a trained model: pass --model MODEL.npz (or set gp.online: true)")
    comp = m.build(sc, model)
    comp.variance_every = sc.gp.variance_every
    return comp
