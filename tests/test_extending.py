"""Extending gpnft without editing it: what is registered after import is seen by every consumer, and
the configuration layer knows the built-in catalogue without a side-effect import.

Real registrations and real runs (short horizons), no mocks; each test removes what it registered.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
import pytest
import yaml
from rerun.chunk import RrdReader

import gpnft
from gpnft.config import PLANT_SECTIONS, read_raw
from gpnft.config.checks import check as config_check
from gpnft.config.checks import within
from gpnft.config.scenarios import resolve
from gpnft.config.schema import scenario_schema
from gpnft.controllers import CONTROLLER_NAMES, registry
from gpnft.controllers.base import StepInput
from gpnft.controllers.estimators import NoEstimate, StepGP
from gpnft.controllers.registry import ALL_ESTIMATORS, ControllerSpec, EstimatorKind, register, register_estimator, unregister
from gpnft.errors import ConfigError, DataError, GpnftError
from gpnft.files import json_default, write_npz
from gpnft.gp import methods as gp_methods
from gpnft.gp.exact import GPModel, check_meta_compatible
from gpnft.gp.features import FeatureWriter
from gpnft.gp.io import load_npz
from gpnft.gp.methods import GPModelProtocol
from gpnft.gp.models import make_gp_model
from gpnft.plants import kinds
from gpnft.plants.base import Plant
from gpnft.plants.scenario import load_scenario
from gpnft.sim.loop import simulate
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


# ----------------------------------------------------------------------------- a controller with its own section

CTPD_MODULE = '''
"""Computed-torque PD with its own parameter section, controllers.ctpd (one module: section, law, registration)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gpnft.config import controller_section
from gpnft.config.checks import check as _check
from gpnft.config.checks import positive
from gpnft.controllers.base import Controller
from gpnft.controllers.registry import ControllerSpec, register
from gpnft.errors import ConfigError


@controller_section("ctpd")
@dataclass(frozen=True)
class CTPDConfig:
    """Computed torque on the nominal model: with it exact, e'' + kd e' + kp e = 0 per axis."""

    kp: list[float] = field(metadata=_check(positive))  # 1/s^2
    kd: list[float] = field(metadata=_check(positive))  # 1/s

    def check(self, source: str) -> None:
        for i, (p, d) in enumerate(zip(self.kp, self.kd)):
            if d * d < 4.0 * p:
                raise ConfigError(source, f"controllers.ctpd.kd[{i}]", "must satisfy kd^2 >= 4 kp (no overshoot)")


class CTPD(Controller):
    name = "ctpd"
    has_surface = False

    def __init__(self, cfg: CTPDConfig):
        self.cfg = cfg

    def reset(self, n, dt, u_low, u_high):
        super().reset(n, dt, u_low, u_high)
        self.kp, self.kd = np.asarray(self.cfg.kp, float), np.asarray(self.cfg.kd, float)
        self.v, self.tmp = np.zeros(n), np.zeros(n)

    def compute(self, x, u):
        np.subtract(x.q, x.qr, out=self.tmp)
        np.multiply(self.kp, self.tmp, out=self.v)
        np.subtract(x.qd, x.qrd, out=self.tmp)
        self.tmp *= self.kd
        self.v += self.tmp
        np.subtract(x.qrdd, self.v, out=self.v)
        np.dot(x.H0, self.v, out=u)
        u += x.bias0
        np.clip(u, self.u_low, self.u_high, out=u)

    def params(self):
        return {"law": "computed-torque PD", "kp": list(self.cfg.kp), "kd": list(self.cfg.kd)}


register(ControllerSpec("ctpd", "computed-torque PD (test only)", factory=lambda sc, gp: CTPD(sc.controllers.ctpd),
                        sections=("ctpd",), knobs={"gain": ("ctpd.kp", "ctpd.kd")}))
'''

CTPD_SETTINGS = ["controllers.ctpd.kp=[100, 64]", "controllers.ctpd.kd=[20, 16]"]  # critically damped: ω = 10, 8 rad/s
EXACT_NOMINAL = [f"plant.nominal.{k}={v}" for k, v in (("m1", 2.0), ("l1", 0.35), ("m2", 0.85), ("l2", 0.31))] + ["disturbance=0"]


@pytest.fixture
def ctpd_module(tmp_path, monkeypatch):
    """The controller's module, as a user writes it, imported by name from their own folder."""
    import importlib

    from gpnft.config import CONTROLLER_SECTIONS

    (tmp_path / "my_ctpd.py").write_text(CTPD_MODULE)
    monkeypatch.syspath_prepend(str(tmp_path))
    module = importlib.import_module("my_ctpd")
    yield module
    unregister("ctpd")
    del CONTROLLER_SECTIONS["ctpd"]
    sys.modules.pop("my_ctpd", None)


def test_a_controller_with_its_own_section_is_in_the_scenario_schema_and_describe(ctpd_module):
    from typer.testing import CliRunner

    from gpnft.cli import app

    sc = load_scenario("arm", [SHORT, *CTPD_SETTINGS])
    assert isinstance(sc.controllers.ctpd, ctpd_module.CTPDConfig) and sc.controllers.ctpd.kp == [100.0, 64.0]
    assert load_scenario("arm", [SHORT]).controllers.ctpd is None  # optional: a scenario without it still loads
    with pytest.raises(ConfigError, match=r"field 'controllers.ctpd.kd\[1\]': must satisfy kd\^2 >= 4 kp \(no overshoot\)"):
        load_scenario("arm", [SHORT, "controllers.ctpd.kp=[100, 64]", "controllers.ctpd.kd=[20, 15]"])
    with pytest.raises(ConfigError, match=r"field 'controllers.ctpd.kp': must be > 0, got \[-1.0, 64.0\]"):
        load_scenario("arm", [SHORT, "controllers.ctpd.kp=[-1, 64]", "controllers.ctpd.kd=[20, 16]"])
    with pytest.raises(ConfigError, match=r"field 'controllers.ctpd.kp': expected 1 or 2 values \(one per axis\), got 3"):
        load_scenario("arm", [SHORT, "controllers.ctpd.kp=[1, 2, 3]", "controllers.ctpd.kd=[20, 16]"])
    defs = scenario_schema()["definitions"]
    assert "ctpd" in defs["ControllersConfig"]["properties"] and set(defs["CTPDConfig"]["properties"]) == {"kp", "kd"}
    assert defs["CTPDConfig"]["properties"]["kp"]["anyOf"][0]["anyOf"][0]["exclusiveMinimum"] == 0
    r = CliRunner().invoke(app, ["describe", "arm", *(a for s in CTPD_SETTINGS for a in ("--set", s))])
    assert r.exit_code == 0, r.output
    assert "| `ctpd` | own | none | controllers.ctpd | no | yes |" in r.output
    assert "`controllers.ctpd`: kp = [100, 64], kd = [20, 16]" in r.output
    r = CliRunner().invoke(app, ["describe", "arm"])
    assert "| `ctpd` | own | none | controllers.ctpd | no | no: controllers.ctpd not configured |" in r.output


def test_a_controller_with_its_own_section_runs_through_compare_and_meets_its_closed_form(ctpd_module, tmp_path):
    """With the nominal model equal to the truth and no disturbance, computed torque makes each axis'
    error obey e'' + kd e' + kp e = 0; critically damped (kd = 2 ω, kp = ω²) from e(0), e'(0):
    e(t) = (e0 + (e'0 + ω e0) t) exp(-ω t). The loop's zero-order hold and MuJoCo's semi-implicit Euler
    step are first-order accurate: the difference is O(dt) times the error's scale."""
    sc = load_scenario("arm", ["simulation.duration=1.0", *CTPD_SETTINGS, *EXACT_NOMINAL])
    res = gpnft.compare(sc, ["ctpd", "nfttsm"], out=tmp_path / "c", record=False)
    assert [r.metrics["controller"] for r in res] == ["ctpd", "nfttsm"]
    assert "| ctpd |" in (tmp_path / "c" / "table.md").read_text()
    errors = []
    for rollout in (res[0].rollout, gpnft.run(dataclasses.replace(sc, simulation=half_step(sc)), "ctpd").rollout):
        e, ed0 = rollout.q - rollout.qr, (rollout.qd - rollout.qrd)[0]
        w = np.sqrt(np.asarray(sc.controllers.ctpd.kp))
        t = rollout.t[:, None]
        closed = (e[0] + (ed0 + w * e[0]) * t) * np.exp(-w * t)
        scale = np.abs(e[0]) + np.abs(ed0) / w
        errors.append(np.abs(e - closed).max(axis=0) / (w * scale))
    # first order: within dt of the closed form (in units of ω·scale), and half of it at dt/2
    dt = sc.simulation.dt
    assert np.all(errors[0] <= dt) and np.all(errors[1] <= dt / 2)
    np.testing.assert_allclose(errors[0] / errors[1], 2.0, rtol=0.1)


def half_step(sc):
    return dataclasses.replace(sc.simulation, dt=sc.simulation.dt / 2)


# ----------------------------------------------------------------------------- a plant kind with its own hooks

PUSHED_SLIDER = '''
"""A mass on a frictionless rail, pushed along it by a constant force (test only): the whole kind is
this module (sections, builder, external force, recording entities, camera) plus one register call."""

from dataclasses import dataclass, field

import mujoco
import numpy as np
import rerun as rr

from gpnft.config.checks import check, within
from gpnft.plants import kinds
from gpnft.plants.scene import KindScene

XML = """<mujoco><option gravity="0 0 0"/><worldbody><body name="slider"><joint name="x" type="slide" axis="1 0 0"/>
  <geom type="box" size="0.1 0.1 0.1" mass="1"/></body></worldbody><actuator><motor name="f" joint="x"/></actuator></mujoco>"""
ARROW_SCALE = 0.1  # m of arrow per N
CAMERA = {"position": [0.0, -3.0, 0.5], "look_target": [0.0, 0.0, 0.0], "eye_up": [0.0, 0.0, 1.0]}


@dataclass(frozen=True)
class SliderParams:
    """The slider's mass (kg) and the push on it (N, along the rail; the truth's only matters)."""

    mass: float = field(default=1.0, metadata=check(within(0.01, 100.0)))
    push: float = field(default=0.0, metadata=check(within(-100.0, 100.0)))


def build(sc, with_payload):
    specs = []
    for p in sc.param_objects():
        spec = mujoco.MjSpec.from_string(XML)
        spec.geoms[0].mass = p.mass
        specs.append(spec)
    return kinds.PlantSpecs(*specs, kind_data=sc.param_objects()[0].push)


def push_forces(plant, t, source):
    """forces(k): the push as xfrc_applied on the slider (N), the same every step."""
    push = plant.kind_data
    if push == 0.0:
        return None
    xfrc = plant.data.xfrc_applied[mujoco.mj_name2id(plant.model, mujoco.mjtObj.mjOBJ_BODY, "slider")]

    def forces(k):
        xfrc[0] = push

    return forces


class RailScene(KindScene):
    """The rail (static) and the push as an arrow at the slider (per run); no reference ghost."""

    ghost_reference = False

    def begin(self, out):
        out.static("/world/rail", rr.LineStrips3D([[[-2.0, 0.0, 0.0], [2.0, 0.0, 0.0]]], colors=[(120, 120, 120)]))

    def chunk(self, out, root, ro, idx):
        push = ro.scenario.param_objects()[0].push
        origins = np.zeros((len(idx), 3))
        origins[:, 0] = ro.q[idx, 0]
        vectors = np.zeros((len(idx), 3))
        vectors[:, 0] = ARROW_SCALE * push
        out.columns(f"{root}/push", ro.scene_t, rr.Arrows3D.columns(origins=origins, vectors=vectors))


KIND = kinds.register(
    kinds.PlantKind(
        "pushed_slider",
        "a mass on a frictionless rail pushed by a constant force (test only)",
        build,
        SliderParams,
        SliderParams,
        external_forces=push_forces,
        camera=CAMERA,
        scene=RailScene(),
    )
)
'''


class Idle(gpnft.Controller):
    """u = 0: the slider moves under the push alone."""

    name = "idle"
    has_surface = False

    def compute(self, x, u):
        u[:] = 0.0


def _slider_yaml(tmp_path, mass: float, push: float) -> Path:
    nfttsm = {"alpha": 3.0, "beta": 3.0, "p": 0.7, "e": 1.1111111111111112, "r": 1.2, "rho1": 0.3333333333333333,
              "rho2": 1.2, "rho3": 0.75, "rho4": 2.0, "rho5": 2.0, "rho6": 2.0, "eps": 0.01, "K_c": 5.0}  # fmt: skip
    data = {
        "name": "slider",
        "description": "a pushed slider (test only)",
        "axes": ["x"],
        "plant": {"kind": "pushed_slider", "model": "-", "truth": {"mass": mass, "push": push}, "nominal": {"mass": mass}},
        "simulation": {"dt": 0.001, "duration": 0.5, "q0": 0.0, "qd0": 0.0},
        "disturbance": "0",
        "reference": "0",
        "controllers": {"nfttsm": nfttsm, "pid": {"kp": 20.0, "ki": 2.0, "kd": 1.0}},
        "metrics": {"position_threshold": 1e-3, "velocity_threshold": 1e-2},
    }
    path = tmp_path / "slider.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


@pytest.fixture
def pushed_slider(tmp_path):
    """The kind as a user's module: written to a file, imported (its register call runs), taken back after."""
    source = tmp_path / "pushed_slider.py"
    source.write_text(PUSHED_SLIDER, encoding="utf-8")
    spec = importlib.util.spec_from_file_location("pushed_slider", source)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    yield module
    kinds.unregister("pushed_slider")
    assert "pushed_slider" not in kinds.PLANT_KINDS and "pushed_slider" not in PLANT_SECTIONS


def test_a_kind_with_an_external_force_moves_as_the_closed_form_says(pushed_slider, tmp_path):
    """x(t) = F t²/2m: within MuJoCo's semi-implicit Euler step (x_k = (F/m) dt² k(k+1)/2 exactly), and
    with the same force applied by hand through xfrc_applied, bit for bit."""
    mass, push = 2.0, 3.0
    sc = load_scenario(_slider_yaml(tmp_path, mass, push))
    assert sc.plant.kind == "pushed_slider" and sc.param_objects()[0].push == push
    plant = Plant(sc)
    ro = simulate(sc, Idle(), plant=plant)
    assert ro.ok and np.all(ro.u == 0.0)
    k, dt, a = np.arange(ro.steps), sc.simulation.dt, push / mass
    np.testing.assert_allclose(ro.q[:, 0], a * dt**2 * k * (k + 1) / 2, rtol=1e-12, atol=1e-15)  # q[k]: before step k
    np.testing.assert_allclose(ro.qd[:, 0], a * dt * k, rtol=1e-12, atol=1e-15)
    t = ro.t
    assert np.all(np.abs(ro.q[:, 0] - push * t**2 / (2 * mass)) <= a * t * dt / 2 + 1e-15)  # the continuous closed form
    by_hand = mujoco.MjData(plant.model)  # MuJoCo alone, the same force written by hand
    body = mujoco.mj_name2id(plant.model, mujoco.mjtObj.mjOBJ_BODY, "slider")
    q = []
    for _ in range(ro.steps):
        q.append(by_hand.qpos[0])
        by_hand.xfrc_applied[body, 0] = push
        mujoco.mj_step(plant.model, by_hand)
    assert np.array_equal(ro.q[:, 0], q)
    # without the push the slider stays put: the force is the kind's, nothing else moves it
    still = simulate(load_scenario(_slider_yaml(tmp_path, mass, 0.0)), Idle())
    assert np.all(still.q == 0.0)


def test_a_kind_with_its_own_recording_entities_and_camera(pushed_slider, tmp_path):
    from gpnft.recording import scene_eye
    from tests.test_recording import read

    sc = load_scenario(_slider_yaml(tmp_path, 2.0, 3.0))
    plant = Plant(sc)
    ro = simulate(sc, Idle(), plant=plant)
    path = gpnft.write_recording(tmp_path / "slider.rrd", [ro], plant.model)
    rows, static, batches, views, _ = read(path)
    assert "/world/rail" in static  # the kind's static entity
    assert rows["/world/idle/push"] == len(ro.scene_t) > 0  # its per-run entity, one row per scene row
    assert not any(p.startswith("/world/reference") for p in rows)  # ghost_reference = False
    assert any(p.startswith("/world/idle/bodies/") for p in rows)  # the bodies, as for every kind
    assert scene_eye("pushed_slider", plant.model) == pushed_slider.CAMERA
    reader = RrdReader(path)
    vectors = [
        v
        for ch in reader.stream().collect().stream()
        if ch.entity_path == "/world/idle/push"
        for name in ch.to_record_batch().schema.names
        if name.endswith("Arrows3D:vectors")
        for v in ch.to_record_batch().column(name).to_pylist()
    ]
    assert len(vectors) == len(ro.scene_t) and all(np.allclose(v, [[0.3, 0.0, 0.0]]) for v in vectors)


def test_a_kind_without_task_space_refuses_a_task_reference_naming_the_kinds_that_take_one(pushed_slider, tmp_path):
    data = yaml.safe_load(_slider_yaml(tmp_path, 1.0, 1.0).read_text(encoding="utf-8"))
    data["reference"] = {"frame": "slider", "position": ["0", "0", "0"]}
    refused = r"field 'reference': a task-space reference \(frame, position\) needs plant.kind: mjcf$"
    with pytest.raises(ConfigError, match=refused):
        gpnft.scenario_from_dict(data, "slider")


# ----------------------------------------------------------------------------- a GP method defined here


class KernelRidge(GPModelProtocol):
    """Kernel ridge regression of d on the trained GP's inputs, one output at a time, in the exact GP's
    standardised units: f_j(x) = y_mean_j + y_std_j k_j(x, X) . alpha_j, alpha_j = (K_j + lam_j I)^-1 y_j,
    with k_j the GP's squared-exponential kernel and lam_j = its noise + 1e-10 (the exact model's diagonal).
    That is the GP's posterior mean, by another route (no Cholesky factor, no variance: var = 0)."""

    method = "krr"
    format = "test-krr/1"
    instances: list[KernelRidge] = []

    def __init__(self, X, alpha, x_mean, x_std, y_mean, y_std, constant, length_scale, meta):
        self.X, self.alpha, self.x_mean, self.x_std, self.y_mean, self.y_std = X, alpha, x_mean, x_std, y_mean, y_std
        self.constant, self.length_scale, self.meta = constant, length_scale, meta
        self.calls = 0
        KernelRidge.instances.append(self)

    @classmethod
    def from_gp(cls, gp: GPModel) -> KernelRidge:
        Xn, Yn = gp.Xn, gp.Yn
        c = np.array([o.constant for o in gp.outputs])
        ls = np.stack([o.length_scale for o in gp.outputs])
        alpha = np.zeros_like(Yn)
        for j, o in enumerate(gp.outputs):
            K = c[j] * np.exp(-0.5 * _sqdist(Xn / ls[j], Xn / ls[j]))
            alpha[:, j] = np.linalg.solve(K + (o.noise + 1e-10) * np.eye(len(Xn)), Yn[:, j])
        meta = {**gp.meta, "format": cls.format, "method": cls.method}
        return cls(gp.X, alpha, gp.x_mean, gp.x_std, gp.y_mean, gp.y_std, c, ls, meta)

    def predict(self, Xq, return_var=True):
        Z, Xn = (np.atleast_2d(Xq) - self.x_mean) / self.x_std, (self.X - self.x_mean) / self.x_std
        k = [c * np.exp(-0.5 * _sqdist(Z / ls, Xn / ls)) for c, ls in zip(self.constant, self.length_scale, strict=True)]
        mean = np.stack([kj @ self.alpha[:, j] for j, kj in enumerate(k)], axis=1)
        return mean * self.y_std + self.y_mean, np.zeros_like(mean)

    def prepare(self, n):
        self._writer = FeatureWriter(self.meta["features"], n, self.meta.get("phase_periods"))
        self._feat = np.zeros(self._writer.size)

    def predict_step(self, x, mean_out, var_out):
        self.calls += 1
        self._writer.write(x, self._feat)
        mean_out[:] = self.predict(self._feat)[0][0]
        var_out[:] = 0.0

    def info(self):
        return dict(self.meta)

    def check_compatible(self, scenario, path):
        check_meta_compatible(self.meta, scenario, path)

    def save(self, path):
        arrays = {k: getattr(self, k) for k in ("X", "alpha", "x_mean", "x_std", "y_mean", "y_std", "constant", "length_scale")}
        return write_npz(path, **arrays, meta=np.array(json.dumps(self.meta, default=json_default)))

    @classmethod
    def load(cls, path):
        ndim = {"X": 2, "alpha": 2, "x_mean": 1, "x_std": 1, "y_mean": 1, "y_std": 1, "constant": 1, "length_scale": 2}
        a, meta = load_npz(path, ndim)
        assert meta["format"] == cls.format
        return cls(*(a[k] for k in ndim), meta)


def _sqdist(A, B):
    return np.sum(A * A, 1)[:, None] + np.sum(B * B, 1)[None, :] - 2.0 * A @ B.T


@pytest.fixture
def kernel_ridge():
    """The method registered after import, as a user's module would: its name, fit, model class (format, save, load)."""
    KernelRidge.instances.clear()
    fit = lambda sc, model: KernelRidge.from_gp(model) if isinstance(model, GPModel) else model  # noqa: E731
    gp_methods.register(gp_methods.GPMethod("krr", "kernel ridge regression, the GP's kernel (test only)", (), fit, KernelRidge))
    yield KernelRidge.instances
    gp_methods.unregister("krr")


def test_a_later_gp_method_is_trained_saved_loaded_and_run(kernel_ridge, tmp_path):
    assert list(gp_methods.GP_METHODS)[-1] == "krr" and gp_methods.for_format("test-krr/1").name == "krr"
    assert gp_methods.annotate_schema(scenario_schema())["definitions"]["GPConfig"]["properties"]["method"]["enum"][-1] == "krr"
    sc = load_scenario("arm", [SHORT, "gp.method=krr", "collect.rounds=2", "gp.fit_points=0"])
    # Algorithm 1's second round runs gp-nfttsm on the registered method's model of the round-1 GP
    ds = gpnft.collect(sc, samples=40)
    assert ds.meta["rounds"] == ["nfttsm", "gp-nfttsm"] and len(kernel_ridge) == 1 and kernel_ridge[0].calls == sc.steps
    gp = gpnft.train(ds, holdout=0.0)
    krr = make_gp_model(sc, gp)  # gp.method: krr, fitted on the trained GP
    assert isinstance(krr, KernelRidge)
    # the closed form: the ridge normal equations (K + lam I) alpha = y hold, so y - f(X) = lam alpha (standardised) ...
    lam = np.array([o.noise + 1e-10 for o in gp.outputs])
    resid = (ds.Y - krr.predict(ds.X)[0]) / gp.y_std
    np.testing.assert_allclose(resid, lam * krr.alpha, rtol=1e-6, atol=1e-9)
    # ... and kernel ridge regression on the GP's kernel is the GP's posterior mean, away from the data too
    Xq = ds.X[:5] + 0.05 * np.random.default_rng(0).standard_normal(ds.X[:5].shape) * gp.x_std
    np.testing.assert_allclose(krr.predict(Xq)[0], gp.predict(Xq)[0], rtol=1e-6, atol=1e-9 * np.abs(gp.Y).max())
    # its own file format through the API's save and load (the registry's saver and loader)
    path = gpnft.save_model(krr, tmp_path / "krr.npz")
    assert json.loads(str(np.load(path)["meta"]))["format"] == "test-krr/1"
    back = gpnft.load_model(path)
    assert isinstance(back, KernelRidge) and back is not krr
    np.testing.assert_array_equal(back.predict(Xq)[0], krr.predict(Xq)[0])
    with pytest.raises(DataError, match=r"is a gpnft GP model, not a dataset"):  # its format is a model's, by the registry
        gpnft.load_dataset(path)
    # a run from the file: the law asks the loaded model at every step and records its mean
    result = gpnft.run(sc, "gp-nfttsm", model=path)
    assert result.rollout.ok and result.rollout.extras["gp"]["format"] == "test-krr/1"
    used = kernel_ridge[-1]
    assert used is not back and used.calls == sc.steps > 0
    assert np.isfinite(result.rollout.mu).all() and np.abs(result.rollout.mu).max() > 0 and not result.rollout.var.any()


def test_an_unregistered_gp_method_is_refused_by_name(tmp_path):
    """After its registration is removed, the method's file and model are refused with one line naming the known ones."""
    gp_methods.register(gp_methods.GPMethod("krr", "test only", (), lambda sc, m: m, KernelRidge))
    meta = {"format": "test-krr/1", "features": ["q"], "axes": ["j1"]}
    model = KernelRidge(*(np.ones((2, 1)),) * 2, *(np.ones(1),) * 5, np.ones((1, 1)), meta)
    path = gpnft.save_model(model, tmp_path / "krr.npz")
    gp_methods.unregister("krr")
    with pytest.raises(GpnftError, match=r"save_model: not a gpnft GP model: KernelRidge"):
        gpnft.save_model(model, tmp_path / "again.npz")
    formats = "gpnft-gp/1, gpnft-gp-sparse/1, gpnft-gp-online/2"
    expected = rf"not a gpnft model \(format 'test-krr/1'; expected format one of {formats}\)"
    with pytest.raises(DataError, match=expected):
        gpnft.load_model(path)
    with pytest.raises(ConfigError, match=r"field 'gp.method': got 'krr', allowed: exact, sparse, online"):
        load_scenario("arm", [SHORT, "gp.method=krr"])


# ----------------------------------------------------------------------------- a GP method with its own section


@dataclass(frozen=True)
class ShrinkSection:
    """gp.shrunk: the factor the exact GP's mean of d is multiplied by (a shrinkage estimator)."""

    factor: float = field(default=1.0, metadata=config_check(within(0.0, 1.0)))


class ShrunkGP(StepGP):
    """The exact GP's per-step prediction with its mean times gp.shrunk.factor (variance unchanged)."""

    method = "shrunk"
    format = "test-shrunk/1"
    calls = 0

    def __init__(self, inner, factor: float):
        self.inner, self.factor, self.meta = inner, factor, inner.meta

    def prepare(self, n):
        self.inner.prepare(n)

    def predict_step(self, x, mean_out, var_out):
        ShrunkGP.calls += 1
        self.inner.predict_step(x, mean_out, var_out)
        mean_out *= self.factor


@pytest.fixture
def shrunk_method():
    def fit(sc, model):
        return ShrunkGP(gp_methods.GP_METHODS["exact"].fit(sc, model), (sc.gp.shrunk or ShrinkSection()).factor)

    gp_methods.register(gp_methods.GPMethod("shrunk", "exact GP, mean shrunk", (), fit, ShrunkGP, section=ShrinkSection))
    ShrunkGP.calls = 0
    yield
    gp_methods.unregister("shrunk")


def test_a_gp_method_with_its_own_section(shrunk_method, tmp_path):
    sc = load_scenario("arm", [SHORT, "gp.method=shrunk", "gp.shrunk.factor=0.5"])
    assert isinstance(sc.gp.shrunk, ShrinkSection) and sc.gp.shrunk.factor == 0.5
    assert load_scenario("arm", [SHORT]).gp.shrunk is None  # optional: another method's scenario does not name it
    with pytest.raises(ConfigError, match=r"field 'gp.shrunk.factor': must be in \(0, 1\], got 2.0$"):
        load_scenario("arm", [SHORT, "gp.method=shrunk", "gp.shrunk.factor=2"])
    defs = scenario_schema()["definitions"]
    assert "shrunk" in defs["GPConfig"]["properties"]
    assert defs["ShrinkSection"]["properties"]["factor"]["anyOf"][0]["maximum"] == 1
    # per step: exactly half of the exact GP's mean, the same variance, at the same input
    ds = gpnft.collect(load_scenario("arm", [SHORT]), samples=30)
    gp = gpnft.train(ds, holdout=0.0)
    exact_sc = dataclasses.replace(sc, gp=dataclasses.replace(sc.gp, method="exact"))
    shrunk, exact = make_gp_model(sc, gp), make_gp_model(exact_sc, gp)
    assert isinstance(shrunk, ShrunkGP) and not isinstance(exact, ShrunkGP)
    x = StepInput(2)
    x.data[:] = np.random.default_rng(3).normal(size=x.data.shape)
    means, variances = np.zeros((2, 2)), np.zeros((2, 2))
    for model, m, v in zip((shrunk, exact), means, variances, strict=True):
        model.prepare(2)
        model.predict_step(x, m, v)
    np.testing.assert_array_equal(means[0], 0.5 * means[1])
    np.testing.assert_array_equal(variances[0], variances[1])
    assert np.abs(means[1]).min() > 0
    ShrunkGP.calls = 0
    assert gpnft.run(sc, "gp-nfttsm", gp).rollout.ok and ShrunkGP.calls == sc.steps  # the run asks it every step


def test_a_gp_method_section_may_not_shadow_a_gp_field():
    with pytest.raises(GpnftError, match=r"^GP method 'holdout': its section would be gp.holdout, a field of the gp section$"):
        gp_methods.register(gp_methods.GPMethod("holdout", "clash", (), lambda sc, m: m, ShrunkGP, section=ShrinkSection))
    assert "holdout" not in gp_methods.GP_METHODS


def test_the_gp_method_section_goes_when_its_method_goes(shrunk_method):
    gp_methods.unregister("shrunk")
    try:
        with pytest.raises(ConfigError, match=r"field 'gp.shrunk': unknown field"):
            load_scenario("arm", [SHORT, "gp.shrunk.factor=0.5"])
    finally:
        gp_methods.register(gp_methods.GPMethod("shrunk", "again", (), lambda sc, m: m, ShrunkGP, section=ShrinkSection))
