"""The Python API (gpnft.api, re-exported from gpnft): documented entry points that give the same
numbers as the CLI, raise the CLI's one-line errors, and keep ``import gpnft`` light."""

from __future__ import annotations

import inspect
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from _cli import invoke

import gpnft
from gpnft.errors import ConfigError, DataError, GpnftError

ROOT = Path(__file__).resolve().parent.parent
ARM = ROOT / "configs" / "arm.yaml"


def test_import_gpnft_is_light():
    """The entry points are imported on first use: ``import gpnft`` loads neither MuJoCo nor Rerun."""
    code = "import sys, gpnft; print(sorted(m for m in ('mujoco', 'rerun', 'sklearn', 'scipy') if m in sys.modules))"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


@pytest.mark.parametrize("name", gpnft.__all__)
def test_every_exported_name_resolves_and_is_documented(name):
    obj = getattr(gpnft, name)
    if callable(obj) and not isinstance(obj, type) and name != "__version__":
        assert inspect.getdoc(obj), name
        hints = inspect.signature(obj)
        assert all(p.annotation is not inspect.Parameter.empty for p in hints.parameters.values()), name


def test_unknown_attribute():
    with pytest.raises(AttributeError, match="module 'gpnft' has no attribute 'nope'"):
        gpnft.nope  # noqa: B018


def test_overrides_as_mapping_or_strings_agree():
    a = gpnft.load_scenario(ARM, {"simulation.duration": 0.5, "controllers.nfttsm.K_c": [7, 8]})
    b = gpnft.load_scenario(ARM, ["simulation.duration=0.5", "controllers.nfttsm.K_c=[7, 8]"])
    assert a.simulation.duration == b.simulation.duration == 0.5
    assert a.controllers.nfttsm.K_c == b.controllers.nfttsm.K_c == [7.0, 8.0]


def test_api_errors_are_the_cli_errors(tmp_path):
    with pytest.raises(ConfigError) as exc:
        gpnft.load_scenario(ARM, {"controllers.nfttsm.rho2": 0})
    res = invoke("run", ARM, "--set", "controllers.nfttsm.rho2=0", "-o", tmp_path / "o")
    assert res.output.strip() == f"error: {exc.value}"
    with pytest.raises(DataError, match="no such file"):
        gpnft.load_model(tmp_path / "missing.npz")
    sc = gpnft.load_scenario(ARM, {"simulation.duration": 0.1})
    with pytest.raises(GpnftError, match=r"samples: must be an integer in \[2, 1000000\], got 1"):
        gpnft.collect(sc, samples=1)


def test_run_gives_the_numbers_the_cli_writes(tmp_path):
    sc = gpnft.load_scenario(ARM, {"simulation.duration": 0.5})
    res = gpnft.run(sc, "nfttsm")
    assert res.rollout.ok and res.rollout.q.shape == (500, 2)
    cli = invoke("run", ARM, "--duration", 0.5, "-o", tmp_path, "-q", "--no-record")
    assert cli.exit_code == 0, cli.output
    written = json.loads((tmp_path / "metrics.json").read_text())
    for axis in ("j1", "j2"):
        for key in ("IAE", "ITAE", "e_ss", "effort_u2"):
            assert written["axes"][axis][key] == pytest.approx(res.metrics["axes"][axis][key], rel=1e-12)


def test_simulate_and_metrics_separately_equal_run():
    sc = gpnft.load_scenario(ARM, {"simulation.duration": 0.3})
    plant = gpnft.build_plant(sc)
    ro = gpnft.simulate(sc, gpnft.make_controller("pid", sc), plant=plant)
    m = gpnft.compute_metrics(ro)
    r = gpnft.run(sc, "pid", plant=plant)
    np.testing.assert_array_equal(ro.q, r.rollout.q)
    assert m["axes"] == r.metrics["axes"]


def test_collect_train_load_round_trip(tmp_path):
    sc = gpnft.load_scenario(ARM, {"simulation.duration": 0.3})
    data = gpnft.collect(sc, samples=40, rounds=1)
    assert data.X.shape == (40, 7) and data.Y.shape == (40, 2)
    gpnft.save_dataset(data, tmp_path / "d.npz")
    again = gpnft.load_dataset(tmp_path / "d.npz")
    np.testing.assert_array_equal(again.X, data.X)
    model = gpnft.train(again, ard=False, holdout=0.0)
    gpnft.save_model(model, tmp_path / "m.npz")
    loaded = gpnft.load_model(tmp_path / "m.npz")
    x = data.X[:5]
    np.testing.assert_allclose(loaded.predict(x)[0], model.predict(x)[0], rtol=1e-10, atol=1e-12)
    r_mem = gpnft.run(sc, "gp-nfttsm", model=model)
    r_file = gpnft.run(sc, "gp-nfttsm", model=tmp_path / "m.npz")
    np.testing.assert_allclose(r_mem.rollout.u, r_file.rollout.u, rtol=1e-9, atol=1e-9)


def test_compare_in_memory_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    sc = gpnft.load_scenario(ARM, {"simulation.duration": 0.2})
    results = gpnft.compare(sc, ["nfttsm", "pid"])
    assert [r.metrics["controller"] for r in results] == ["nfttsm", "pid"]
    assert list(tmp_path.iterdir()) == []


def test_api_functions_are_the_package_attributes():
    """``gpnft.simulate`` and ``gpnft.compare`` are the API functions; the modules they call live in
    the layers (gpnft.sim.loop, gpnft.studies.compare) and importing those changes nothing."""
    import gpnft.sim.loop  # noqa: F401
    import gpnft.studies.compare  # noqa: F401
    from gpnft import api
    from gpnft.sim.loop import Rollout

    assert gpnft.simulate is api.simulate and gpnft.compare is api.compare
    assert Rollout.__module__ == "gpnft.sim.loop"
