"""plant.kind: mjcf — truth and nominal against MuJoCo on independently perturbed models, the
refusals (exact messages), defaults and broadcasting for any n, range checks, describe."""

from pathlib import Path

import mujoco
import numpy as np
import pytest
import yaml

from gpnft.config import models_dir
from gpnft.errors import ConfigError, GpnftError
from gpnft.plants.base import Plant
from gpnft.plants.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent
ASSETS = Path(__file__).resolve().parent / "assets"
ARM7 = models_dir() / "arm7.xml"


def scalar_config(model: str, **extra) -> dict:
    """A config written with scalars only: runs on any MJCF arm whatever its n."""
    cfg = {
        "name": "generic",
        "description": "scalar-only config",
        "plant": {"kind": "mjcf", "model": model},
        "simulation": {"dt": 0.001, "duration": 0.2},
        "disturbance": "0.1*sin(t)",
        "reference": "q0 + 0.05*sin(2*t)",  # q0: each joint's start, so it fits any arm
        "controllers": {
            "nfttsm": {
                "alpha": 3.0, "beta": 3.0, "p": 0.7, "e": 1.1111111111111112, "r": 1.2, "rho1": 0.3333333333333333,
                "rho2": 1.2, "rho3": 0.75, "rho4": 2.0, "rho5": 2.0, "rho6": 2.0, "eps": 0.01, "K_c": 5.0,
            },
            "pid": {"kp": 20.0, "ki": 2.0, "kd": 1.0},
        },
        "metrics": {"position_threshold": 1.0e-3, "velocity_threshold": 1.0e-2},
    }  # fmt: skip
    for key, value in extra.items():
        node = cfg
        *path, last = key.split(".")
        for p in path:
            node = node.setdefault(p, {})
        node[last] = value
    return cfg


def write_config(tmp_path: Path, cfg: dict, name: str = "c.yaml") -> Path:
    path = tmp_path / name
    path.write_text(yaml.safe_dump(cfg), encoding="utf-8")
    return path


def arm7_scenario(tmp_path, **extra):
    cfg = scalar_config(str(ARM7), **extra)
    return load_scenario(write_config(tmp_path, cfg))


def mass_bias(model, q, qd):
    d = mujoco.MjData(model)
    d.qpos[:] = q
    d.qvel[:] = qd
    mujoco.mj_forward(model, d)
    H = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, d, H)
    return H, d.qfrc_bias.copy(), d


def random_states(n, count=20, seed=0):
    rng = np.random.default_rng(seed)
    lo = np.array([-2.8, -1.7, -2.8, -3.0, -2.8, 0.0, -2.8])[:n]
    hi = np.array([2.8, 1.7, 2.8, -0.1, 2.8, 3.7, 2.8])[:n]
    for _ in range(count):
        yield rng.uniform(lo, hi), rng.uniform(-2.0, 2.0, n)


# ----------------------------------------------------------------------------- dynamics


def test_truth_is_the_file_as_written(tmp_path):
    sc = arm7_scenario(tmp_path)
    plant = Plant(sc)
    raw = mujoco.MjModel.from_xml_path(str(ARM7))
    for q, qd in random_states(7):
        H, b = plant.true_mass_and_bias(q, qd)
        H_ref, b_ref, _ = mass_bias(raw, q, qd)
        np.testing.assert_allclose(H, H_ref, atol=1e-12, rtol=1e-12)
        np.testing.assert_allclose(b, b_ref, atol=1e-12, rtol=1e-12)
    np.testing.assert_allclose(plant.u_high, [87, 87, 87, 87, 12, 12, 12])
    np.testing.assert_allclose(plant.model.dof_frictionloss, raw.dof_frictionloss)
    assert plant.model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT


def test_nominal_matches_an_independently_perturbed_model(tmp_path):
    nominal = {
        "mass_scale": 0.8,
        "inertia_scale": 0.9,
        "bodies": {"link3": {"mass_scale": 1.3, "com_shift": [0.0, 0.01, -0.02]}, "link6": {"inertia_scale": 2.0}},
    }
    sc = arm7_scenario(tmp_path, **{"plant.nominal": nominal})
    plant = Plant(sc)
    # the same perturbation written straight into a compiled model's arrays (not through MjSpec)
    ref = mujoco.MjModel.from_xml_path(str(ARM7))
    names = [mujoco.mj_id2name(ref, mujoco.mjtObj.mjOBJ_BODY, b) for b in range(ref.nbody)]
    for b in range(1, ref.nbody):
        ms, ins = 0.8, 0.9
        if names[b] == "link3":
            ms, ins = 0.8 * 1.3, 0.9 * 1.3
            ref.body_ipos[b] += [0.0, 0.01, -0.02]
        if names[b] == "link6":
            ins = 0.9 * 2.0
        ref.body_mass[b] *= ms
        ref.body_inertia[b] *= ins
    ref.dof_armature[:] = 0.0
    H0, b0 = np.zeros((7, 7)), np.zeros(7)
    for q, qd in random_states(7, seed=1):
        plant.nominal.mass_and_bias(q, qd, H0, b0)
        H_ref, b_ref, _ = mass_bias(ref, q, qd)
        np.testing.assert_allclose(H0, H_ref, atol=1e-10, rtol=1e-10)
        np.testing.assert_allclose(b0, b_ref, atol=1e-10, rtol=1e-10)
        H, _ = plant.true_mass_and_bias(q, qd)
        assert np.abs(H - H0).max() > 1e-3  # the mis-parameterisation is really there


def test_kept_damping_and_armature_enter_the_nominal_model(tmp_path):
    xml = ARM7.read_text().replace('armature="0" solreffriction', 'armature="0.05" solreffriction')
    model = tmp_path / "arm7_armature.xml"
    model.write_text(xml)
    keep = {"keep_damping": True, "keep_armature": True, "keep_frictionloss": True}
    cfg = scalar_config(str(model), **{"plant.nominal": keep})
    plant = Plant(load_scenario(write_config(tmp_path, cfg)))
    raw = mujoco.MjModel.from_xml_path(str(model))
    H0, b0 = np.zeros((7, 7)), np.zeros(7)
    for q, qd in random_states(7, count=5, seed=2):
        plant.nominal.mass_and_bias(q, qd, H0, b0)
        H_ref, b_ref, _ = mass_bias(raw, q, qd)
        np.testing.assert_allclose(H0, H_ref, atol=1e-10)  # armature on the diagonal
        friction = raw.dof_frictionloss * np.tanh(qd / 0.01)
        np.testing.assert_allclose(b0, b_ref + 0.1 * qd + friction, atol=1e-10)  # + D q' + f tanh(q'/v)


def test_truth_additions_payload_and_extra_friction(tmp_path):
    truth = {
        "damping": 0.2,
        "joints": {"j2": {"frictionloss": 1.5}},
        "payload": {"body": "link7", "mass": "2.0", "pos": [0.0, 0.0, 0.107], "radius": 0.05},
    }
    plant = Plant(arm7_scenario(tmp_path, **{"plant.truth": truth}))
    raw = mujoco.MjModel.from_xml_path(str(ARM7))
    np.testing.assert_allclose(plant.model.dof_damping, raw.dof_damping + 0.2)
    np.testing.assert_allclose(plant.model.dof_frictionloss[1], raw.dof_frictionloss[1] + 1.5)
    link7 = mujoco.mj_name2id(raw, mujoco.mjtObj.mjOBJ_BODY, "link7")
    m, r = 2.0, 0.05
    for q, _ in random_states(7, count=5, seed=3):
        H, b = plant.true_mass_and_bias(q, np.zeros(7))
        H_raw, b_raw, d = mass_bias(raw, q, np.zeros(7))
        point = d.xmat[link7].reshape(3, 3) @ [0.0, 0.0, 0.107] + d.xpos[link7]
        jp, jr = np.zeros((3, 7)), np.zeros((3, 7))
        mujoco.mj_jac(raw, d, jp, jr, point, link7)
        H_ref = H_raw + m * jp.T @ jp + 0.4 * m * r**2 * jr.T @ jr  # point mass + sphere inertia
        b_ref = b_raw - m * jp.T @ raw.opt.gravity
        np.testing.assert_allclose(H, H_ref, atol=1e-10)
        np.testing.assert_allclose(b, b_ref, atol=1e-10)


def test_time_varying_payload_mass_reaches_mujoco(tmp_path):
    from gpnft.sim.runner import make_controller, run_controller

    truth = {"payload": {"body": "link7", "mass": "1.0 + 0.5*sin(10*t)"}}
    sc = arm7_scenario(tmp_path, **{"plant.truth": truth})
    plant = Plant(sc)
    res = run_controller(sc, make_controller("nfttsm", sc), plant=plant)
    assert res.rollout.ok
    t_last = res.rollout.t[-1]
    assert plant.model.body_mass[plant.payload_body] == pytest.approx(1.0 + 0.5 * np.sin(10 * t_last), abs=1e-12)
    np.testing.assert_allclose(plant.model.body_inertia[plant.payload_body], 0.4 * 0.03**2 * (1.0 + 0.5 * np.sin(10 * t_last)))


# ----------------------------------------------------------------------------- refusals

BASE = """<mujoco>
  <compiler angle="radian"/>
  <worldbody>
    <body name="b1"><joint name="j1" type="hinge" axis="0 1 0"/><geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.02"/>
      <body name="b2" pos="0.3 0 0">{joint2}<geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.02"/></body>
    </body>
  </worldbody>
  {extra}
  <actuator><motor name="m1" joint="j1"/>{actuators}</actuator>
</mujoco>"""
HINGE2 = '<joint name="j2" type="hinge" axis="0 1 0"/>'
FLOATING = '<worldbody><body name="float"><freejoint name="base"/><geom size="0.1"/></body></worldbody>'
LOCK = '<equality><joint name="lock" joint1="j1" joint2="j2"/></equality>'
IDS = ["ball", "free", "no-motor", "two-motors", "position", "velocity", "tendon", "equality"]

# (model parts, plant fields, message): joints without an actuator are held unless plant.joints names
# them, servos become torque motors unless plant.servos: refuse (tests/test_servos.py, test_held.py)
REFUSALS = [
    (
        dict(joint2='<joint name="j2" type="ball"/>', actuators=""),
        {"joints": ["j1", "j2"]},
        "plant.joints: no hinge or slide joint 'j2' (allowed: j1)",
    ),
    (
        dict(
            joint2=HINGE2,
            actuators='<motor name="m3" joint="j3"/>',
            extra='<worldbody><body name="float"><freejoint name="base"/><geom size="0.1"/>'
            '<body name="b3"><joint name="j3" axis="0 1 0"/><geom size="0.05"/></body></body></worldbody>',
        ),
        {},
        "joint 'base': free joints (a floating base or a loose body) are not supported; "
        "plant.base: fixed welds a free root body to the world at its keyframe pose",
    ),
    (
        dict(joint2=HINGE2, actuators=""),
        {"joints": ["j1", "j2"]},
        "joint 'j2': has no actuator (every hinge/slide joint must be driven by exactly one motor)",
    ),
    (
        dict(joint2=HINGE2, actuators='<motor name="m2" joint="j2"/><motor name="m3" joint="j2"/>'),
        {},
        "joint 'j2': is driven by 2 actuators ('m2', 'm3'); exactly one motor per joint is supported",
    ),
    (
        dict(joint2=HINGE2, actuators='<position name="servo" joint="j2" kp="10"/>'),
        {"servos": "refuse"},
        "actuator 'servo': is a position servo (kp 10, kv 0), not a torque motor (plant.servos: torque converts it to one)",
    ),
    (
        dict(joint2=HINGE2, actuators='<velocity name="vel" joint="j2" kv="1"/>'),
        {"servos": "refuse"},
        "actuator 'vel': is a velocity servo (kv 1), not a torque motor (plant.servos: torque converts it to one)",
    ),
    (
        dict(
            joint2=HINGE2,
            actuators='<motor name="m2" joint="j2"/>',
            extra='<tendon><fixed name="couple"><joint joint="j1" coef="1"/><joint joint="j2" coef="-1"/></fixed></tendon>',
        ),
        {},
        "tendon 'couple': tendons are not supported (they couple joints)",
    ),
    (
        dict(
            joint2=HINGE2,
            actuators='<motor name="m2" joint="j2"/>',
            extra='<equality><joint name="lock" joint1="j1" joint2="j2"/></equality>',
        ),
        {},
        "equality 'lock': a joint constraint that couples controlled joints 'j1', 'j2'; only constraints within held "
        "parts are removed (hold the joints it ties, or delete it)",
    ),
]


@pytest.mark.parametrize(
    "parts,plant,message", REFUSALS, ids=["ball", "free", "no-motor", "two-motors", "position", "velocity", "tendon", "equality"]
)
def test_refusals_name_the_element(tmp_path, parts, plant, message):
    model = tmp_path / "bad.xml"
    model.write_text(BASE.format(**{"extra": "", **parts}))
    cfg = write_config(tmp_path, scalar_config("bad.xml", **{f"plant.{k}": v for k, v in plant.items()}))
    with pytest.raises(GpnftError) as exc:
        load_scenario(cfg)
    assert str(exc.value) == f"{model.resolve()}: {message}"


def test_actuators_out_of_dof_order_and_sensors_naming_them(tmp_path):
    acts = '<motor name="m2" joint="j2" ctrlrange="-2 2"/>'
    xml = BASE.format(joint2=HINGE2, actuators=acts, extra='<sensor><actuatorfrc name="f1" actuator="m1"/></sensor>')
    swapped = xml.replace('<motor name="m1" joint="j1"/>' + acts, acts + '<motor name="m1" joint="j1" ctrlrange="-1 1"/>')
    for name, text, lim in (("ordered.xml", xml, [np.inf, 2.0]), ("swapped.xml", swapped, [1.0, 2.0])):
        (tmp_path / name).write_text(text)
        plant = Plant(load_scenario(write_config(tmp_path, scalar_config(name))))
        np.testing.assert_allclose(plant.u_high, lim)  # in DoF order (j1, j2) either way
        plant.data.ctrl[:] = [0.5, -1.5]
        mujoco.mj_forward(plant.model, plant.data)
        np.testing.assert_allclose(plant.data.qfrc_actuator, [0.5, -1.5])


def test_payload_mass_must_stay_positive(tmp_path):
    truth = {"payload": {"body": "link7", "mass": "0.5 - 0.1*t"}}
    cfg = scalar_config(str(ARM7), **{"plant.truth": truth, "simulation.duration": 10.0})
    msg = r"field 'plant.truth.payload.mass': must stay in \[0.001, 1e6\] kg over the horizon \[0, 10\] s; at t = 4.99 s"
    with pytest.raises(ConfigError, match=msg):
        load_scenario(write_config(tmp_path, cfg))


def test_a_motor_with_gear_and_forcerange_gives_generalised_force_limits(tmp_path):
    acts = '<motor name="m2" joint="j2" gear="50" ctrlrange="-1 2" forcerange="-0.5 10" forcelimited="true"/>'
    model = tmp_path / "geared.xml"
    model.write_text(
        BASE.format(joint2=HINGE2, actuators=acts, extra="").replace(
            '<motor name="m1" joint="j1"/>', '<motor name="m1" joint="j1" gear="-3" ctrlrange="-1 1"/>'
        )
    )
    plant = Plant(load_scenario(write_config(tmp_path, scalar_config("geared.xml"))))
    np.testing.assert_allclose(plant.u_low, [-3.0, -25.0])  # m1: -3 x [-1, 1]; m2: 50 x [-0.5, 2]
    np.testing.assert_allclose(plant.u_high, [3.0, 100.0])
    d = plant.data
    d.ctrl[:] = [2.0, 70.0]  # the rebuilt motors take u itself (N m), gear 1
    mujoco.mj_forward(plant.model, d)
    np.testing.assert_allclose(d.qfrc_actuator, [2.0, 70.0])


def test_missing_model_and_unknown_body_are_config_errors(tmp_path):
    with pytest.raises(
        ConfigError, match=r"field 'plant.model': no MJCF file 'nope.xml' \(relative to the config file, or packaged: .*arm7.xml"
    ):
        load_scenario(write_config(tmp_path, scalar_config("nope.xml")))
    cfg = scalar_config(str(ARM7), **{"plant.nominal": {"bodies": {"link9": {"mass_scale": 2.0}}}})
    with pytest.raises(ConfigError) as exc:
        load_scenario(write_config(tmp_path, cfg))
    assert str(exc.value).endswith(
        "field 'plant.nominal.bodies.link9': no such body (allowed: link1, link2, link3, link4, link5, link6, link7)"
    )


# ----------------------------------------------------------------------------- any n


def test_scalars_broadcast_and_model_defaults(tmp_path):
    sc = arm7_scenario(tmp_path)
    assert sc.axes == ["j1", "j2", "j3", "j4", "j5", "j6", "j7"]
    np.testing.assert_allclose(sc.simulation.q0, [0, -0.785398, 0, -2.356194, 0, 1.570796, 0.785398])  # keyframe home
    assert sc.simulation.qd0 == [0.0] * 7
    assert sc.controllers.nfttsm.K_c == [5.0] * 7 and sc.controllers.pid.kp == [20.0] * 7
    assert sc.reference == ["q0 + 0.05*sin(2*t)"] * 7 and sc.disturbance == ["0.1*sin(t)"] * 7
    assert sc.metrics.position_threshold == [1e-3] * 7
    qr = np.stack([f(np.array([0.0, np.pi / 4])) for f in sc.reference_formulas()])
    np.testing.assert_allclose(qr[:, 0], sc.simulation.q0)
    np.testing.assert_allclose(qr[:, 1], np.array(sc.simulation.q0) + 0.05)


def test_q0_defaults_to_qpos0_without_a_home_keyframe(tmp_path):
    model = tmp_path / "two.xml"
    model.write_text(
        BASE.format(joint2=HINGE2.replace("/>", ' ref="0.2"/>'), actuators='<motor name="m2" joint="j2"/>', extra="")
    )
    sc = load_scenario(write_config(tmp_path, scalar_config("two.xml")))
    assert sc.axes == ["j1", "j2"] and sc.simulation.q0 == [0.0, 0.2]


def test_reference_or_q0_outside_a_joint_range_is_an_error(tmp_path):
    cfg = scalar_config(str(ARM7), reference=["0", "0", "0", "-1.5 + 0.5*t", "0", "1.0", "0"], **{"simulation.duration": 4.0})
    path = write_config(tmp_path, cfg)
    with pytest.raises(ConfigError) as exc:
        load_scenario(path)
    # j4's range is [-3.0718, -0.0698]: -1.5 + 0.5 t leaves it first at t = 2.861 s (1 kHz grid)
    assert str(exc.value) == (
        f"{path}: field 'reference[3]': q_d of joint 'j4' is -0.0695 at t = 2.861 s, outside its range [-3.0718, -0.0698]"
    )
    cfg = scalar_config(str(ARM7), **{"simulation.q0": 0.0})
    path = write_config(tmp_path, cfg)
    with pytest.raises(ConfigError) as exc:
        load_scenario(path)
    assert str(exc.value) == (
        f"{path}: field 'simulation.q0': joint 'j4' starts at 0, outside its range [-3.0718, -0.0698] (keyframe 'home' or as set)"
    )


def test_wrong_number_of_axes_names_the_joints(tmp_path):
    cfg = scalar_config(str(ARM7), axes=["a", "b"])
    with pytest.raises(
        ConfigError, match=r"field 'axes': the model has 7 controlled joints \(j1, j2, j3, j4, j5, j6, j7\), got 2 names"
    ):
        load_scenario(write_config(tmp_path, cfg))


def test_one_scalar_config_runs_on_models_of_different_n(tmp_path):
    from gpnft.sim.runner import make_controller, run_controller

    two = tmp_path / "two.xml"
    two.write_text(BASE.format(joint2=HINGE2, actuators='<motor name="m2" joint="j2"/>', extra=""))
    path = write_config(tmp_path, scalar_config(str(ARM7)))
    for model, n in ((str(ARM7), 7), (str(two), 2)):
        sc = load_scenario(path, [f"plant.model={model}"])
        assert sc.n == n
        for name in ("nfttsm", "pid", "oracle-nfttsm"):
            res = run_controller(sc, make_controller(name, sc))
            assert res.rollout.ok and res.rollout.q.shape == (200, n), res.rollout.status
            assert list(res.metrics["axes"]) == sc.axes


def test_meshes_and_includes_resolve_relative_to_the_mjcf_file(tmp_path, monkeypatch):
    robot = tmp_path / "robot"
    (robot / "meshes").mkdir(parents=True)
    (robot / "parts").mkdir()
    verts = [(x, y, z) for x in (-0.02, 0.02) for y in (-0.02, 0.02) for z in (0.0, 0.3)]
    faces = [
        (1, 2, 4),
        (1, 4, 3),
        (5, 7, 8),
        (5, 8, 6),
        (1, 5, 6),
        (1, 6, 2),
        (3, 4, 8),
        (3, 8, 7),
        (1, 3, 7),
        (1, 7, 5),
        (2, 6, 8),
        (2, 8, 4),
    ]
    obj = "".join(f"v {x} {y} {z}\n" for x, y, z in verts) + "".join(f"f {a} {b} {c}\n" for a, b, c in faces)
    (robot / "meshes" / "link.obj").write_text(obj)
    (robot / "parts" / "motors.xml").write_text(
        '<mujoco><actuator><motor name="m1" joint="j1" ctrlrange="-5 5"/></actuator></mujoco>'
    )
    (robot / "arm.xml").write_text(
        """<mujoco><compiler meshdir="meshes" angle="radian"/>
  <asset><mesh name="link" file="link.obj"/></asset>
  <worldbody><body name="b1"><joint name="j1" axis="0 1 0"/><geom type="mesh" mesh="link"/></body></worldbody>
  <include file="parts/motors.xml"/>
</mujoco>"""
    )
    (tmp_path / "cfg").mkdir()
    cfg = write_config(tmp_path / "cfg", scalar_config("../robot/arm.xml"))  # relative to the config file
    monkeypatch.chdir(ROOT)  # neither the config's folder nor the model's
    plant = Plant(load_scenario(cfg))
    assert plant.model.nmesh == 1 and plant.model.mesh_vertnum[0] == 8
    np.testing.assert_allclose([plant.u_low[0], plant.u_high[0]], [-5.0, 5.0])
    assert plant.model.body_mass[1] == pytest.approx(1000 * 0.04 * 0.04 * 0.3)  # inertia from the mesh geom


def test_mesh_arm_asset_is_a_different_seven_dof_arm():
    model = mujoco.MjModel.from_xml_path(str(ASSETS / "arm7_mesh.xml"))
    arm7 = mujoco.MjModel.from_xml_path(str(ARM7))
    assert model.nv == 7 and model.nmesh == 1
    assert mujoco.mjtGeom.mjGEOM_MESH in set(model.geom_type.tolist())
    assert not np.allclose(model.body_mass, arm7.body_mass)


def test_describe_shows_truth_beside_nominal(tmp_path):
    from gpnft.plants.describe import describe

    sc = arm7_scenario(tmp_path, **{"plant.nominal": {"bodies": {"link4": {"mass_scale": 0.5}}}})
    text = describe(sc)
    raw = mujoco.MjModel.from_xml_path(str(ARM7))
    m4 = raw.body_mass[4]
    assert f"| link4 | {m4:.4g} / {0.5 * m4:.4g} |" in text
    assert f"| j4 | hinge | 0.1 / 0 | {raw.dof_frictionloss[3]:.4g} / 0 | 0 | [-3.072, -0.0698] | [-87, 87] |" in text
    assert "contacts off" in text


def test_gymnasium_assets_with_unactuated_dofs_hold_them(tmp_path):
    gym = pytest.importorskip("gymnasium")
    assets = Path(gym.__file__).parent / "envs" / "mujoco" / "assets"
    sc = load_scenario(write_config(tmp_path, scalar_config(str(assets / "reacher.xml"))))
    assert sc.n == 2 and "target_x" not in sc.axes  # the unactuated target slides are held at q0
    both = [*sc.axes, "target_x", "target_y"]  # asking to control the unactuated slides
    with pytest.raises(GpnftError, match=r"reacher.xml: joint 'target_x': has no actuator"):
        load_scenario(write_config(tmp_path, scalar_config(str(assets / "reacher.xml"), **{"plant.joints": both})))
    one = [*sc.axes, "target_x"]  # target_y, held, rides on target_x's body: refused before the actuator check
    with pytest.raises(GpnftError, match=r"reacher.xml: joint 'target_x': a held joint follows this controlled joint"):
        load_scenario(write_config(tmp_path, scalar_config(str(assets / "reacher.xml"), **{"plant.joints": one})))


def test_describe_works_for_the_benchmark_plants(arm, rdv):
    from gpnft.plants.describe import describe

    text = describe(arm)  # configs/arm.yaml: m1 = 2 kg true, 1.5 kg nominal; COM at l/2
    assert "| link1 | 2 / 1.5 | [0.175, 0, 0] / [0.17, 0, 0] |" in text
    assert "| j1 | hinge | 0 | 0 | 0 | unlimited | none |" in text
    assert "| chaser | 300 / 270 |" in describe(rdv)
