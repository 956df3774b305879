"""Small closed forms of the plant layer: the Hamilton product and the angle between orientations
against MuJoCo's quaternion routines; how a general actuator is named."""

import math

import mujoco
import numpy as np

from gpnft.plants.cartesian import _qmul, orientation_errors
from gpnft.plants.servos import servo_kind


def _unit_rows(rng, k):
    q = rng.normal(size=(k, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def test_row_wise_quaternion_product_is_mujocos():
    rng = np.random.default_rng(11)
    a, b = rng.normal(size=(6, 4)), rng.normal(size=(6, 4))  # not unit: the product is bilinear
    want = np.zeros((6, 4))
    for i in range(6):
        mujoco.mju_mulQuat(want[i], a[i], b[i])
    np.testing.assert_allclose(_qmul(a, b), want, rtol=1e-14, atol=1e-14)


def test_orientation_error_is_the_rotation_angle_whatever_the_scale_and_sign():
    rng = np.random.default_rng(12)
    target = _unit_rows(rng, 5)
    angles = np.array([0.1, 0.7, 1.5, 2.4, 3.0])
    quat = np.zeros((5, 4))
    for i, th in enumerate(angles):
        axis = rng.normal(size=3)
        r = np.zeros(4)
        mujoco.mju_axisAngle2Quat(r, axis / np.linalg.norm(axis), th)
        mujoco.mju_mulQuat(quat[i], r, target[i])
    scale = np.array([0.5, 2.0, -1.0, 3.0, -0.25])[:, None]  # q and -q are one orientation
    got = orientation_errors(target * np.array([1.0, 4.0, 1.0, 0.5, 2.0])[:, None], quat * scale)
    np.testing.assert_allclose(got, angles, rtol=1e-9, atol=1e-12)
    assert orientation_errors(target, target)[0] == 0.0
    assert math.isclose(orientation_errors(target[:1], -target[:1])[0], 0.0, abs_tol=1e-7)


def test_a_general_actuator_is_named_by_its_first_three_gain_and_bias_terms():
    xml = (
        "<mujoco><worldbody><body><joint name='j' axis='0 0 1'/><geom size='.1'/></body></worldbody><actuator>"
        "<general joint='j' gainprm='2 0 0 7' biastype='affine' biasprm='1 -2 -0.5 9'/>"
        "<general joint='j' gaintype='affine' gainprm='1 2.5 3'/></actuator></mujoco>"
    )
    m = mujoco.MjModel.from_xml_string(xml)
    assert servo_kind(m, 0) == "general actuator (gain [2 0 0], bias [1 -2 -0.5])"
    assert servo_kind(m, 1) == "general actuator (gain [1 2.5 3])"
