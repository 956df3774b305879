"""Extending gpnft without editing it (issue 30): what is registered after import is seen by every
consumer, and the configuration layer knows the built-in catalogue without a side-effect import.

Real registrations and real runs (short horizons), no mocks; each test removes what it registered.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import gpnft
from gpnft.config import read_raw
from gpnft.config.scenarios import resolve
from gpnft.config.schema import scenario_schema
from gpnft.controllers import CONTROLLER_NAMES, registry
from gpnft.controllers.estimators import NoEstimate
from gpnft.controllers.registry import ALL_ESTIMATORS, ControllerSpec, EstimatorKind, register, register_estimator, unregister
from gpnft.errors import ConfigError, GpnftError
from gpnft.plants.scenario import load_scenario
from tests.conftest import ROOT

SHORT = "simulation.duration=0.2"


class HalfPrevious(NoEstimate):
    """d̂_k = ½ (q''_k-1 - a_k-1): half of the last step's lumped disturbance, from the measured
    acceleration and the law's nominal acceleration (a time-delay estimate at half weight)."""

    name = "half-previous"

    def prepare(self, n, dt, u_low, u_high) -> None:
        super().prepare(n, dt, u_low, u_high)
        self.a = np.zeros(n)
        self.have = False
        self.calls = 0

    def predict_step(self, x, mean_out, var_out) -> None:
        self.calls += 1
        if self.have:
            np.subtract(x.qdd_last, self.a, out=mean_out)
            mean_out *= 0.5
        else:
            mean_out[:] = 0.0
        var_out[:] = 0.0

    def after_step(self, x, u, a) -> None:
        self.a[:] = a
        self.have = True


@pytest.fixture
def half_previous():
    """An estimator registered after every law was declared (as a user's module would)."""
    made = []

    def factory(scenario, gp):
        made.append(HalfPrevious())
        return made[-1]

    register_estimator(EstimatorKind("half-previous", factory, False, (), "half of last step's d (test only)"))
    yield made
    del registry.ESTIMATORS["half-previous"]


def _with_combination(law: str, name: str = "my-half", *extra: str):
    return load_scenario(
        "arm",
        [SHORT, f"controllers.combinations.{name}.law={law}", f"controllers.combinations.{name}.estimator=half-previous", *extra],
    )


def test_a_later_estimator_is_in_the_live_names(half_previous):
    assert "half-previous" in ALL_ESTIMATORS and ALL_ESTIMATORS[-1] == "half-previous"
    assert (
        "half-previous"
        in registry.annotate_schema(scenario_schema())["definitions"]["CombinationConfig"]["properties"]["estimator"]["enum"]
    )


def test_every_law_that_takes_all_estimators_accepts_a_later_one(half_previous):
    open_laws = [name for name, law in registry.LAWS.items() if law.estimators is ALL_ESTIMATORS]
    assert set(open_laws) >= {"nfttsm", "ntsm41"}
    for name, law in registry.LAWS.items():
        if name in open_laws:
            sc = _with_combination(name)
            spec = registry.lookup("my-half", sc)
            assert (spec.law, spec.estimator) == (name, "half-previous")
        else:  # a law with a fixed list keeps refusing it, with the names it takes
            refused = rf"law '{name}' takes the estimators {', '.join(law.estimators)}, not 'half-previous'"
            with pytest.raises(GpnftError, match=refused):
                _with_combination(name)


@pytest.mark.parametrize("law", ["nfttsm", "ntsm41"])
def test_a_scenario_using_the_later_estimator_runs(half_previous, law):
    sc = _with_combination(law)
    result = gpnft.run(sc, "my-half")
    assert result.rollout.ok
    (est,) = half_previous
    assert est.calls == sc.steps and est.have  # it was asked at every step and told every step's a
    assert np.isfinite(result.rollout.mu).all() and np.abs(result.rollout.mu[1:]).max() > 0


def test_a_later_preset_of_a_later_estimator_is_a_controller_name(half_previous, tmp_path):
    register(ControllerSpec("half-nfttsm", "law (25) with half of the last step's d (test only)", "nfttsm", "half-previous"))
    try:
        assert "half-nfttsm" in CONTROLLER_NAMES and "half-nfttsm" in gpnft.CONTROLLER_NAMES
        assert "half-nfttsm" in registry.help_text()
        sc = load_scenario("arm", [SHORT, "collect.controller=half-nfttsm"])  # the data-collection controller, too
        assert sc.collect.controller == "half-nfttsm"
        ds = gpnft.collect(sc, samples=20)  # round 2 under gp-nfttsm, built by the registry on round 1's GP
        assert ds.meta["rounds"] == ["half-nfttsm", "gp-nfttsm"] and len(ds.X) == 20
    finally:
        unregister("half-nfttsm")
    assert "half-nfttsm" not in CONTROLLER_NAMES
    with pytest.raises(ConfigError, match=r"field 'collect.controller': got 'half-nfttsm', allowed: 'gp-nfttsm', 'nfttsm'"):
        load_scenario("arm", [SHORT, "collect.controller=half-nfttsm"])


def test_the_live_names_read_as_the_tuples_they_were():
    assert CONTROLLER_NAMES == tuple(registry.CONTROLLERS) and len(CONTROLLER_NAMES) == len(registry.CONTROLLERS)
    assert CONTROLLER_NAMES[:2] == ("gp-nfttsm", "nfttsm") and repr(CONTROLLER_NAMES).startswith("('gp-nfttsm', ")
    assert tuple(ALL_ESTIMATORS) == tuple(registry.ESTIMATORS) and ALL_ESTIMATORS + ("x",) == (*registry.ESTIMATORS, "x")


FRESH = """
import json, sys
from gpnft import config
data = json.loads(sys.stdin.read())
assert not [m for m in sys.modules if m.startswith("gpnft.plants")], "imported gpnft.plants before asked"
sc = config.parse_scenario(data, "plain-dict")
from gpnft.config.schema import scenario_schema
kinds = scenario_schema()["definitions"]["PlantConfig"]["properties"]["kind"]["enum"]
print(json.dumps({"kind": sc.plant.kind, "truth": type(sc.param_objects()[0]).__name__, "sections": list(config.PLANT_SECTIONS),
                  "schema": kinds, "steps": sc.steps}))
"""


def test_parse_scenario_alone_knows_every_plant_kind():
    """A fresh interpreter, a plain mapping, nothing imported but gpnft.config: the kinds are there."""
    from gpnft.plants import kinds

    data, _ = read_raw(resolve("arm"))
    r = subprocess.run(
        [sys.executable, "-c", FRESH], input=json.dumps(data), capture_output=True, text=True, cwd=ROOT, check=False
    )
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads(r.stdout)
    assert out["kind"] == "two_link_arm" and out["truth"] == "ArmParams" and out["steps"] > 0
    assert out["sections"] == out["schema"] == list(kinds.PLANT_KINDS)


def test_an_unknown_kind_lists_the_kinds_in_a_fresh_interpreter():
    data, _ = read_raw(resolve("arm"))
    data["plant"]["kind"] = "nope"
    code = (
        "import json, sys\nfrom gpnft import config\n"
        "try:\n    config.parse_scenario(json.loads(sys.stdin.read()))\nexcept Exception as exc:\n    print(exc)\n"
    )
    r = subprocess.run(
        [sys.executable, "-c", code], input=json.dumps(data), capture_output=True, text=True, cwd=ROOT, check=False
    )
    assert r.returncode == 0, r.stderr[-2000:]
    assert "field 'plant.kind': got 'nope', allowed: 'two_link_arm', 'cw_chaser', 'mjcf'" in r.stdout
