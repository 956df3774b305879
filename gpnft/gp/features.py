"""The GP's input layout: which signals, in which order, with which names."""

from __future__ import annotations

import numpy as np

from ..controllers.base import StepInput

# feature key -> (StepInput attribute used online, per-axis?)
_SOURCES = {"qdd": ("qdd_last", True), "qd": ("qd", True), "q": ("q", True), "t": ("t", False)}


def feature_names(features: list[str], axes: list[str]) -> list[str]:
    """E.g. ['qdd[j1]', 'qdd[j2]', 'qd[j1]', ..., 't']."""
    names = []
    for f in features:
        names += [f"{f}[{a}]" for a in axes] if _SOURCES[f][1] else [f]
    return names


def build_features(features: list[str], qdd: np.ndarray, qd: np.ndarray, q: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Stack recorded signals (m, n) and times (m,) into GP inputs (m, F)."""
    cols = {"qdd": qdd, "qd": qd, "q": q, "t": np.asarray(t)[:, None]}
    return np.concatenate([cols[f] for f in features], axis=1)


class FeatureWriter:
    """Fills a preallocated (F,) input vector from the controller's StepInput, allocation-free."""

    def __init__(self, features: list[str], n: int):
        self.plan = []
        i = 0
        for f in features:
            attr, per_axis = _SOURCES[f]
            width = n if per_axis else 1
            self.plan.append((slice(i, i + width), attr, per_axis))
            i += width
        self.size = i
        self.t_index = next((sl.start for sl, attr, _ in self.plan if attr == "t"), -1)
        self.vector_plan = [(sl, attr) for sl, attr, per_axis in self.plan if per_axis]

    def write(self, x: StepInput, out: np.ndarray) -> None:
        for sl, attr in self.vector_plan:
            out[sl] = getattr(x, attr)
        if self.t_index >= 0:
            out[self.t_index] = x.t
