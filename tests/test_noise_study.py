"""The noise study's plumbing on a short run (the GP path is exercised by the CLI end-to-end tests)."""

import csv
import io

import pytest

from gpnft.plants.scenario import load_scenario
from gpnft.sim.runner import make_controller, run_controller
from gpnft.studies.noise_study import main


def test_noise_study_rows_follow_the_levels(tmp_path, arm_path):
    cfg = tmp_path / "short.yaml"
    cfg.write_text(f"extends: {arm_path.parent / 'arm_encoder.yaml'}\nname: short\nsimulation: {{duration: 0.3}}\n")
    out = tmp_path / "n"
    assert main([str(cfg), "--out", str(out), "--levels", "0,4096", "--controllers", "tde-nfttsm,pid", "-j", "1"]) == 0
    rows = list(csv.DictReader(io.StringIO((out / "noise.csv").read_text())))
    assert [(r["counts_per_rev"], r["controller"]) for r in rows] == [
        ("0", "tde-nfttsm"),
        ("0", "pid"),
        ("4096", "tde-nfttsm"),
        ("4096", "pid"),
    ]
    assert float(rows[2]["resolution_rad"]) == float(f"{2 * 3.141592653589793 / 4096:.6g}")
    # level 0 is the sensor-free loop, level 4096 the config's sensor chain at that resolution
    for i, ov in ((0, ["sensors.enabled=false"]), (2, ["sensors.counts_per_rev=4096"])):
        sc = load_scenario(cfg, ov)
        m = run_controller(sc, make_controller("tde-nfttsm", sc)).metrics
        assert float(rows[i]["IAE[j1]"]) == pytest.approx(m["axes"]["j1"]["IAE"], rel=1e-5)


def test_noise_study_bad_levels_is_one_line(tmp_path, arm_path, capsys):
    assert main([str(arm_path), "--out", str(tmp_path / "n"), "--levels", "a,b"]) == 2
    assert capsys.readouterr().err.strip() == "error: --levels: expected comma-separated counts per revolution, got 'a,b'"
    assert not (tmp_path / "n").exists()
