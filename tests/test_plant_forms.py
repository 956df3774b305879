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


def test_quintic_resampling_reproduces_a_piecewise_quintic_with_knots_at_the_nodes():
    """Nodes of q, q', q'' from a C^4 function that is a quintic on each node interval (a global quintic
    plus c (t - 0.9)_+^5): the resampled q, q', q'' equal it and its derivatives everywhere."""
    from gpnft.plants.cartesian import quintic_resample

    def f(t, order):
        s, r = t - 0.5, np.maximum(t - 0.9, 0.0)
        polys = {0: 2 + 3 * s - s**3 + 4 * s**5 + 7 * r**5, 1: 3 - 3 * s**2 + 20 * s**4 + 35 * r**4,
                 2: -6 * s + 80 * s**3 + 140 * r**3}  # fmt: skip
        return np.stack([polys[order], -0.5 * polys[order]], axis=1)

    nodes = 0.5 + 0.1 * np.arange(6)
    t = np.linspace(0.5, 1.0, 101)
    q, qd, qdd = quintic_resample(nodes, f(nodes, 0), f(nodes, 1), f(nodes, 2), t)
    for got, order in ((q, 0), (qd, 1), (qdd, 2)):
        np.testing.assert_allclose(got, f(t, order), rtol=1e-10, atol=1e-10)


def test_a_servos_conversion_line_names_its_interval_and_only_dynamics_it_had():
    from gpnft.plants.servos import conversions

    xml = (
        "<mujoco><worldbody><body><joint name='j' axis='0 0 1' actuatorfrcrange='-5 4' actuatorfrclimited='true'/>"
        "<geom size='.1'/></body></worldbody><actuator><position name='p' joint='j' kp='100'/>"
        "<position name='pt' joint='j' kp='50' kv='3' timeconst='0.02' forcerange='-8 8' forcelimited='true' gear='2'/>"
        "</actuator></mujoco>"
    )
    lines = [c.line() for c in conversions(mujoco.MjModel.from_xml_string(xml), "x.xml")]
    assert lines == [
        "actuator 'p' on joint 'j': position servo (kp 100, kv 0) -> torque motor, [-5, 4] from joint actuatorfrcrange",
        "actuator 'pt' on joint 'j': position servo (kp 50, kv 3) -> torque motor, [-5, 4] from forcerange and joint "
        "actuatorfrcrange; its activation dynamics (filter, tau 0.02 s) dropped",  # gear 2 x [-8, 8] within [-5, 4]
    ]
