"""The GP's input layout: which signals, in which order, with which names.

Feature keys: ``qdd`` (last measured acceleration online), ``qd``, ``q`` (one column per axis),
``t`` (time, s) and ``phase``: sin(2π t / P) and cos(2π t / P) for each period P of
``gp.phase_periods`` — what a user reaches for when the disturbance is periodic and known to be.
"""

from __future__ import annotations

import math

import numpy as np

from ..controllers.base import StepInput

# feature key -> (StepInput attribute used online, per-axis?)
_SOURCES = {"qdd": ("qdd_last", True), "qd": ("qd", True), "q": ("q", True), "t": ("t", False)}


def feature_names(features: list[str], axes: list[str], periods: list[float] | None = None) -> list[str]:
    """E.g. ['qdd[j1]', 'qdd[j2]', 'qd[j1]', ..., 't', 'sin(2 pi t/6.283)', 'cos(2 pi t/6.283)']."""
    names = []
    for f in features:
        if f == "phase":
            for p in periods or []:
                names += [f"sin(2 pi t/{p:g})", f"cos(2 pi t/{p:g})"]
        else:
            names += [f"{f}[{a}]" for a in axes] if _SOURCES[f][1] else [f]
    return names


def build_features(
    features: list[str], qdd: np.ndarray, qd: np.ndarray, q: np.ndarray, t: np.ndarray, periods: list[float] | None = None
) -> np.ndarray:
    """Stack recorded signals (m, n) and times (m,) into GP inputs (m, F)."""
    t = np.asarray(t, dtype=float)
    phase = [c for p in periods or [] for c in (np.sin(2 * np.pi * t / p), np.cos(2 * np.pi * t / p))]
    cols = {"qdd": qdd, "qd": qd, "q": q, "t": t[:, None], "phase": np.stack(phase, axis=1) if phase else np.zeros((len(t), 0))}
    return np.concatenate([cols[f] for f in features], axis=1)


class FeatureWriter:
    """Fills a preallocated (F,) input vector from the controller's StepInput, allocation-free."""

    def __init__(self, features: list[str], n: int, periods: list[float] | None = None):
        self.vector_plan = []
        self.t_index = -1
        self.phase = []  # (index of the sin column, angular frequency 2π/P)
        i = 0
        for f in features:
            if f == "phase":
                for p in periods or []:
                    self.phase.append((i, 2.0 * math.pi / p))
                    i += 2
                continue
            attr, per_axis = _SOURCES[f]
            if per_axis:
                self.vector_plan.append((slice(i, i + n), attr))
                i += n
            else:
                self.t_index = i
                i += 1
        self.size = i

    def write(self, x: StepInput, out: np.ndarray) -> None:
        for sl, attr in self.vector_plan:
            out[sl] = getattr(x, attr)
        if self.t_index >= 0:
            out[self.t_index] = x.t
        for i, w in self.phase:
            out[i] = math.sin(w * x.t)
            out[i + 1] = math.cos(w * x.t)
