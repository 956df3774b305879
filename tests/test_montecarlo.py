"""`gpnft montecarlo`: draws, the per-sample pipeline on real Dask, resume, failures, Ctrl-C."""

import csv
import json
import math
import os
import shlex
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from _cli import sigint_default
from typer.testing import CliRunner

from gpnft.cli import app
from gpnft.config.distributions import Distribution, DrawError, draw_overrides
from gpnft.plants.scenario import load_scenario
from gpnft.studies.montecarlo_plan import plan
from gpnft.studies.montecarlo_report import wilson

runner = CliRunner()
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# a tiny study: 0.4 s runs, 40 GP points from one rollout
SMALL = ["--set", "simulation.duration=0.4", "--set", "collect.samples=40", "--set", "collect.rounds=1"]
TIMING = ("run_s", "collect_s", "train_s", "sample_s")


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _numbers(path):
    """Rows without the wall-time columns, sorted by seed, controller and axis."""
    rows = [{k: v for k, v in r.items() if k not in TIMING} for r in _rows(path)]
    return sorted(rows, key=lambda r: (int(r["seed"]), r["controller"], r["axis"]))


def _mc(arm_path, out, *extra):
    return runner.invoke(app, ["montecarlo", str(arm_path), "-o", str(out), "-q", *SMALL, *extra])


# ----------------------------------------------------------------------------- distributions


@pytest.mark.parametrize(
    "text,message",
    [
        ("gauss(0, 1)", "'gauss' is not a distribution (allowed: uniform, normal, loguniform, integers, choice)"),
        ("uniform(1)", "uniform() takes exactly two argument(s)"),
        ("uniform(2, 1)", "uniform(a, b) needs a < b, got 2, 1"),
        ("loguniform(0, 1)", "loguniform(a, b) needs 0 < a < b, got 0, 1"),
        ("normal(0, -1)", "normal(mu, sigma) needs sigma >= 0, got -1"),
        ("integers(0, 2.5)", "integers(a, b) needs whole numbers, got 0, 2.5"),
        ("__import__('os')", "'__import__' is not a distribution (allowed: uniform, normal, loguniform, integers, choice)"),
        ("mass * 2", "unknown name 'mass' (allowed: value, truth, pi)"),
        ("value.real", "'value.real' is not allowed in a distribution"),
        ("uniform(0, 1) if 1 else 2", "'uniform(0, 1) if 1 else 2' is not allowed in a distribution"),
        ("uniform(0,", "cannot parse 'uniform(0,': '(' was never closed"),
    ],
)
def test_distribution_strings_outside_the_whitelist_are_refused(text, message):
    with pytest.raises(DrawError) as err:
        Distribution.parse(text)
    assert str(err.value) == message


def test_draws_follow_their_distributions():
    rng = np.random.default_rng(5)
    n = 4000
    u = np.array([Distribution.parse("uniform(2, 5)").sample(rng) for _ in range(n)])
    assert u.min() >= 2 and u.max() < 5
    assert abs(u.mean() - 3.5) < 4 * (3 / math.sqrt(12)) / math.sqrt(n)
    g = np.array([Distribution.parse("value + normal(0, 0.5)").sample(rng, value=1.0) for _ in range(n)])
    assert abs(g.mean() - 1.0) < 4 * 0.5 / math.sqrt(n) and abs(g.std() - 0.5) < 0.05
    lg = np.log([Distribution.parse("loguniform(0.1, 10)").sample(rng) for _ in range(n)])
    assert abs(lg.mean()) < 4 * (2 * math.log(10) / math.sqrt(12)) / math.sqrt(n)  # log is uniform on [ln 0.1, ln 10]
    k = [Distribution.parse("integers(3, 6)").sample(rng) for _ in range(n)]
    assert set(k) == {3, 4, 5} and all(isinstance(x, int) for x in k)
    c = [Distribution.parse("choice(0.5, 2)").sample(rng) for _ in range(n)]
    assert set(c) == {0.5, 2.0} and abs(c.count(2.0) / n - 0.5) < 4 * 0.5 / math.sqrt(n)
    t = Distribution.parse("truth * uniform(0.7, 1.3)").sample(np.random.default_rng(1), truth=2.0)
    assert t == 2.0 * np.random.default_rng(1).uniform(0.7, 1.3)


def test_overrides_put_back_exactly_what_was_drawn(arm_path):
    draws = {
        "plant.nominal.m1": "truth * uniform(0.7, 1.3)",
        "simulation.q0": "value + normal(0, 0.1)",
        "simulation.qd0[1]": "choice(-1, 1)",
        "disturbance": "value * uniform(0.5, 1.5)",
        "collect.seed": "integers(0, 1000)",
    }
    sc = load_scenario(arm_path)
    ov = draw_overrides(sc, draws, seed=7)
    assert ov == draw_overrides(sc, draws, seed=7) and ov != draw_overrides(sc, draws, seed=8)
    drawn = load_scenario(arm_path, ov)
    rng = np.random.default_rng(7)  # the same draws by hand, in order
    m1 = 2.0 * rng.uniform(0.7, 1.3)
    q0 = [1.0 + rng.normal(0, 0.1), 1.5 + rng.normal(0, 0.1)]
    qd1 = [-1, 1][int(rng.integers(2))]
    k = [rng.uniform(0.5, 1.5), rng.uniform(0.5, 1.5)]
    seed = int(rng.integers(0, 1000))
    assert drawn.plant.nominal["m1"] == m1 and drawn.simulation.q0 == q0 and drawn.simulation.qd0 == [0.0, qd1]
    assert drawn.collect.seed == seed
    t = np.linspace(0, 10, 101)
    for j in range(2):
        assert np.allclose(drawn.disturbance_formulas()[j](t), k[j] * sc.disturbance_formulas()[j](t), rtol=1e-15, atol=0)


@pytest.mark.parametrize(
    "field,text,message",
    [
        (
            "plant.nominal.m1",
            "truth * gauss(1, 2)",
            "'gauss' is not a distribution (allowed: uniform, normal, loguniform, integers, choice)",
        ),
        ("plant.nominal.m9", "uniform(1, 2)", "no config field 'm9' here (present: m1, l1, m2, l2)"),
        ("simulation.q0", "truth + 1", "'truth' is defined only for plant.nominal.* fields"),
        (
            "plant.model",
            "uniform(1, 2)",
            "holds 'two_link_arm.xml': only numbers, lists of numbers and formulas of t can be drawn",
        ),
    ],
)
def test_a_bad_draw_is_one_line_before_anything_starts(tmp_path, arm_path, field, text, message):
    res = _mc(arm_path, tmp_path / "out", "-n", "3", "-j", "2", "--set", f"montecarlo.draw.{field}={text}")
    assert res.exit_code == 2
    assert res.output.strip() == f"error: {arm_path}: field 'montecarlo.draw.{field}': {message}"
    assert not (tmp_path / "out").exists()


def test_wilson_interval_matches_published_values():
    # 95 % Wilson score intervals as tabulated (e.g. Newcombe 1998): 0/10 -> [0, 0.2775], 5/10 -> [0.2366, 0.7634]
    assert wilson(0, 10) == (0.0, pytest.approx(0.2775, abs=1e-4))
    assert wilson(5, 10) == (pytest.approx(0.2366, abs=1e-4), pytest.approx(0.7634, abs=1e-4))


# ----------------------------------------------------------------------------- the study


def test_same_numbers_serially_on_a_local_cluster_and_on_a_scheduler_and_resume(tmp_path, arm_path, dask_scheduler):
    ctl = ["--controllers", "gp-nfttsm,pid"]
    serial, local, remote = tmp_path / "serial", tmp_path / "local", tmp_path / "remote"
    res = _mc(arm_path, serial, "-n", "1", "-j", "1", *ctl)
    assert res.exit_code == 0, res.output
    first = (serial / "results.csv").read_text()
    res = _mc(arm_path, serial, "-n", "3", "-j", "1", *ctl, "--resume")
    assert res.exit_code == 0, res.output
    assert "3 samples: 1 already in" in res.output and "2 to run" in res.output
    assert (serial / "results.csv").read_text().startswith(first)  # finished samples untouched
    assert _mc(arm_path, serial, "-n", "3", "-j", "1", *ctl).exit_code == 2  # no silent overwrite
    assert _mc(arm_path, local, "-n", "3", "-j", "2", *ctl).exit_code == 0
    res = _mc(arm_path, remote, "-n", "3", "--scheduler", dask_scheduler, *ctl)
    assert res.exit_code == 0, res.output
    rows = _numbers(serial / "results.csv")
    assert len(rows) == 3 * 2 * 2 and {r["status"] for r in rows} == {"ok"}
    assert rows == _numbers(local / "results.csv") == _numbers(remote / "results.csv")
    # the nominal model changes with the seed; PID does not use it, so its numbers do not
    gp = [r for r in rows if r["controller"] == "gp-nfttsm" and r["axis"] == "j1"]
    pid = [r for r in rows if r["controller"] == "pid" and r["axis"] == "j1"]
    assert len({r["set:plant.nominal.m1"] for r in gp}) == 3 and len({r["IAE"] for r in gp}) == 3
    assert len({r["IAE"] for r in pid}) == 1
    summary = (serial / "summary.md").read_text()
    assert "| gp-nfttsm | j1 | 3/3 |" in summary and "gpnft collect" in summary


def test_a_failing_sample_is_recorded_and_the_study_goes_on(tmp_path, arm_path):
    res = _mc(
        arm_path,
        tmp_path,
        "-n",
        "6",
        "-j",
        "1",
        "--controllers",
        "pid",
        "--set",
        "montecarlo.draw={plant.nominal.m1: 'normal(0.5, 1)'}",
    )
    assert res.exit_code == 0, res.output
    rows = [r for r in _rows(tmp_path / "results.csv") if r["axis"] == "j1"]
    bad = {s for s in range(6) if np.random.default_rng(s).normal(0.5, 1) <= 0}  # a mass <= 0 cannot load
    assert 0 < len(bad) < 6
    assert {int(r["seed"]) for r in rows if r["status"] == "failed"} == bad
    for r in rows:
        if int(r["seed"]) in bad:
            assert r["reason"].startswith(f"config: ConfigError: {arm_path}: field 'plant.nominal.m1': must be in [0.001, 1e6]")
            assert r["IAE"] == ""
        else:
            assert r["status"] == "ok" and float(r["IAE"]) > 0
    assert f"{6 - len(bad)} | 0 | {len(bad)} |" in (tmp_path / "summary.md").read_text()


@pytest.mark.parametrize("warm", ["none", "pilot"])
def test_the_printed_commands_rerun_a_sample_exactly(tmp_path, arm_path, warm):
    """Also with the pilot warm start (two rounds: the pilot starts the intermediate training; the
    rerun's gpnft collect gets it with --warm-start from the study's folder)."""
    sets = ["--set", f"montecarlo.warm_start={warm}", "--set", f"collect.rounds={2 if warm == 'pilot' else 1}"]
    res = _mc(arm_path, tmp_path / "mc", "-n", "2", "--seed", "4", "-j", "1", "--controllers", "gp-nfttsm", *sets)
    assert res.exit_code == 0, res.output
    assert (tmp_path / "mc" / "pilot_model.npz").exists() == (warm == "pilot")
    row = next(r for r in _rows(tmp_path / "mc" / "results.csv") if r["seed"] == "5" and r["axis"] == "j2")
    study = plan(arm_path, [*SMALL[1::2], *sets[1::2]], ["gp-nfttsm"], 2, 4, tmp_path / "mc")
    draws = [f"{t}={row['set:' + t]}" for t in study.targets]
    for cmd in study.rerun_commands(5, draws, "gp-nfttsm"):
        args = [a.replace("runs/rerun-5", str(tmp_path / "rerun")) for a in shlex.split(cmd)[1:]]
        out = runner.invoke(app, [*args, *(["-q"] if args[0] in ("collect", "run") else [])])
        assert out.exit_code == 0, out.output
    metrics = json.loads((tmp_path / "rerun" / "gp-nfttsm" / "metrics.json").read_text())
    assert metrics["axes"]["j2"]["IAE"] == float(row["IAE"])
    assert metrics["axes"]["j2"]["max_abs_u"] == float(row["max_abs_u"])


def test_parquet_holds_the_same_rows(tmp_path, arm_path):
    import pyarrow.parquet as pq

    res = _mc(arm_path, tmp_path, "-n", "2", "-j", "1", "--controllers", "nfttsm", "--set", "montecarlo.format=parquet")
    assert res.exit_code == 0, res.output
    table = pq.read_table(tmp_path / "results.parquet").to_pylist()
    rows = _rows(tmp_path / "results.csv")
    assert [r["seed"] for r in table] == [int(r["seed"]) for r in rows]
    assert [r["IAE"] for r in table] == [float(r["IAE"]) for r in rows]


def test_ctrl_c_keeps_finished_samples_closes_the_cluster_and_exits_130(tmp_path, arm_path):
    import psutil

    out = tmp_path / "mc"
    cmd = [sys.executable, "-m", "gpnft", "montecarlo", str(arm_path), "-n", "400", "-j", "2", "-o", str(out), "-q", *SMALL]
    proc = subprocess.Popen(  # SIGINT at its default in the child, whatever this run inherited (tests/_cli.py)
        [*cmd, "--controllers", "nfttsm"], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, preexec_fn=sigint_default
    )
    results = out / "results.csv"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and (not results.exists() or len(results.read_text().splitlines()) < 3):
        time.sleep(0.2)
    children = psutil.Process(proc.pid).children(recursive=True)
    assert children, "the local cluster's worker processes"
    proc.send_signal(signal.SIGINT)
    output = proc.communicate(timeout=120)[0].decode()
    assert proc.returncode == 130, output
    assert output.count("interrupted") == 1 and "interrupted (Ctrl-C): " in output and "continue with --resume" in output
    lines = results.read_text().splitlines()
    assert (len(lines) - 1) % 2 == 0 and 1 < len(lines) < 1 + 400 * 2  # whole samples only
    assert not list(out.glob("*.part")) and not (out / "summary.md").exists()
    gone, alive = psutil.wait_procs(children, timeout=30)
    assert not alive


def test_a_study_on_the_7_dof_arm(tmp_path, arm_path):
    draw = "montecarlo.draw={plant.nominal.mass_scale: 'uniform(0.6, 1.0)', simulation.q0: 'value + uniform(-0.05, 0.05)'}"
    args = ["montecarlo", str(arm_path.parent / "arm7.yaml"), "-o", str(tmp_path), "-q", "-n", "1", "-j", "1", *SMALL]
    res = runner.invoke(app, [*args, "--set", "simulation.duration=0.2", "--controllers", "gp-nfttsm,pid", "--set", draw])
    assert res.exit_code == 0, res.output
    rows = _rows(tmp_path / "results.csv")
    assert [r["axis"] for r in rows] == [f"j{i}" for i in range(1, 8)] * 2
    assert {r["status"] for r in rows} == {"ok"}
    q0 = load_scenario(arm_path.parent / "arm7.yaml").simulation.q0
    drawn = json.loads(rows[0]["set:simulation.q0"])
    assert len(drawn) == 7 and all(abs(a - b) <= 0.05 for a, b in zip(drawn, q0, strict=True))
