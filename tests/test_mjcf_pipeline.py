"""collect -> train -> run/compare on the 7-DoF arm at a short horizon, and the same config on a
second 7-DoF MJCF (other masses, a mesh geom) through --set plant.model=...; recordings verified."""

import json
import shutil
import subprocess
from pathlib import Path

import pytest
from typer.testing import CliRunner

from gpnft.cli import app
from gpnft.studies.reproduce import ARM7_CONTROLLERS, arm7_checks

ROOT = Path(__file__).resolve().parent.parent
ARM7 = ROOT / "configs" / "arm7.yaml"
MESH_ARM = Path(__file__).resolve().parent / "assets" / "arm7_mesh.xml"
AXES = [f"j{i}" for i in range(1, 8)]
runner = CliRunner()


def _verify(rrd: Path) -> None:
    rerun = shutil.which("rerun")
    assert rerun, "the rerun CLI comes with rerun-sdk"
    out = subprocess.run([rerun, "rrd", "verify", str(rrd)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr


@pytest.fixture(scope="module")
def arm7_model(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("arm7")
    data, model = tmp / "data.npz", tmp / "model.npz"
    short = ["--set", "simulation.duration=1.0"]
    res = runner.invoke(app, ["collect", str(ARM7), "-o", str(data), "-n", "100", "--rounds", "1", *short, "-q"])
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["train", str(data), "-o", str(model), "--max-points", "100", "--isotropic"])
    assert res.exit_code == 0, res.output
    assert "training 7 GPs on 100 points, 22 inputs" in res.output  # 3n + 1 inputs
    return model


def test_arm7_gp_nfttsm_runs_and_records(arm7_model, tmp_path):
    out = tmp_path / "run"
    args = ["run", str(ARM7), "-c", "gp-nfttsm", "-m", str(arm7_model), "--duration", "1.0", "-o", str(out), "-q"]
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    m = json.loads((out / "metrics.json").read_text())
    assert m["status"] == "ok" and list(m["axes"]) == AXES
    assert all("d_rmse" in m["axes"][a] for a in AXES)  # the GP's estimate of d is scored on every joint
    _verify(out / "run.rrd")


def test_same_config_on_another_seven_dof_mjcf_with_a_mesh(arm7_model, tmp_path):
    out = tmp_path / "cmp"
    args = ["compare", str(ARM7), "-o", str(out), "-m", str(arm7_model), "--duration", "0.5", "-q"]
    args += ["--controllers", "gp-nfttsm,nfttsm,pid,oracle-nfttsm", "--set", f"plant.model={MESH_ARM}"]
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    for c in ARM7_CONTROLLERS:
        m = json.loads((out / c / "metrics.json").read_text())
        assert m["status"] == "ok" and list(m["axes"]) == AXES
    _verify(out / "compare.rrd")
    metrics = {c: json.loads((out / c / "metrics.json").read_text()) for c in ARM7_CONTROLLERS}
    table = arm7_checks(metrics, AXES).splitlines()  # the reproduce report's target table
    assert len(table) == 2 + 7 and all(row.startswith(f"| {a} |") for row, a in zip(table[2:], AXES, strict=True))
    res = runner.invoke(app, ["describe", str(ARM7), "--set", f"plant.model={MESH_ARM}"])
    assert res.exit_code == 0, res.output
    assert "| link4 | 4.2 / 2.352 |" in res.output  # the mesh arm's own mass, x 0.8 x 0.7 in the nominal
