"""`gpnft run` end to end through typer's CliRunner; the recording passes `rerun rrd verify`."""

import json
import shutil
import subprocess

import numpy as np
import pytest
from typer.testing import CliRunner

from gpnft.cli import app

runner = CliRunner()


@pytest.mark.parametrize("config,controller,axes", [("arm", "nfttsm", ["j1", "j2"]), ("rendezvous", "pid", ["x", "y", "z"])])
def test_run_writes_metrics_and_a_valid_recording(tmp_path, arm_path, config, controller, axes):
    cfg = arm_path.parent / f"{config}.yaml"
    res = runner.invoke(app, ["run", str(cfg), "-c", controller, "--out", str(tmp_path), "--duration", "1.0", "-q"])
    assert res.exit_code == 0, res.output
    m = json.loads((tmp_path / "metrics.json").read_text())
    for key in ("scenario", "controller", "duration", "axes", "e_ss_norm", "steps", "wall_s"):
        assert key in m
    assert list(m["axes"]) == axes
    assert set(m["axes"][axes[0]]) >= {"IAE", "ITAE", "Tp", "Tv", "e_ss"}
    assert m["controller"] == controller and m["duration"] == pytest.approx(1.0)
    rerun = shutil.which("rerun")
    assert rerun, "the rerun CLI comes with rerun-sdk"
    out = subprocess.run([rerun, "rrd", "verify", str(tmp_path / "run.rrd")], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr


def test_bad_config_is_one_line_no_traceback(tmp_path, arm_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(arm_path.read_text().replace("dt: 0.001", "dt: fast"))
    res = runner.invoke(app, ["run", str(bad), "--out", str(tmp_path / "o")])
    assert res.exit_code == 2
    assert res.output.strip() == f"error: {bad}: field 'simulation.dt': expected a number, got 'fast'"
    assert not (tmp_path / "o").exists()


def test_divergence_stops_with_a_message_and_writes_what_it_has(tmp_path, arm_path):
    res = runner.invoke(
        app,
        [
            "run",
            str(arm_path),
            "-c",
            "pid",
            "--out",
            str(tmp_path),
            "--dt",
            "0.05",
            "--duration",
            "20",
            "--set",
            "controllers.pid.kp=1e6",
            "--set",
            "controllers.pid.kd=1e5",
            "-q",
            "--no-record",
        ],
    )
    assert res.exit_code == 2
    assert "diverged at t =" in res.output
    m = json.loads((tmp_path / "metrics.json").read_text())
    assert m["status"].startswith("diverged") and m["steps"] < 400


def _collect(arm_path, data, samples: int, rounds: int, duration: float):
    """`gpnft collect` on a short arm run."""
    args = ["collect", str(arm_path), "--out", str(data), "--samples", str(samples), "--rounds", str(rounds)]
    return runner.invoke(app, [*args, "--set", f"simulation.duration={duration}", "-q"])


def test_collect_train_run_compare_end_to_end(tmp_path, arm_path):
    data, model = tmp_path / "d.npz", tmp_path / "m.npz"
    res = _collect(arm_path, data, samples=80, rounds=2, duration=1.0)
    assert res.exit_code == 0, res.output
    assert "wrote" in res.output and data.exists()
    res = runner.invoke(app, ["train", str(data), "--out", str(model), "--holdout", "0.25"])
    assert res.exit_code == 0, res.output
    assert "held-out RMSE" in res.output and "log ML" in res.output
    res = runner.invoke(
        app,
        ["run", str(arm_path), "-c", "gp-nfttsm", "-m", str(model), "--duration", "1.0", "--out", str(tmp_path / "run"), "-q"],
    )
    assert res.exit_code == 0, res.output
    m = json.loads((tmp_path / "run" / "metrics.json").read_text())
    assert {"d_rmse", "d_rmse_ratio", "d_in_2sigma"} <= set(m["axes"]["j1"])
    res = runner.invoke(
        app,
        [
            "compare",
            str(arm_path),
            "--model",
            str(model),
            "--duration",
            "1.0",
            "--out",
            str(tmp_path / "cmp"),
            "-q",
            "--no-record",
        ],
    )
    assert res.exit_code == 0, res.output
    header = (tmp_path / "cmp" / "table.csv").read_text().splitlines()[0]
    assert header == (
        "controller,axis,IAE,ITAE,Tp,Tv,e_ss,ev_ss,effort_u2,max_abs_u,chattering,status,"
        "controller_us_p50,controller_us_p99,controller_p99_of_dt"
    )
    rows = (tmp_path / "cmp" / "table.csv").read_text().splitlines()[1:]
    assert [r.split(",")[0] for r in rows[::2]] == ["gp-nfttsm", "nfttsm", "eso-ntsm", "anftsm", "pid"]
    for c in ("gp-nfttsm", "nfttsm", "eso-ntsm", "anftsm", "pid"):
        assert (tmp_path / "cmp" / c / "metrics.json").exists()


def test_model_for_another_scenario_is_refused(tmp_path, arm_path, rdv_path):
    data, model = tmp_path / "d.npz", tmp_path / "m.npz"
    assert _collect(arm_path, data, samples=30, rounds=1, duration=0.3).exit_code == 0
    assert runner.invoke(app, ["train", str(data), "--out", str(model), "--holdout", "0"]).exit_code == 0
    res = runner.invoke(app, ["run", str(rdv_path), "-c", "gp-nfttsm", "-m", str(model), "--out", str(tmp_path / "o")])
    assert res.exit_code == 2
    assert res.output.strip().startswith(f"error: {model}: model cannot be used here: it was trained for scenario 'arm'")
    assert not (tmp_path / "o").exists()


def test_compare_without_model_skips_gp(tmp_path, rdv_path):
    res = runner.invoke(app, ["compare", str(rdv_path), "--duration", "1.0", "--out", str(tmp_path), "-q", "--no-record"])
    assert res.exit_code == 0, res.output
    assert "gp-nfttsm skipped: it needs a trained model (--model MODEL.npz)" in res.output


def test_sweep_grid_matches_single_runs(tmp_path, arm_path):
    res = runner.invoke(
        app,
        [
            "sweep",
            str(arm_path),
            "-g",
            "controllers.nfttsm.alpha=1,3",
            "-g",
            "plant.actuator_limit=[40,15],[80,30]",
            "--set",
            "simulation.duration=0.5",
            "--out",
            str(tmp_path),
            "-j",
            "1",
            "-q",
        ],
    )
    assert res.exit_code == 0, res.output
    rows = (tmp_path / "sweep.csv").read_text().splitlines()
    assert rows[0].startswith("controllers.nfttsm.alpha,plant.actuator_limit,axis,IAE")
    assert len(rows) == 1 + 4 * 2
    single = runner.invoke(
        app,
        [
            "run",
            str(arm_path),
            "--duration",
            "0.5",
            "--set",
            "controllers.nfttsm.alpha=3",
            "--set",
            "plant.actuator_limit=[80,30]",
            "--out",
            str(tmp_path / "one"),
            "-q",
            "--no-record",
        ],
    )
    assert single.exit_code == 0
    iae = json.loads((tmp_path / "one" / "metrics.json").read_text())["axes"]["j1"]["IAE"]
    import csv

    table = list(csv.DictReader((tmp_path / "sweep.csv").read_text().splitlines()))
    row = next(
        r for r in table if r["controllers.nfttsm.alpha"] == "3" and r["plant.actuator_limit"] == "[80, 30]" and r["axis"] == "j1"
    )
    assert abs(float(row["IAE"]) - iae) <= 1e-5 * iae


def test_sweep_bad_value_is_one_line(tmp_path, arm_path):
    res = runner.invoke(app, ["sweep", str(arm_path), "-g", "controllers.nfttsm.alpha=1,-2", "--out", str(tmp_path)])
    assert res.exit_code == 2
    assert res.output.strip() == f"error: {arm_path}: field 'controllers.nfttsm.alpha': must be > 0 (docs/theory.md#law-25)"


def test_uniform_collect_and_isotropic_train(tmp_path, arm_path):
    data, model = tmp_path / "u.npz", tmp_path / "m.npz"
    res = runner.invoke(
        app, ["collect", str(arm_path), "--out", str(data), "--strategy", "uniform", "--samples", "60", "--seed", "4", "-q"]
    )
    assert res.exit_code == 0, res.output
    assert "strategy uniform" in res.output
    res = runner.invoke(app, ["train", str(data), "--out", str(model), "--isotropic", "--holdout", "0.2"])
    assert res.exit_code == 0, res.output
    assert "(isotropic)" in res.output
    from gpnft.gp.exact import load_gp

    m = load_gp(model)
    assert m.meta["strategy"] == "uniform" and not m.meta["ard"]
    assert np.all(m.outputs[0].length_scale == m.outputs[0].length_scale[0])


def test_bad_strategy_is_one_line(tmp_path, arm_path):
    res = runner.invoke(app, ["collect", str(arm_path), "--out", str(tmp_path / "x.npz"), "--strategy", "random"])
    assert res.exit_code == 2
    assert res.output.strip() == "error: --strategy: got 'random', allowed: rollout, uniform"
