"""Published MJCF arms as they are, through the whole loader: servos converted, grippers held,
task-space references (against MuJoCo on the raw files, not against gpnft's own output)."""

import logging
from pathlib import Path

import mujoco
import numpy as np
import pytest

from gpnft.errors import ConfigError, GpnftError
from gpnft.plants.base import Plant
from gpnft.plants.describe import describe
from gpnft.plants.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
CONFIGS, MODELS = ROOT / "configs", ROOT / "models"


def _full_H(path: Path, qpos: np.ndarray) -> np.ndarray:
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    d.qpos[:] = qpos
    mujoco.mj_forward(m, d)
    H = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, H)
    return H


def test_servo_gripper_model_runs_unchanged_fingers_held_open():
    sc = load_scenario(CONFIGS / "panda_servo.yaml")
    assert sc.axes == [f"joint{i}" for i in range(1, 8)]
    plant = Plant(sc)
    np.testing.assert_array_equal(plant.u_high, [87, 87, 87, 87, 12, 12, 12])
    assert plant.model.nu == 7 and plant.model.ntendon == 0 and plant.model.neq == 0
    q = np.array(sc.simulation.q0) + 0.2
    H, _ = plant.true_mass_and_bias(q, np.zeros(7))
    np.testing.assert_allclose(H, _full_H(MODELS / "panda_servo.xml", np.r_[q, 0.04, 0.04])[:7, :7], atol=1e-12)
    text = describe(sc)
    line = "- actuator 'actuator1' on joint 'joint1': position servo (kp 4500, kv 450) -> torque motor, [-87, 87] from forcerange"
    assert line in text
    assert "- held joints (rigid at q0): 'finger_joint1' at 0.04, 'finger_joint2' at 0.04" in text
    assert "- removed with them: actuator 'actuator8', tendon 'split', equality #0 (unnamed)" in text


def test_hold_closes_the_fingers():
    sc = load_scenario(CONFIGS / "panda_servo.yaml", ["plant.hold={finger_joint1: 0.0, finger_joint2: 0.0}"])
    q = np.array(sc.simulation.q0)
    H, _ = Plant(sc).true_mass_and_bias(q, np.zeros(7))
    np.testing.assert_allclose(H, _full_H(MODELS / "panda_servo.xml", np.r_[q, 0.0, 0.0])[:7, :7], atol=1e-12)
    with pytest.raises(ConfigError, match=r"plant.hold.joint1': no held hinge or slide joint of that name \(held: finger_joint1"):
        load_scenario(CONFIGS / "panda_servo.yaml", ["plant.hold={joint1: 0.0}"])


def test_servos_refused_when_conversion_is_off():
    with pytest.raises(GpnftError, match=r"actuator 'actuator1': is a position servo \(kp 4500, kv 450\), not a torque motor"):
        load_scenario(CONFIGS / "panda_servo.yaml", ["plant.servos=refuse"])


def test_armature_kept_by_default_and_a_dropped_one_is_warned_about(caplog):
    sc = load_scenario(CONFIGS / "ur5e_servo.yaml")
    plant = Plant(sc)
    np.testing.assert_array_equal(plant.nominal.model.dof_armature, np.full(6, 0.1))
    with caplog.at_level(logging.WARNING, logger="gpnft.plants"):
        load_scenario(CONFIGS / "ur5e_servo.yaml", ["plant.nominal.keep_armature=false"])
    warned = [r.getMessage() for r in caplog.records]
    assert any("joint 'wrist_3_joint': the nominal model's effective inertia diag H(q0) is 0.000159, the truth's 0.1" in w
               for w in warned)  # fmt: skip
    assert not any("shoulder_pan_joint" in w for w in warned)  # ratio 0.75: inside [1/5, 5]


def test_circle_reference_start_by_ik_and_task_metrics_by_forward_kinematics():
    from gpnft.sim.runner import make_controller, run_controller

    sc = load_scenario(CONFIGS / "arm7_circle.yaml", ["simulation.duration=0.3"])
    m = mujoco.MjModel.from_xml_path(str(MODELS / "arm7.xml"))
    d = mujoco.MjData(m)
    site = m.site("flange").id
    d.qpos[:] = sc.simulation.q0
    mujoco.mj_kinematics(m, d)
    np.testing.assert_allclose(d.site_xpos[site], [0.55, 0.0, 0.5], atol=1e-9)  # q0 by IK at t = 0
    res = run_controller(sc, make_controller("nfttsm", sc))
    ro = res.rollout
    t = ro.t
    target = np.stack([0.45 + 0.1 * np.cos(np.pi * t), 0.1 * np.sin(np.pi * t), 0.5 + 0 * t], axis=1)
    err = np.zeros(len(t))
    for k in range(len(t)):
        d.qpos[:] = ro.q[k]
        mujoco.mj_kinematics(m, d)
        err[k] = np.linalg.norm(d.site_xpos[site] - target[k])
    task = res.metrics["task"]
    assert task["frame"] == "flange"
    assert task["position_IAE"] == pytest.approx(np.sum(err) * ro.dt, rel=1e-9)
    assert task["position_final"] == pytest.approx(err[-1], rel=1e-9)
    assert task["position_max"] is None  # the run ends before metrics.task_settle_time = 2 s


@pytest.mark.parametrize(
    "override,message",
    [
        ("reference.frame=tool", r"field 'reference.frame': no site or body 'tool' \(allowed: flange, link1"),
        ('reference.position=["0.4", "0"]', r"field 'reference.position': expected 3 formulas of t"),
        ("reference.orientation=keep", r"field 'reference.orientation': got 'keep', allowed: hold, free, or 4 quaternion"),
        ('reference.position=["2.5", "0", "0.5"]', r"field 'reference': the path is unreachable or singular: position residual"),
    ],
)
def test_task_reference_refusals(override, message):
    with pytest.raises(ConfigError, match=message):
        load_scenario(CONFIGS / "arm7_circle.yaml", [override, "simulation.duration=0.5"])


def test_recording_draws_target_and_actual_paths_and_the_task_error(tmp_path):
    from test_recording import read

    from gpnft.recording import write_recording
    from gpnft.sim.metrics import markdown_table
    from gpnft.sim.runner import make_controller, run_controller

    sc = load_scenario(CONFIGS / "arm7_circle.yaml", ["simulation.duration=0.2"])
    plant = Plant(sc)
    res = [run_controller(sc, make_controller(c, sc), plant=plant) for c in ("nfttsm", "pid")]
    table = markdown_table([r.metrics for r in res])
    assert "| nfttsm | n/a |" in table  # the task-space table (its maxima need t >= 2 s)
    path = write_recording(tmp_path / "c.rrd", [r.rollout for r in res], plant.model, table)
    rows, static, *_ = read(path)
    assert {"/world/task_target", "/world/nfttsm/task_path", "/world/pid/task_path"} <= static
    for c in ("nfttsm", "pid"):
        assert rows[f"/task/error/position_m/{c}"] == res[0].rollout.steps
        assert rows[f"/task/error/orientation_rad/{c}"] == res[0].rollout.steps
