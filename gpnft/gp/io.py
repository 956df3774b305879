"""The GP file layer: pickle-free ``.npz`` reading with every failure as one DataError line, and
the arrays every model file stores (standardisation, kernel hyperparameters)."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np

from ..errors import DataError
from .checks import short_repr

FORMAT = "gpnft-gp/1"  # the exact model's file format (sparse and online models have their own)


MAX_NPZ_BYTES = 2**31  # uncompressed size a dataset or model file may declare


FILE_KINDS = {"dataset": ("kind", "gpnft-dataset/1"), "model": ("format", FORMAT)}


def load_npz(path: str | Path, required: dict[str, int], what: str | None = None) -> tuple[dict, dict]:
    """Read an .npz without pickle; ``required`` maps array names to their ndim; ``what``
    ("dataset" or "model", see FILE_KINDS) is checked first, so a model passed as a dataset
    (or any other file) is named as what it is.

    Every failure (missing, truncated or bit-flipped file, pickled or non-float arrays, empty or
    non-finite arrays, numbers beyond +-1e12, bad metadata JSON) is one DataError line.
    """
    from ..config import MAX_ABS_NUMBER
    from ..config import format_number as fmt

    path = Path(path)
    try:
        with open(path, "rb") as fh:
            if fh.read(4) != b"PK\x03\x04":
                raise DataError(f"{path}: not an .npz file")
        with zipfile.ZipFile(path) as zf:
            declared = sum(i.file_size for i in zf.infolist())
        if declared > MAX_NPZ_BYTES:
            raise DataError(f"{path}: declares {declared} bytes of arrays, more than the {MAX_NPZ_BYTES} allowed")
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except DataError:
        raise
    except FileNotFoundError:
        raise DataError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise DataError(f"{path}: is a folder, expected an .npz file") from None
    except ValueError as exc:
        if "pickle" in str(exc).lower():
            raise DataError(f"{path}: holds pickled objects, which gpnft refuses to load") from None
        raise DataError(f"{path}: not a readable .npz file ({first_line(exc)})") from None
    except Exception as exc:  # a corrupted archive: BadZipFile, zlib.error, EOFError, OSError, ...
        raise DataError(
            f"{path}: not a readable .npz file, truncated or corrupted ({type(exc).__name__}: {first_line(exc)})"
        ) from None
    if what is not None:
        _check_kind(arrays, path, what)
    for name, ndim in {**required, "meta": 0}.items():
        if name not in arrays:
            raise DataError(f"{path}: array '{name}' is missing")
        if arrays[name].ndim != ndim:
            raise DataError(f"{path}: array '{name}' must have {ndim} dimensions, has {arrays[name].ndim}")
        if name == "meta":
            continue
        a = arrays[name]
        if a.size == 0:
            raise DataError(f"{path}: array '{name}' is empty (shape {a.shape})")
        if a.dtype.kind != "f" or not np.all(np.isfinite(a)):
            raise DataError(f"{path}: array '{name}' must hold finite floating-point numbers")
        if np.max(np.abs(a)) > MAX_ABS_NUMBER:
            raise DataError(f"{path}: array '{name}' holds numbers beyond +-{fmt(MAX_ABS_NUMBER)}")
        arrays[name] = a.astype(np.float64, copy=False)
    if arrays["meta"].dtype.kind != "U":
        raise DataError(f"{path}: its metadata must be a JSON string")
    try:
        meta = json.loads(str(arrays.pop("meta")))
    except (json.JSONDecodeError, RecursionError):
        raise DataError(f"{path}: its metadata is not valid JSON") from None
    if not isinstance(meta, dict):
        raise DataError(f"{path}: its metadata must be a JSON object")
    return arrays, meta


def _check_kind(arrays: dict, path: Path, what: str) -> None:
    """Refuse a file that is not a gpnft ``what`` (dataset or model), naming what it is instead."""
    meta = None
    if "meta" in arrays and arrays["meta"].ndim == 0 and arrays["meta"].dtype.kind == "U":
        try:
            meta = json.loads(str(arrays["meta"]))
        except (json.JSONDecodeError, RecursionError):
            meta = None
    if not isinstance(meta, dict):
        return  # the generic checks below say what is wrong
    from .methods import for_format

    key, value = FILE_KINDS[what]
    # a registered method's format, or one of gpnft's own (an earlier online GP's too)
    is_model = str(meta.get("format", "")).startswith("gpnft-gp") or for_format(meta.get("format")) is not None
    if what == "dataset" and is_model:
        raise DataError(f"{path}: is a gpnft GP model, not a dataset (datasets come from gpnft collect)")
    if meta.get(key) != value:
        other = "a gpnft dataset" if meta.get("kind") == FILE_KINDS["dataset"][1] else f"{key} {short_repr(meta.get(key))}"
        raise DataError(f"{path}: not a gpnft {what} ({other}; expected {key} {value!r})")


def first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return text[0][:100] if text else "no detail"


SCALING_AND_KERNEL_NDIM = {"x_mean": 1, "x_std": 1, "y_mean": 1, "y_std": 1, "constant": 1, "length_scale": 2, "noise": 1}
"""ndim of the arrays :func:`scaling_and_kernel_arrays` writes, as :func:`load_npz` requires them."""


def scaling_and_kernel_arrays(model) -> dict[str, np.ndarray]:
    """The input/output standardisation and each output's kernel hyperparameters, as stored in
    every model file (exact and sparse): ``model`` has x/y mean and std and ``outputs`` with
    ``constant``, ``length_scale`` and ``noise``."""
    return {
        "x_mean": model.x_mean,
        "x_std": model.x_std,
        "y_mean": model.y_mean,
        "y_std": model.y_std,
        "constant": np.array([o.constant for o in model.outputs]),
        "length_scale": np.stack([o.length_scale for o in model.outputs]),
        "noise": np.array([o.noise for o in model.outputs]),
    }
