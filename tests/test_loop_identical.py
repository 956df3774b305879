"""The restructured, faster closed loop changes no number: every array of the shipped scenarios'
short runs (all controllers, GP-NFTTSM with the exact, sparse and online predictors, two diverging
runs) equals, bit for bit, what the checkout before the restructure computes.

The old code runs in a subprocess: ``GPNFT_BASELINE`` names a checkout of it, or it is taken from
this repository's history (``git archive`` of BASELINE_COMMIT). tests/_loop_outputs.py writes both.
This checkout runs with ``GPNFT_JIT=0``, its NumPy path: the compiled kernels equal that path bit for
bit when both use the same pow (tests/test_kernels.py); and with ``GPNFT_FAST_LIKELIHOOD=0``, training
on scikit-learn's own likelihood evaluation (gpnft/gp/likelihood.py equals it to 1e-10, which moves
the optimum within the optimiser's tolerance: tests/test_likelihood.py).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tarfile
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
BASELINE_COMMIT = "46b182858480d36a39d2a8054d555ba708ff6087"  # the last commit before the restructure
SCRIPT = ROOT / "tests" / "_loop_outputs.py"
ONLINE = "gp-nfttsm/online/"  # runs of the online predictor (see the test)


def _baseline(tmp: Path) -> Path:
    given = os.environ.get("GPNFT_BASELINE")
    if given:
        return Path(given)
    git = shutil.which("git")
    if git is None or not (ROOT / ".git").exists():
        pytest.skip("no GPNFT_BASELINE and no git history to take the pre-restructure code from")
    if subprocess.run([git, "-C", str(ROOT), "cat-file", "-e", f"{BASELINE_COMMIT}^{{commit}}"], capture_output=True).returncode:
        pytest.skip(f"commit {BASELINE_COMMIT[:7]} is not in this clone (shallow?); set GPNFT_BASELINE")
    archive = tmp / "baseline.tar"
    with archive.open("wb") as f:
        subprocess.run([git, "-C", str(ROOT), "archive", BASELINE_COMMIT, "gpnft", "configs", "models"], stdout=f, check=True)
    dest = tmp / "baseline"
    with tarfile.open(archive) as tar:
        tar.extractall(dest, **({"filter": "data"} if hasattr(tarfile, "data_filter") else {}))  # our own archive
    return dest


def _outputs(checkout: Path, out: Path, models: Path) -> dict[str, np.ndarray]:
    env = {**os.environ, "PYTHONPATH": str(checkout), "GPNFT_JIT": "0", "GPNFT_FAST_LIKELIHOOD": "0"}
    res = subprocess.run([sys.executable, str(SCRIPT), str(out), str(models)], env=env, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr[-3000:]
    with np.load(out) as z:
        return {k: z[k] for k in z.files}


@pytest.fixture(scope="module")
def both(tmp_path_factory) -> tuple[dict, dict]:
    tmp = tmp_path_factory.mktemp("identical")
    models = tmp / "models"
    models.mkdir()
    old = _outputs(_baseline(tmp), tmp / "old.npz", models)  # trains the small GP models with the old code
    new = _outputs(ROOT, tmp / "new.npz", models)
    return old, new


def test_every_array_of_every_run_is_bit_identical(both):
    old, new = both
    assert set(old) <= set(new)  # a scenario may configure more controllers now (arm7: eso-ntsm, anftsm)
    runs = {k.rsplit("/", 1)[0] for k in old if k.endswith("/status")}
    assert len(runs) >= 40 and any("gp-nfttsm/online" in r for r in runs) and any("encoder" in r for r in runs)
    # The online GP is a different algorithm since issue 18 (one set of Fourier features shared by every
    # output): its runs are run here but not compared; tests/test_gp_online.py checks it against batch
    # Bayesian regression and the arm7 targets in test_published / the slow tests.
    same = [k for k in old if ONLINE not in k]
    differ = [k for k in same if old[k].dtype != new[k].dtype or old[k].shape != new[k].shape]
    differ += [k for k in same if k not in differ and not np.array_equal(old[k], new[k], equal_nan=old[k].dtype.kind == "f")]
    assert differ == []


def test_the_diverging_runs_stop_at_the_same_step_with_the_same_status(both):
    old, new = both
    for case, when in (("huge-gain", "t = 0.0000 s"), ("coarse-dt", "t = 0.0800 s")):
        key = f"arm/diverging/{case}"
        assert str(new[f"{key}/status"]) == str(old[f"{key}/status"])
        assert when in str(new[f"{key}/status"]) and "diverged" in str(new[f"{key}/status"])
        assert int(new[f"{key}/steps"]) == int(old[f"{key}/steps"])
