"""Cartesian references: IK on the true kinematics, checked by MuJoCo's forward kinematics of the
returned q, finite differences of q and q', and closed forms for the quaternion path."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from gpnft.config.formula import Formula
from gpnft.plants.cartesian import Frame, IKError, TaskPath, joint_reference, quaternion_path

MODELS = Path(__file__).resolve().parents[1] / "models"
DT = 1e-3


def _arm7():
    m = mujoco.MjModel.from_xml_path(str(MODELS / "arm7.xml"))
    home = m.key_qpos[0].copy()
    d = mujoco.MjData(m)
    d.qpos[:] = home
    mujoco.mj_kinematics(m, d)
    return m, home, d.site_xpos[m.site("flange").id].copy(), d.xquat[m.body("link7").id].copy()


def _target(texts, quat=None):
    fs = [Formula(s) for s in texts]

    def target(t):
        p = [np.stack([f.derivative(t, o) for f in fs], axis=1) for o in range(3)]
        if quat is None:
            return TaskPath(t, *p)
        z = np.zeros((len(t), 3))
        return TaskPath(t, *p, np.tile(quat, (len(t), 1)), z, z)

    return target


def _flange_quat(m, home):
    d = mujoco.MjData(m)
    d.qpos[:] = home
    mujoco.mj_kinematics(m, d)
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, d.site_xmat[m.site("flange").id])
    return q


def test_circle_with_orientation_held_is_tracked_by_forward_kinematics():
    m, home, x0, _ = _arm7()
    quat0 = _flange_quat(m, home)
    c = x0 - [0.1, 0.0, 0.0]
    texts = [f"{c[0]} + 0.1*cos(pi*t)", f"{c[1]} + 0.1*sin(pi*t)", f"{c[2]}"]
    t = np.arange(2001) * DT
    jp = joint_reference(m, Frame.find(m, "flange"), _target(texts, quat0), t, home, home)
    d = mujoco.MjData(m)
    want = np.stack([Formula(s)(t) for s in texts], axis=1)
    worst_p = worst_o = 0.0
    for k in range(len(t)):
        d.qpos[:] = jp.q[k]
        mujoco.mj_kinematics(m, d)
        worst_p = max(worst_p, float(np.linalg.norm(d.site_xpos[m.site("flange").id] - want[k])))
        q = np.zeros(4)
        mujoco.mju_mat2Quat(q, d.site_xmat[m.site("flange").id])
        worst_o = max(worst_o, 2 * float(np.arccos(min(1.0, abs(q @ quat0)))))
    assert worst_p <= 1e-6  # m
    assert worst_o <= 1e-6  # rad
    lo, hi = m.jnt_range[:, 0], m.jnt_range[:, 1]
    assert np.all((jp.q >= lo) & (jp.q <= hi))
    # q_d' and q_d'' against central differences (error O(dt^2 q'''), far below 1e-4 of the signal)
    fd_v = (jp.q[2:] - jp.q[:-2]) / (2 * DT)
    fd_a = (jp.qd[2:] - jp.qd[:-2]) / (2 * DT)
    assert np.abs(fd_v - jp.qd[1:-1]).max() <= 1e-4 * np.abs(jp.qd).max()
    assert np.abs(fd_a - jp.qdd[1:-1]).max() <= 1e-4 * np.abs(jp.qdd).max()


def test_position_only_task_on_a_redundant_arm_keeps_the_posture_in_the_null_space():
    m, home, x0, _ = _arm7()
    texts = [f"{x0[0]}", f"{x0[1]} + 0.05*sin(2*t)", f"{x0[2]}"]
    t = np.arange(1001) * DT
    jp = joint_reference(m, Frame.find(m, "flange"), _target(texts), t, home, home)
    assert jp.position_residual.max() <= 1e-6
    np.testing.assert_allclose(jp.q[0], home, atol=1e-9)  # the start is on the path already: no move


def test_path_leaving_the_workspace_refused_with_first_bad_time_and_residual():
    m, home, x0, _ = _arm7()
    texts = [f"{x0[0]} + 0.3*t", "0", f"{x0[2]}"]
    t = np.arange(3001) * DT
    with pytest.raises(IKError, match=r"^the path is unreachable or singular: position residual [0-9.e+]+ mm at t = 1\.[0-9]+ s"):
        joint_reference(m, Frame.find(m, "flange"), _target(texts, _flange_quat(m, home)), t, home, home)


def test_unreachable_start_refused_at_t0():
    m, home, x0, _ = _arm7()
    with pytest.raises(IKError, match=r"position residual [0-9.e+]+ mm at t = 0 s"):
        joint_reference(m, Frame.find(m, "flange"), _target(["2.5", "0", "0.5"]), np.arange(11) * DT, home, home)


def test_unknown_frame_lists_sites_and_bodies():
    m, *_ = _arm7()
    with pytest.raises(IKError, match=r"no site or body 'tool' \(allowed: flange, link1, link2"):
        Frame.find(m, "tool")


def test_quaternion_path_angular_velocity_closed_form():
    t = np.linspace(0.0, 3.0, 31)
    # rotation about the unit axis a by angle phi(t) = t^2, given unnormalised (scaled by 2 + sin t)
    a = np.array([1.0, 2.0, 2.0]) / 3.0
    phi, dphi, ddphi = t**2, 2 * t, 2 + 0 * t
    s = 2 + np.sin(t)
    ds, dds = np.cos(t), -np.sin(t)
    u = np.stack([np.cos(phi / 2), *(a[:, None] * np.sin(phi / 2))], axis=1)
    du = np.stack([-np.sin(phi / 2), *(a[:, None] * np.cos(phi / 2))], axis=1) * (dphi / 2)[:, None]
    ddu = (np.stack([-np.cos(phi / 2), *(-a[:, None] * np.sin(phi / 2))], axis=1) * ((dphi / 2) ** 2)[:, None]
           + np.stack([-np.sin(phi / 2), *(a[:, None] * np.cos(phi / 2))], axis=1) * (ddphi / 2)[:, None])  # fmt: skip
    q = u * s[:, None]
    dq = du * s[:, None] + u * ds[:, None]
    ddq = ddu * s[:, None] + 2 * du * ds[:, None] + u * dds[:, None]
    unit, w, wd = quaternion_path(q, dq, ddq)
    np.testing.assert_allclose(unit, u, atol=1e-12)
    np.testing.assert_allclose(w, dphi[:, None] * a, atol=1e-12)
    np.testing.assert_allclose(wd, ddphi[:, None] * a, atol=1e-12)


def test_a_rotating_orientation_is_tracked_with_its_angular_feed_forward():
    """The flange held in place while it turns about the world z axis by phi(t) = 0.4 sin(1.5 t): the
    quaternion path rot_z(phi) * quat0 with its closed-form derivatives. The IK's task velocity and
    acceleration carry the reference's angular velocity w = phi' z and acceleration w' = phi'' z (the
    feedback alone would lag by ~Kd w / Kp = 0.012 rad, far above the 1e-4 rad the IK accepts). Checked
    by MuJoCo on the returned joints: the orientation by forward kinematics, the flange's angular
    velocity J_r q_d' and acceleration J_r q_d'' + J_r' q_d' (mj_jac, mj_jacDot) against phi' z, phi'' z."""
    from gpnft.plants.cartesian import _qmul

    m, home, _, _ = _arm7()
    quat0 = _flange_quat(m, home)
    d = mujoco.MjData(m)
    d.qpos[:] = home
    mujoco.mj_kinematics(m, d)
    x0 = d.site_xpos[m.site("flange").id].copy()
    A, W = 0.4, 1.5
    t = np.arange(2001) * DT

    def rot(t):
        phi, dphi, ddphi = A * np.sin(W * t), A * W * np.cos(W * t), -A * W * W * np.sin(W * t)
        c, s = np.cos(phi / 2), np.sin(phi / 2)
        z = np.zeros_like(t)
        r = np.stack([c, z, z, s], axis=1)
        turn = np.stack([-s, z, z, c], axis=1)  # d r / d phi
        dr = turn * (dphi / 2)[:, None]
        ddr = np.stack([-c, z, z, -s], axis=1) * ((dphi / 2) ** 2)[:, None] + turn * (ddphi / 2)[:, None]
        q0 = np.tile(quat0, (len(t), 1))
        return (_qmul(r, q0), _qmul(dr, q0), _qmul(ddr, q0)), dphi, ddphi

    def target(tt):
        z = np.zeros((len(tt), 3))
        return TaskPath(tt, np.tile(x0, (len(tt), 1)), z, z, *quaternion_path(*rot(tt)[0]))

    jp = joint_reference(m, Frame.find(m, "flange"), target, t, home, home)
    (want, _, _), dphi, ddphi = rot(t)
    assert np.max(2 * np.arccos(np.clip(np.abs(want @ quat0), 0, 1))) > 0.39  # it does turn (to 0.4 rad at t = pi/3 s)
    sid, body = m.site("flange").id, m.site_bodyid[m.site("flange").id]
    jr, jrd = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    worst = {"p": 0.0, "o": 0.0, "w": 0.0, "wd": 0.0}
    for k in range(0, len(t), 5):
        d.qpos[:], d.qvel[:] = jp.q[k], jp.qd[k]
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_comVel(m, d)
        q = np.zeros(4)
        mujoco.mju_mat2Quat(q, d.site_xmat[sid])
        worst["p"] = max(worst["p"], float(np.linalg.norm(d.site_xpos[sid] - x0)))
        worst["o"] = max(worst["o"], 2 * float(np.arccos(min(1.0, abs(q @ want[k]) / np.linalg.norm(want[k])))))
        mujoco.mj_jac(m, d, None, jr, d.site_xpos[sid], body)
        mujoco.mj_jacDot(m, d, None, jrd, d.site_xpos[sid], body)
        worst["w"] = max(worst["w"], float(np.linalg.norm(jr @ jp.qd[k] - [0, 0, dphi[k]])))
        worst["wd"] = max(worst["wd"], float(np.linalg.norm(jr @ jp.qdd[k] + jrd @ jp.qd[k] - [0, 0, ddphi[k]])))
    assert worst["p"] <= 1e-6 and worst["o"] <= 1e-6, worst  # m, rad
    assert worst["w"] <= 1e-5 * A * W and worst["wd"] <= 1e-4 * A * W * W, worst  # rad/s, rad/s^2
