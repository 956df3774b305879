"""Checks on what a dataset or model file says about itself, before any number is used.

A file's arrays are checked by :func:`gpnft.gp.io.load_npz` (present, shapes, finite, sane
magnitudes); this module checks its JSON metadata (types, the input layout agreeing with the
arrays) and a model's hyperparameters (the ranges training can produce, with a margin), so a
corrupted or hand-edited file ends in one :class:`~gpnft.errors.DataError` line, not deep in numpy.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..errors import DataError

# Accepted hyperparameter ranges, in standardised units. Training bounds them to
# constant [1e-3, 1e4], length-scale [1e-2, 1e3], noise [noise_floor, 10]; the margins leave room
# for other trainers without letting a kernel matrix overflow or lose all precision.
CONSTANT_RANGE = (1e-8, 1e8)
LENGTH_SCALE_RANGE = (1e-6, 1e8)
NOISE_RANGE = (0.0, 1e4)
STD_RANGE = (1e-12, 1e12)  # input/output standardisation scales


def _is_num(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _str_list(meta: dict, key: str, path: str, allowed: tuple[str, ...] | None = None) -> list[str]:
    v = meta.get(key)
    if not isinstance(v, list) or not v or not all(isinstance(x, str) and x for x in v):
        raise DataError(f"{path}: metadata '{key}' must be a non-empty list of names, got {short_repr(v)}")
    if allowed is not None and any(x not in allowed for x in v):
        raise DataError(f"{path}: metadata '{key}' must hold only {', '.join(allowed)}, got {short_repr(v)}")
    return v


def short_repr(v: Any) -> str:
    text = repr(v)
    return text if len(text) <= 60 else text[:57] + "..."


def check_meta(meta: dict, path: str, n_inputs: int, n_outputs: int) -> None:
    """The metadata a dataset and a model share: scenario, axes, input layout, training defaults."""
    from ..config import MAX_GP_POINTS
    from .config import GP_FEATURES
    from .features import feature_names

    if not isinstance(meta.get("scenario"), str):
        raise DataError(f"{path}: metadata 'scenario' must be a scenario name, got {short_repr(meta.get('scenario'))}")
    axes = _str_list(meta, "axes", path)
    if len(set(axes)) != len(axes):
        raise DataError(f"{path}: metadata 'axes' must be unique, got {short_repr(axes)}")
    features = _str_list(meta, "features", path, GP_FEATURES)
    periods = meta.get("phase_periods")
    if periods is not None and (not isinstance(periods, list) or not all(_is_num(p) and 0 < p <= 1e9 for p in periods)):
        raise DataError(f"{path}: metadata 'phase_periods' must be null or a list of periods in (0, 1e9] s")
    if "phase" in features and not periods:
        raise DataError(f"{path}: metadata 'features' has 'phase' but 'phase_periods' is empty")
    names = _str_list(meta, "feature_names", path)
    expected = feature_names(features, axes, periods)
    if len(names) != len(expected) or len(expected) != n_inputs or len(axes) != n_outputs:
        raise DataError(
            f"{path}: the arrays have {n_inputs} inputs and {n_outputs} outputs, the metadata's layout "
            f"({len(expected)} inputs for features {features} on axes {axes}) does not match"
        )
    kc = meta.get("switching_gain_floor")
    if kc is not None and not (
        isinstance(kc, list) and len(kc) == n_outputs and all(_is_num(v) and 0 <= v <= 1e12 for v in kc)
    ):
        raise DataError(f"{path}: metadata 'switching_gain_floor' must be null or {n_outputs} numbers >= 0, got {short_repr(kc)}")
    d = meta.get("gp_defaults")
    if d is None:
        return
    G = gp_defaults()  # a key left out takes the gp section's default (valid by construction)
    ok = (
        isinstance(d, dict)
        and isinstance(d.get("ard", G["ard"]), bool)
        and _int_in(d.get("restarts", 0), 0, 100)
        and _int_in(d.get("max_points", G["max_points"]), 2, MAX_GP_POINTS)
        and _is_num(d.get("holdout", G["holdout"]))
        and 0 <= d.get("holdout", G["holdout"]) < 0.9
        and _is_num(d.get("noise_floor", G["noise_floor"]))
        and 0 < d.get("noise_floor", G["noise_floor"]) <= 1
    )
    if not ok:
        raise DataError(
            f"{path}: metadata 'gp_defaults' must hold ard (true/false), restarts (0-100), "
            f"max_points (2-{MAX_GP_POINTS}), holdout [0, 0.9), noise_floor (0, 1]; got {short_repr(d)}"
        )


def gp_defaults() -> dict[str, Any]:
    """The scenario's ``gp`` section's field defaults (``gpnft.gp.config.GPConfig``, the one place they are written)."""
    from dataclasses import MISSING, fields

    from .config import GPConfig

    return {f.name: f.default for f in fields(GPConfig) if f.default is not MISSING}


def _int_in(v: Any, lo: int, hi: int) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and lo <= v <= hi


def check_hyperparameters(a: dict[str, np.ndarray], path: str) -> None:
    """A model's standardisation scales and kernel hyperparameters lie in the accepted ranges."""
    rules = (
        ("x_std", STD_RANGE),
        ("y_std", STD_RANGE),
        ("constant", CONSTANT_RANGE),
        ("length_scale", LENGTH_SCALE_RANGE),
        ("noise", NOISE_RANGE),
    )
    from ..config import format_number as fmt

    for name, (lo, hi) in rules:
        v = a[name]
        if not (np.all(v >= lo) and np.all(v <= hi)):
            raise DataError(f"{path}: array '{name}' must lie in [{fmt(lo)}, {fmt(hi)}], got {short_repr(v.tolist())}")
