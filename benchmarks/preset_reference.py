"""Write (or check) the reference outputs of every controller preset on a short horizon.

    PYTHONPATH=<checkout> python benchmarks/preset_reference.py write tests/assets/preset_reference.npz
    PYTHONPATH=<checkout> python benchmarks/preset_reference.py rerun tests/assets/preset_reference.npz
    PYTHONPATH=<checkout> python benchmarks/preset_reference.py check tests/assets/preset_reference.npz

Run ``write`` on a checkout from before the law x estimator split: tests/test_presets.py then
compares every preset of the current code with those arrays. Uses only the public ``gpnft`` API, so it
runs on both layouts. The GP preset uses a small model trained here on 120 points (stored beside the
arrays), exact, sparse and online. ``rerun`` writes the arrays again with the stored models (no
training): how the reference is remade in another environment. The arrays are bit for bit only in the
environment that wrote them, so record it beside them (tests/_golden.py) in the same venv:

    git archive 46b1828 | tar -x -C /tmp/pre-split   # the last commit before the split
    PYTHONPATH=/tmp/pre-split python benchmarks/preset_reference.py rerun tests/assets/preset_reference.npz
    python -m tests._golden tests/assets/preset_reference.npz "NOTE"
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from threadpoolctl import threadpool_limits

import gpnft

HORIZON = 0.4  # s
SCENARIOS = ("arm", "arm_encoder")
PRESETS = ("nfttsm", "gp-nfttsm", "tde-nfttsm", "oracle-nfttsm", "eso-ntsm", "anftsm", "pid")
GP_VARIANTS = {
    "exact": ["gp.method=exact"],
    "sparse": ["gp.method=sparse", "gp.size=30"],
    "online": ["gp.online=true", "gp.size=30"],
}
FIELDS = ("q", "qd", "u", "s", "mu", "var")


def model_path(out: Path, scen: str) -> Path:
    return out.with_name(f"{out.stem}_{scen}_gp.npz")


def train(scen: str, path: Path) -> None:
    sc = gpnft.load_scenario(scen, ["collect.rounds=1", "simulation.duration=2.0", "gp.fit_points=0"])
    ds = gpnft.collect(sc, samples=120, seed=0, log=lambda *_: None)
    gpnft.save_model(gpnft.train(ds, seed=0), path)


def runs(out: Path) -> dict[str, np.ndarray]:
    """Every preset's arrays, with one BLAS thread as every gpnft command runs (tests/test_timing.py): a
    multithreaded BLAS sums in another order, which moves the sparse GP runs' last bits. scipy's BLAS is
    loaded first, so that the limit reaches it too."""
    import scipy.linalg  # noqa: F401

    with threadpool_limits(1):
        return _runs(out)


def _runs(out: Path) -> dict[str, np.ndarray]:
    arrays = {}
    for scen in SCENARIOS:
        for name in PRESETS:
            variants = GP_VARIANTS if name == "gp-nfttsm" else {"": []}
            for var, ov in variants.items():
                sc = gpnft.load_scenario(scen, ov)
                model = str(model_path(out, scen)) if name == "gp-nfttsm" else None
                ro = gpnft.simulate(sc, name, duration=HORIZON, model=model)
                for f in FIELDS:
                    arrays[f"{scen}/{name}{'/' + var if var else ''}/{f}"] = getattr(ro, f)
    return arrays


def main(argv: list[str]) -> int:
    mode, out = argv[0], Path(argv[1])
    if mode == "write":
        for scen in SCENARIOS:
            train(scen, model_path(out, scen))
        np.savez_compressed(out, **runs(out))
        return 0
    if mode == "rerun":
        np.savez_compressed(out, **runs(out))
        return 0
    ref = np.load(out)
    new = runs(out)
    bad = [k for k in ref.files if not np.array_equal(ref[k], new[k], equal_nan=True)]
    print("identical" if not bad else f"differ: {bad}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
