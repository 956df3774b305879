"""Servos become torque motors: MuJoCo's qfrc_actuator on the converted model is the commanded torque,
clipped to the servo's limits as written in the XML (not as the converter computes them)."""

import math

import mujoco
import numpy as np
import pytest

from gpnft.errors import ModelError
from gpnft.plants.servos import convert_servos

# one joint per servo type; the expected torque interval of each, read off the XML by hand
SERVOS = """
<mujoco>
  <compiler autolimits="true"/>
  <worldbody>
    <body name="b0"><joint name="pos" axis="0 0 1"/><geom size="0.1" mass="1"/>
    <body name="b1"><joint name="vel" axis="0 1 0"/><geom size="0.1" mass="1"/>
    <body name="b2"><joint name="intvel" axis="1 0 0"/><geom size="0.1" mass="1"/>
    <body name="b3"><joint name="general" axis="0 0 1"/><geom size="0.1" mass="1"/>
    <body name="b4"><joint name="filtered" axis="0 1 0" actuatorfrcrange="-3 4"/><geom size="0.1" mass="1"/>
    <body name="b5"><joint name="free_torque" axis="1 0 0"/><geom size="0.1" mass="1"/>
    <body name="b6"><joint name="geared" type="slide" axis="0 0 1" actuatorfrcrange="-7 50"/><geom size="0.1" mass="1"/>
    </body></body></body></body></body></body></body>
  </worldbody>
  <actuator>
    <position name="a_pos" joint="pos" kp="3500" kv="20" forcerange="-150 150" ctrlrange="-3 3"/>
    <velocity name="a_vel" joint="vel" kv="40" forcerange="-28 28"/>
    <intvelocity name="a_intvel" joint="intvel" kp="100" actrange="-1 1" forcerange="-12 12"/>
    <general name="a_general" joint="general" biastype="affine" gainprm="4500" biasprm="0 -4500 -450" forcerange="-87 87"/>
    <position name="a_filtered" joint="filtered" kp="50" timeconst="0.02"/>
    <position name="a_free" joint="free_torque" kp="10"/>
    <position name="a_geared" joint="geared" kp="10" gear="2" forcerange="-5 10"/>
  </actuator>
  <keyframe><key name="home" qpos="0.1 0 0 0 0 0 0" ctrl="0.1 0 0 0 0 0 0" act="0.5 0.2"/></keyframe>
</mujoco>
"""
EXPECTED = {  # actuator -> (low, high) in N m (N for the slide)
    "a_pos": (-150, 150),
    "a_vel": (-28, 28),
    "a_intvel": (-12, 12),
    "a_general": (-87, 87),
    "a_filtered": (-3, 4),  # no forcerange: the joint's actuatorfrcrange
    "a_free": (-math.inf, math.inf),  # neither: unlimited
    "a_geared": (-7, 20),  # gear 2 x forcerange [-5, 10] = [-10, 20], then the joint's [-7, 50]
}


def _converted(xml: str = SERVOS):
    spec = mujoco.MjSpec.from_string(xml)
    convs = convert_servos(spec, spec.compile(), "servos.xml")
    return spec.compile(), convs


def test_converted_force_is_commanded_torque_clipped_to_servo_limits():
    m, convs = _converted()
    assert [c.actuator for c in convs] == [f"'{a}'" for a in EXPECTED]
    d = mujoco.MjData(m)
    rng = np.random.default_rng(0)
    for u in (rng.uniform(-300, 300, m.nu), np.full(m.nu, 1e3), np.full(m.nu, -1e3), np.array([1.0, -2, 3, -4, 0.5, 9, 6])):
        d.qvel[:] = rng.normal(size=m.nv)  # a servo's force would depend on q and q'; a motor's does not
        d.qpos[:] = rng.normal(size=m.nq)
        d.ctrl[:] = u
        mujoco.mj_forward(m, d)
        want = [np.clip(u[i], *EXPECTED[name]) for i, name in enumerate(EXPECTED)]
        np.testing.assert_allclose(d.qfrc_actuator, want, rtol=0, atol=1e-9)


def test_lines_say_what_each_servo_was_and_where_its_limit_came_from():
    _, convs = _converted()
    lines = {c.actuator.strip("'"): c.line() for c in convs}
    assert "position servo (kp 3500, kv 20)" in lines["a_pos"] and "[-150, 150] from forcerange" in lines["a_pos"]
    assert "velocity servo (kv 40)" in lines["a_vel"]
    assert "intvelocity servo (kp 100)" in lines["a_intvel"] and "(integrator) dropped" in lines["a_intvel"]
    assert "position servo (kp 4500, kv 450)" in lines["a_general"]
    assert "from joint actuatorfrcrange" in lines["a_filtered"] and "(filter, tau 0.02 s) dropped" in lines["a_filtered"]
    assert lines["a_free"].endswith("-> torque motor, unlimited")
    assert "[-7, 20] from forcerange and joint actuatorfrcrange" in lines["a_geared"]


def test_dropped_activations_leave_the_keyframe_and_servo_setpoints_are_zeroed():
    m, _ = _converted()
    assert m.na == 0
    np.testing.assert_array_equal(m.key_ctrl[0], np.zeros(m.nu))
    np.testing.assert_array_equal(m.key_qpos[0], [0.1, 0, 0, 0, 0, 0, 0])


def test_a_motor_is_left_as_written():
    xml = SERVOS.replace(
        '<velocity name="a_vel" joint="vel" kv="40" forcerange="-28 28"/>',
        '<motor name="a_vel" joint="vel" gear="3" ctrlrange="-1 1"/>',
    )
    m, convs = _converted(xml)
    assert "'a_vel'" not in [c.actuator for c in convs]
    assert m.actuator_gear[1, 0] == 3.0 and list(m.actuator_ctrlrange[1]) == [-1.0, 1.0]


def test_tendon_transmission_refused_naming_the_tendon():
    xml = """<mujoco><worldbody><body><joint name="a" axis="0 0 1"/><geom size=".1"/><body><joint name="b" axis="0 0 1"/>
      <geom size=".1"/></body></body></worldbody><tendon><fixed name="split">
      <joint joint="a" coef="0.5"/><joint joint="b" coef="0.5"/></fixed></tendon>
      <actuator><position name="grip" tendon="split" kp="10"/></actuator></mujoco>"""
    spec = mujoco.MjSpec.from_string(xml)
    with pytest.raises(ModelError, match=r"^g.xml: actuator 'grip': drives tendon 'split'; only actuators on one joint"):
        convert_servos(spec, spec.compile(), "g.xml")


def test_conversion_off_refuses_the_servo_naming_the_field():
    spec = mujoco.MjSpec.from_string(SERVOS)
    with pytest.raises(
        ModelError, match=r"actuator 'a_pos': is a position servo \(kp 3500, kv 20\), not a torque motor \(plant.servos"
    ):
        convert_servos(spec, spec.compile(), "s.xml", convert=False)


def test_muscle_refused():
    xml = """<mujoco><worldbody><body><joint name="a" axis="0 0 1"/><geom size=".1"/></body></worldbody>
      <actuator><muscle name="m" joint="a" lengthrange="-1 1"/></actuator></mujoco>"""
    spec = mujoco.MjSpec.from_string(xml)
    with pytest.raises(ModelError, match="actuator 'm': is a muscle or user-defined actuator, not a servo"):
        convert_servos(spec, spec.compile(), "m.xml")


def test_converted_servos_compile_to_the_motors_written_by_hand():
    """Every actuator field of the converted model equals MuJoCo's compile of ``<motor joint ctrlrange>``
    written by hand (gear 1, gain [1 0 ...], no dynamics, no activation), except three fields MuJoCo
    does not read once their flag is off: actrange (actlimited 0), dynprm (dyntype none) and forcerange
    (forcelimited 0), which the conversion leaves as written."""
    m, _ = _converted()
    joints = ["pos", "vel", "intvel", "general", "filtered", "free_torque", "geared"]
    motors = "".join(
        f'<motor name="{name}" joint="{j}"' + ("" if math.isinf(lo) else f' ctrlrange="{lo} {hi}"') + "/>"
        for (name, (lo, hi)), j in zip(EXPECTED.items(), joints, strict=True)
    )
    by_hand = mujoco.MjModel.from_xml_string(SERVOS.split("<actuator>")[0] + f"<actuator>{motors}</actuator></mujoco>")
    assert (m.nu, m.na) == (by_hand.nu, by_hand.na) == (7, 0)
    assert not m.actuator_actlimited.any() and not m.actuator_forcelimited.any()
    assert (m.actuator_dyntype == mujoco.mjtDyn.mjDYN_NONE).all()
    inert = {"actuator_actrange", "actuator_dynprm", "actuator_forcerange"}
    fields = [f for f in dir(m) if f.startswith("actuator_") and f not in inert and isinstance(getattr(m, f), np.ndarray)]
    assert {"actuator_gear", "actuator_gainprm", "actuator_biasprm", "actuator_actearly", "actuator_ctrlrange"} <= set(fields)
    for f in fields:
        np.testing.assert_array_equal(getattr(m, f), getattr(by_hand, f), err_msg=f)


KINDS = """
<mujoco>
  <worldbody>
    <body><joint name="j0" axis="0 0 1"/><geom size="0.1" mass="1"/>
    <body><joint name="j1" axis="0 1 0"/><geom size="0.1" mass="1"/>
    <body><joint name="j2" axis="1 0 0"/><geom size="0.1" mass="1"/>
    <body><joint name="j3" axis="0 0 1"/><geom size="0.1" mass="1"/>
    </body></body></body></body>
  </worldbody>
  <actuator>
    <damper name="damper" joint="j0" kv="3" ctrlrange="0 1"/>
    <general name="affine_gain" joint="j1" gaintype="affine" gainprm="1 0 -2"/>
    <position name="kp_one" joint="j2" kp="1"/>
    <general name="integrating_pd" joint="j3" dyntype="integrator" gainprm="5" biastype="affine" biasprm="0 -5 -2"/>
    <general name="bias_not_a_position" joint="j0" gainprm="5" biastype="affine" biasprm="0 -2 0"/>
    <general name="bias_not_a_velocity" joint="j1" gainprm="5" biastype="affine" biasprm="0 0 -3"/>
    <general name="user_gain" joint="j2" gaintype="user"/>
    <general name="user_bias" joint="j3" biastype="user"/>
  </actuator>
</mujoco>
"""


def test_each_actuator_is_named_by_its_gain_and_bias_as_mujoco_defines_them():
    """Damper: gain (0, 0, -kv) times ctrl; position: bias (0, -kp, -kv); velocity: bias (0, 0, -kv);
    anything else affine is a general actuator; a user-defined gain or bias alone is refused."""
    from gpnft.plants.servos import servo_kind

    m = mujoco.MjModel.from_xml_string(KINDS)
    kinds = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a): a for a in range(m.nu)}
    assert servo_kind(m, kinds["damper"]) == "damper (kv 3)"
    assert servo_kind(m, kinds["affine_gain"]) == "general actuator (gain [1 0 -2])"
    assert servo_kind(m, kinds["kp_one"]) == "position servo (kp 1, kv 0)"
    # integrator dynamics, but a velocity term in the bias: a position servo acting on the filtered ctrl
    assert servo_kind(m, kinds["integrating_pd"]) == "position servo (kp 5, kv 2)"
    assert servo_kind(m, kinds["bias_not_a_position"]) == "general actuator (gain [5 0 0], bias [0 -2 0])"
    assert servo_kind(m, kinds["bias_not_a_velocity"]) == "general actuator (gain [5 0 0], bias [0 0 -3])"
    for name in ("user_gain", "user_bias"):
        with pytest.raises(ValueError, match="^is a muscle or user-defined actuator, not a servo$"):
            servo_kind(m, kinds[name])


def test_refusals_name_the_file_and_say_what_to_do():
    xml = """<mujoco><worldbody><body><joint name="a" axis="0 0 1"/><geom size=".1"/><body><joint name="b" axis="0 0 1"/>
      <geom size=".1"/></body></body></worldbody><tendon><fixed name="split">
      <joint joint="a" coef="0.5"/><joint joint="b" coef="0.5"/></fixed></tendon>
      <actuator><position name="grip" tendon="split" kp="10"/>
      <muscle name="m" joint="a" lengthrange="-1 1"/></actuator></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    from gpnft.plants.servos import check_transmission, conversions

    with pytest.raises(ModelError) as exc:
        check_transmission(m, 0, "g.xml")
    assert str(exc.value) == (
        "g.xml: actuator 'grip': drives tendon 'split'; only actuators on one joint are supported "
        "(hold the joints it moves, or drive them with one actuator each)"
    )
    one = mujoco.MjModel.from_xml_string(xml.replace('<position name="grip" tendon="split" kp="10"/>', ""))
    with pytest.raises(ModelError) as exc:
        conversions(one, "m.xml")
    assert str(exc.value) == "m.xml: actuator 'm': is a muscle or user-defined actuator, not a servo"


def test_a_keyframe_without_activations_is_left_without_them():
    """A servo with activation dynamics converted, on a model whose keyframe gives no act: the
    keyframe stays without one (nothing to drop)."""
    xml = SERVOS.replace(' act="0.5 0.2"', "")
    m, _ = _converted(xml)
    assert m.na == 0 and m.nkey == 1
    np.testing.assert_array_equal(m.key_ctrl[0], np.zeros(m.nu))
