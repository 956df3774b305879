"""The MJCF plants against their closed-form Euler-Lagrange models (docs/theory.md#arm, #rendezvous)."""

import mujoco
import numpy as np
import pytest

from gpnft.config import models_dir
from gpnft.plants.base import Plant
from gpnft.plants.benchmarks import ArmParams


def lagrangian_arm(p: ArmParams, q, qd):
    """H(q) and C(q, q') q' + g(q) of the two-link arm, docs/theory.md#arm (lc = l/2, I = m l^2/4)."""
    m1, l1, m2, l2, g = p.m1, p.l1, p.m2, p.l2, p.gravity
    lc1, lc2 = l1 / 2, l2 / 2
    I1, I2 = m1 * l1**2 / 4, m2 * l2**2 / 4
    c2 = np.cos(q[1])
    H11 = m1 * lc1**2 + m2 * (l1**2 + lc2**2 + 2 * l1 * lc2 * c2) + I1 + I2
    H12 = m2 * (lc2**2 + l1 * lc2 * c2) + I2
    H22 = m2 * lc2**2 + I2
    H = np.array([[H11, H12], [H12, H22]])
    h = m2 * l1 * lc2 * np.sin(q[1])
    C = np.array([[-h * qd[1], -h * (qd[0] + qd[1])], [h * qd[0], 0.0]])
    grav = np.array(
        [
            (m1 * lc1 + m2 * l1) * g * np.cos(q[0]) + m2 * lc2 * g * np.cos(q[0] + q[1]),
            m2 * lc2 * g * np.cos(q[0] + q[1]),
        ]
    )
    return H, C @ qd + grav


def mujoco_mass_bias(model, q, qd):
    data = mujoco.MjData(model)
    data.qpos[:] = q
    data.qvel[:] = qd
    mujoco.mj_forward(model, data)
    H = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, H)
    return H, data.qfrc_bias.copy()


TRUE = ArmParams(m1=2.0, l1=0.35, m2=0.85, l2=0.31)


def test_arm_mjcf_file_matches_lagrangian():
    model = mujoco.MjModel.from_xml_path(str(models_dir() / "two_link_arm.xml"))
    rng = np.random.default_rng(0)
    for _ in range(50):
        q, qd = rng.uniform(-np.pi, np.pi, 2), rng.uniform(-5, 5, 2)
        H, b = mujoco_mass_bias(model, q, qd)
        H_ref, b_ref = lagrangian_arm(TRUE, q, qd)
        np.testing.assert_allclose(H, H_ref, atol=1e-9, rtol=0)
        np.testing.assert_allclose(b, b_ref, atol=1e-9, rtol=0)


def test_true_and_nominal_models_match_lagrangian(arm):
    plant = Plant(arm)
    true_p, nom_p = arm.param_objects()
    rng = np.random.default_rng(1)
    H0, b0 = np.zeros((2, 2)), np.zeros(2)
    for _ in range(50):
        q, qd = rng.uniform(-np.pi, np.pi, 2), rng.uniform(-5, 5, 2)
        H, b = plant.true_mass_and_bias(q, qd)
        H_ref, b_ref = lagrangian_arm(true_p, q, qd)
        np.testing.assert_allclose(H, H_ref, atol=1e-9, rtol=0)
        np.testing.assert_allclose(b, b_ref, atol=1e-9, rtol=0)
        plant.nominal.mass_and_bias(q, qd, H0, b0)
        H_ref, b_ref = lagrangian_arm(nom_p, q, qd)
        np.testing.assert_allclose(H0, H_ref, atol=1e-9, rtol=0)
        np.testing.assert_allclose(b0, b_ref, atol=1e-9, rtol=0)
    assert not np.allclose(H0, plant.true_mass_and_bias(q, qd)[0])  # the nominal really is wrong


def test_arm_free_fall_acceleration_is_lagrangian(arm):
    """MuJoCo's forward dynamics equals H^-1 (u + u_d - C q' - g)."""
    plant = Plant(arm)
    q, qd, u = np.array([0.3, -0.7]), np.array([1.2, -0.4]), np.array([2.0, -1.0])
    plant.reset(q, qd)
    plant.data.ctrl[:] = u
    mujoco.mj_forward(plant.model, plant.data)
    H, b = lagrangian_arm(arm.param_objects()[0], q, qd)
    np.testing.assert_allclose(plant.data.qacc, np.linalg.solve(H, u - b), atol=1e-9)


def test_chaser_cw_dynamics(rdv):
    """H = m I, no MuJoCo bias; the applied CW force equals -(C e' + g) of docs/theory.md#rendezvous."""
    from gpnft.controllers import PID
    from gpnft.sim.loop import simulate

    plant = Plant(rdv)
    H, b = mujoco_mass_bias(plant.model, np.array([80.0, 60.0, 50.0]), np.array([0.1, -0.2, 0.3]))
    np.testing.assert_allclose(H, 300.0 * np.eye(3), atol=1e-12)
    np.testing.assert_allclose(b, 0.0, atol=1e-12)
    m, n0 = 300.0, 7.2722e-5
    e, ed = np.array([80.0, 60.0, 50.0]), np.array([0.5, -0.25, 0.1])
    Cm = m * np.array([[0, -2 * n0, 0], [2 * n0, 0, 0], [0, 0, 0]])
    g = m * np.array([-3 * n0**2 * e[0], 0.0, n0**2 * e[2]])
    _, bias = plant.true_mass_and_bias(e, ed)
    np.testing.assert_allclose(bias, Cm @ ed + g, rtol=1e-12)
    # one simulated step: the acceleration MuJoCo measured is (u + u_d - C e' - g) / m
    sc = rdv
    ro = simulate(sc, PID(sc.controllers.pid), plant=plant, duration=3 * sc.simulation.dt, record_scene=False)
    _, bias0 = plant.true_mass_and_bias(ro.q[1], ro.qd[1])
    np.testing.assert_allclose(ro.qdd[1], (ro.u[1] + ro.ud[1] - bias0) / m, rtol=1e-9, atol=1e-12)


def test_actuator_limits_from_config(rdv):
    plant = Plant(rdv)
    np.testing.assert_array_equal(plant.u_high, [60.0, 60.0, 60.0])
    np.testing.assert_array_equal(plant.u_low, [-60.0, -60.0, -60.0])
    assert plant.model.actuator_ctrllimited.all()


def test_payload_is_a_body_whose_mass_mujoco_sees(arm):
    import dataclasses

    from gpnft.plants.scenario import scenario_from_dict

    raw = dict(arm.raw)
    raw["plant"] = dict(raw["plant"], payload_mass="1.4 + sin(t)")
    sc = scenario_from_dict(raw, "test")
    plant = Plant(sc)
    pid = mujoco.mj_name2id(plant.model, mujoco.mjtObj.mjOBJ_BODY, "payload")
    assert pid > 0 and plant.model.body_mass[pid] == pytest.approx(1.4)
    # a tip point mass m_l adds m_l (l1^2 + l2^2 + 2 l1 l2 cos q2) to H11
    q = np.array([0.2, 0.9])
    H_with, _ = plant.true_mass_and_bias(q, np.zeros(2))
    H_without, _ = Plant(dataclasses.replace(sc, plant=dataclasses.replace(sc.plant, payload_mass=None))).true_mass_and_bias(
        q, np.zeros(2)
    )
    l1, l2 = 0.35, 0.31
    inertia = 0.4 * 1.4 * 0.03**2
    expected = 1.4 * (l1**2 + l2**2 + 2 * l1 * l2 * np.cos(q[1])) + inertia
    assert H_with[0, 0] - H_without[0, 0] == pytest.approx(expected, rel=1e-9)
