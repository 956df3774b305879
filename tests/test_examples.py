"""examples/ run as a user would run them (a fresh process, gpnft importable from the checkout)."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

from gpnft.gp.exact import load_gp

ROOT = Path(__file__).resolve().parent.parent


def test_quickstart_runs_and_writes_what_it_says(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "quickstart.py"), str(tmp_path / "out")],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert [ln.split()[0] for ln in lines[:3]] == ["nfttsm", "pid", "gp-nfttsm"]
    assert all(ln.split()[1] == "ok" for ln in lines[:3])
    out = tmp_path / "out"
    metrics = json.loads((out / "gp-nfttsm.json").read_text())
    # the GP, trained on 150 points of a 2 s rollout, predicts the lumped disturbance far better
    # than zero along the compensated run (ratio 1 = no better than predicting d = 0)
    assert all(a["d_rmse_ratio"] < 0.5 for a in metrics["axes"].values()), metrics["axes"]
    assert load_gp(out / "model.npz").meta["axes"] == ["j1", "j2"]
    rerun = shutil.which("rerun")
    assert rerun, "the rerun CLI comes with rerun-sdk"
    check = subprocess.run([rerun, "rrd", "verify", str(out / "quickstart.rrd")], capture_output=True, text=True)
    assert check.returncode == 0, check.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # nothing else in the working folder
