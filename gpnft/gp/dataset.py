"""A GP training set on disk: inputs X (N, F), labels Y (N, n) and metadata, as a pickle-free
``.npz`` (kind ``gpnft-dataset/1``). Algorithm 1, which makes one, is :mod:`gpnft.sim.collect`."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import DataError
from ..files import json_default, write_npz
from .checks import check_meta


@dataclass
class Dataset:
    X: np.ndarray  # (N, F)
    Y: np.ndarray  # (N, n)
    meta: dict


def save_dataset(ds: Dataset, path: str | Path) -> Path:
    return write_npz(path, X=ds.X, Y=ds.Y, meta=np.array(json.dumps(ds.meta, default=json_default)))


def load_dataset(path: str | Path) -> Dataset:
    from .io import load_npz

    a, meta = load_npz(path, {"X": 2, "Y": 2}, what="dataset")
    if meta.get("kind") != "gpnft-dataset/1":
        raise DataError(f"{path}: not a gpnft dataset (kind {meta.get('kind')!r})")
    X, Y = a["X"], a["Y"]
    if len(X) != len(Y) or len(X) < 2:
        raise DataError(f"{path}: X and Y must have the same number (>= 2) of rows")
    check_meta(meta, str(path), X.shape[1], Y.shape[1])
    return Dataset(X, Y, meta)
