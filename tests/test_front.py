"""Effort-matched fronts: the knob arithmetic, the interpolation, and `gpnft front` end to end."""

import csv
import io
import json

import pytest
from typer.testing import CliRunner

from gpnft.cli import app
from gpnft.errors import GpnftError
from gpnft.sim.runner import make_controller, run_controller
from gpnft.studies.front import iae_at, knob_overrides

runner = CliRunner()


def test_knobs_scale_the_documented_fields(arm):
    assert knob_overrides(arm, "tde-nfttsm", None, 2.0) == ["controllers.nfttsm.alpha=6.0", "controllers.nfttsm.beta=6.0"]
    assert knob_overrides(arm, "eso-ntsm", None, 0.5) == [
        "controllers.eso_ntsm.K1=[75.0, 75.0]",
        "controllers.eso_ntsm.K2=[75.0, 75.0]",
    ]
    assert knob_overrides(arm, "eso-ntsm", "sigma", 0.5) == ["controllers.eso_ntsm.sigma=25.0"]
    assert knob_overrides(arm, "pid", None, 0.5) == [
        "controllers.pid.kp=[200.0, 100.0]",
        "controllers.pid.ki=[100.0, 50.0]",
        "controllers.pid.kd=[20.0, 10.0]",
    ]
    with pytest.raises(GpnftError, match="controller 'anftsm' has no knob 'K' \\(allowed: k\\)"):
        knob_overrides(arm, "anftsm", "K", 1.0)


def test_interpolation_is_log_log_on_the_non_dominated_points():
    rows = [
        {"controller": "a", "status": "ok", "peak_u": 10.0, "IAE": 1.0},
        {"controller": "a", "status": "ok", "peak_u": 1000.0, "IAE": 0.01},
        {"controller": "a", "status": "ok", "peak_u": 500.0, "IAE": 2.0},  # dominated: dropped
        {"controller": "a", "status": "diverged", "peak_u": 50.0, "IAE": 1e-9},  # not ok: dropped
    ]
    assert iae_at(rows, "a", "peak_u", 100.0) == pytest.approx(0.1, rel=1e-12)  # halfway in log
    assert iae_at(rows, "a", "peak_u", 5.0) is None and iae_at(rows, "a", "peak_u", 2000.0) is None


def test_front_end_to_end_matches_single_runs(tmp_path, arm_path, arm):
    out = tmp_path / "f"
    args = ["front", str(arm_path), "-o", str(out), "--controllers", "tde-nfttsm,pid", "--scales", "0.5,2"]
    res = runner.invoke(app, [*args, "--set", "simulation.duration=0.3", "-q", "-j", "2"])
    assert res.exit_code == 0, res.output
    rows = list(csv.DictReader(io.StringIO((out / "front.csv").read_text())))
    assert [(r["controller"], r["scale"]) for r in rows] == [
        ("tde-nfttsm", "0.5"),
        ("tde-nfttsm", "2"),
        ("pid", "0.5"),
        ("pid", "2"),
    ]
    from gpnft.plants.scenario import load_scenario

    sc = load_scenario(arm_path, ["simulation.duration=0.3", *knob_overrides(arm, "pid", None, 2.0)])
    m = run_controller(sc, make_controller("pid", sc)).metrics
    assert float(rows[3]["IAE_sum"]) == pytest.approx(sum(a["IAE"] for a in m["axes"].values()), rel=1e-5)
    assert float(rows[3]["peak_abs_u"]) == pytest.approx(max(a["max_abs_u"] for a in m["axes"].values()), rel=1e-5)
    assert rows[0]["Tp_le_T_max"] in ("yes", "no", "undetermined") and rows[2]["Tp_le_T_max"] == ""
    assert json.loads((out / "front.json").read_text())["scenario"] == "arm"
    assert "IAE at equal peak torque" in (out / "front.md").read_text()


def test_front_bad_scale_is_one_line(tmp_path, arm_path):
    res = runner.invoke(app, ["front", str(arm_path), "-o", str(tmp_path / "f"), "--scales", "1,-2"])
    assert res.exit_code == 2
    assert res.output.strip() == "error: --scales: expected comma-separated positive numbers, got '1,-2'"
    assert not (tmp_path / "f").exists()


def test_a_chattering_point_is_disqualified_from_the_front():
    from gpnft.studies.front import summarise

    metrics = {
        "status": "ok",
        "e_ss_norm": 0.0,
        "axes": {"j1": {"IAE": 1.0, "max_abs_u": 10.0, "effort_u2": 1.0, "e_ss": 0.0, "Tp": 0.1, "chattering": 2.0}},
    }
    quiet = {**metrics, "axes": {"j1": {**metrics["axes"]["j1"], "IAE": 2.0, "chattering": 0.5}}}
    pts = [{"controller": "a", "knob": "k", "scale": s, "overrides": []} for s in (1.0, 2.0)]
    res = [{"metrics": metrics, "error": None}, {"metrics": quiet, "error": None}]
    rows = summarise(pts, res, max_chatter=1.0)
    assert [r["disqualified"] for r in rows] == [True, False]
    assert iae_at(rows, "a", "peak_u", 10.0) == 2.0  # only the quiet point is on the front
    assert iae_at(summarise(pts, res), "a", "peak_u", 10.0) == 1.0  # no limit: the lower IAE counts
