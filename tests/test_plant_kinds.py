"""The plant-kind registry: the docs' table lists it, and a new kind declared in a test (its sections,
its builder, one register call) loads, builds, describes and runs without touching any other file."""

import re
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
import pytest

from gpnft.config import PLANT_SECTIONS
from gpnft.config.checks import check, within
from gpnft.config.schema import scenario_schema
from gpnft.errors import ConfigError
from gpnft.plants import kinds
from gpnft.plants.base import Plant
from gpnft.plants.describe import describe
from gpnft.plants.scenario import scenario_from_dict

DOCS = Path(__file__).resolve().parents[1] / "docs" / "architecture.md"
BLOCK = """<mujoco><worldbody><body name="block"><joint name="x" type="slide" axis="1 0 0"/>
  <geom type="box" size="0.1 0.1 0.1" mass="1"/></body></worldbody><actuator><motor name="f" joint="x"/></actuator></mujoco>"""


@dataclass(frozen=True)
class BlockParams:
    """A block on a rail: its mass (kg)."""

    mass: float = field(default=1.0, metadata=check(within(0.01, 100.0)))


def _build(sc, with_payload):
    truth, nominal = sc.param_objects()
    specs = []
    for p in (truth, nominal):
        spec = mujoco.MjSpec.from_string(BLOCK)
        spec.option.gravity = [0.0, 0.0, 0.0]
        spec.geoms[0].mass = p.mass
        specs.append(spec)
    return kinds.PlantSpecs(*specs)


def test_docs_table_lists_every_registered_kind():
    rows = dict(re.findall(r"^\| `(\w+)` \| (.+) \|$", DOCS.read_text(encoding="utf-8"), flags=re.M))
    assert rows == {k.name: k.description for k in kinds.PLANT_KINDS.values()}


@pytest.fixture
def block_kind():
    kind = kinds.register(kinds.PlantKind("block", "a block on a rail (test only)", _build, BlockParams, BlockParams))
    yield kind
    del kinds.PLANT_KINDS["block"], PLANT_SECTIONS["block"]


def test_a_new_kind_needs_only_its_declaration(block_kind):
    from gpnft.sim.runner import make_controller, run_controller

    nfttsm = {"alpha": 3.0, "beta": 3.0, "p": 0.7, "e": 1.1111111111111112, "r": 1.2, "rho1": 0.3333333333333333,
              "rho2": 1.2, "rho3": 0.75, "rho4": 2.0, "rho5": 2.0, "rho6": 2.0, "eps": 0.01, "K_c": 5.0}  # fmt: skip
    sc = scenario_from_dict(
        {
            "name": "block",
            "description": "test",
            "axes": ["x"],
            "plant": {"kind": "block", "model": "-", "truth": {"mass": 2.0}, "nominal": {"mass": 1.5}},
            "simulation": {"dt": 0.001, "duration": 0.3, "q0": 0.1, "qd0": 0.0},
            "disturbance": "0.1*sin(t)",
            "reference": "0.2*sin(t)",
            "controllers": {"nfttsm": nfttsm, "pid": {"kp": 20.0, "ki": 2.0, "kd": 1.0}},
            "metrics": {"position_threshold": 1e-3, "velocity_threshold": 1e-2},
        }  # fmt: skip
    )
    plant = Plant(sc)
    H, _ = plant.true_mass_and_bias(np.zeros(1), np.zeros(1))
    assert H[0, 0] == pytest.approx(2.0) and plant.nominal.model.body_mass[1] == pytest.approx(1.5)
    assert "- plant: block (a block on a rail (test only))" in describe(sc)
    assert "block" in scenario_schema()["definitions"]["PlantConfig"]["properties"]["kind"]["enum"]
    assert run_controller(sc, make_controller("nfttsm", sc), plant=plant).rollout.ok
    with pytest.raises(ConfigError, match=r"field 'plant.truth.mass': must be in \(0.01, 100\], got 0.0"):
        scenario_from_dict({**sc.raw, "plant": {**sc.raw["plant"], "truth": {"mass": 0.0}}})
