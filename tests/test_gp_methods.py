"""The GP-method registry (gpnft/gp/methods.py): every reader uses it, and the sparse default is
as good as the exact GP in closed loop."""

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from gpnft.errors import ConfigError
from gpnft.gp.methods import GP_METHODS, offline_predictor
from gpnft.gp.models import make_gp_model
from gpnft.gp.online import OnlineGP
from gpnft.gp.sparse import SparseGP
from gpnft.plants.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def arm_model():
    """The arm's Algorithm 1 on a 3 s horizon, 300 samples, one round, trained as `gpnft train` does."""
    from gpnft.gp.exact import train_gp
    from gpnft.sim.collect import collect

    sc = load_scenario("arm", ["simulation.duration=3.0", "collect.samples=300", "collect.rounds=1", "gp.fit_points=150"])
    ds = collect(sc, sc.collect.samples, sc.collect.strategy, sc.collect.seed, log=lambda *_: None)
    return sc, train_gp(ds.X, ds.Y, ds.meta, seed=0, log=lambda *_: None, **ds.meta["gp_defaults"])


def with_gp(sc, **kw):
    return dataclasses.replace(sc, gp=dataclasses.replace(sc.gp, **kw))


def test_each_method_builds_its_gp_model(arm_model):
    sc, gp = arm_model
    assert make_gp_model(with_gp(sc, method="exact"), gp) is gp
    assert isinstance(make_gp_model(with_gp(sc, method="sparse"), gp), SparseGP)
    a = make_gp_model(with_gp(sc, method="online"), gp)
    b = make_gp_model(with_gp(sc, method="exact", online=True), gp)  # the older spelling
    assert isinstance(a, OnlineGP) and isinstance(b, OnlineGP)
    Xq = np.random.default_rng(0).normal(size=(5, len(gp.x_mean)))
    np.testing.assert_array_equal(a.predict(Xq)[0], b.predict(Xq)[0])
    assert isinstance(make_gp_model(with_gp(sc, method="online"), None), OnlineGP)  # cold start
    # data collection's GP rounds never learn online: the online method stands in with the sparse predictor
    assert isinstance(offline_predictor(with_gp(sc, method="online"), gp), SparseGP)
    assert offline_predictor(with_gp(sc, method="exact"), gp) is gp


def test_unknown_method_is_a_one_line_error_naming_the_registry(arm_path):
    with pytest.raises(ConfigError, match=r"arm.yaml: field 'gp.method': got 'fitc', allowed: exact, sparse, online$"):
        load_scenario(arm_path, ["gp.method=fitc"])


def test_the_docs_table_lists_every_method():
    text = (ROOT / "docs" / "gp-speed.md").read_text(encoding="utf-8")
    for m in GP_METHODS.values():
        assert f"| `{m.name}` | {m.description} |" in text, m.name


def test_the_schema_enum_is_the_registry(tmp_path):
    import json

    from typer.testing import CliRunner

    from gpnft.cli import app

    out = tmp_path / "s.json"
    assert CliRunner().invoke(app, ["schema", "-o", str(out)]).exit_code == 0
    gp = json.loads(out.read_text())["definitions"]["GPConfig"]["properties"]["method"]
    assert gp["enum"] == list(GP_METHODS)


def test_sparse_closed_loop_iae_equals_the_exact_gps_within_1_percent(arm_model):
    """The arm under GP-NFTTSM with the exact and with the sparse predictor (default gp.size):
    IAE per joint within 1 % (the condition for making sparse the default)."""
    from gpnft.sim.runner import make_controller, run_controller

    sc, gp = arm_model
    iae = {}
    for method in ("exact", "sparse"):
        s = with_gp(sc, method=method, variance_every=1)
        ro = run_controller(s, make_controller("gp-nfttsm", s, gp)).rollout
        assert ro.ok
        iae[method] = np.abs(ro.pos_error).sum(0) * ro.dt
    np.testing.assert_allclose(iae["sparse"], iae["exact"], rtol=0.01)
