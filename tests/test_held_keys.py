"""Held joints with a ball joint, activations and a mocap body: the keyframes keep exactly the entries of
what stays, the report names each held value, and the reduced model's dynamics are the full model's."""

import mujoco
import numpy as np
import pytest

from gpnft.errors import ModelError
from gpnft.plants.held import Held, hold_joints, select_joints

KEYS = """
<mujoco>
  <worldbody>
    <body name="target" mocap="true" pos="1 0 0"><geom type="sphere" size="0.02" contype="0" conaffinity="0"/></body>
    <body name="l1" pos="0 0 0.3">
      <joint name="c1" axis="0 0 1"/><geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03"/>
      <body name="l2" pos="0.3 0 0">
        <joint name="ball" type="ball" pos="0.01 0 0"/><geom type="capsule" fromto="0 0 0 0.2 0.05 0" size="0.02"/>
        <body name="l3" pos="0.2 0 0">
          <joint name="c2" axis="0 1 0"/><geom type="sphere" size="0.03" pos="0.02 0 0"/>
          <body name="f" pos="0.05 0 0"><joint name="h" type="slide" axis="1 0 0"/>
            <geom type="box" size="0.01 0.01 0.01" pos="0 0.01 0"/></body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="m1" joint="c1"/><motor name="m2" joint="c2"/>
    <general name="hact" joint="h" dyntype="integrator" gainprm="1" biasprm="0"/>
    <general name="m1b" joint="c1" dyntype="filter" dynprm="0.1"/>
  </actuator>
  <sensor><jointpos name="s_ball_free" joint="c1"/><framepos name="tip_in_f" objtype="body" objname="l3"
    reftype="body" refname="f"/><ballquat name="s_ball" joint="ball"/></sensor>
  <keyframe>
    <key name="home" time="0.5" qpos="0.1 0.5 0.5 -0.5 0.5 0.2 0.01" qvel="1 2 3 4 5 6" ctrl="0.1 0.2 0.3 0.4"
      act="0.7 0.8" mpos="1 0 0.5" mquat="0 1 0 0"/>
    <key name="short" qpos="0.3 1 0 0 0 -0.1 0.02"/>
  </keyframe>
</mujoco>
"""

STATIC = "kept as static geometry (no contacts unless plant.truth.contacts: true): body 'target' (mocap, not driven)"


def test_keyframes_keep_the_entries_of_what_stays_and_the_report_names_the_held_values():
    spec = mujoco.MjSpec.from_string(KEYS)
    full = spec.compile()
    controlled = select_joints(full, "keys.xml", None)
    assert controlled == ["c1", "c2", "h"]  # the default: every joint an actuator drives (h's has dynamics)
    q0 = full.key_qpos[0].copy()
    held = hold_joints(spec, full, "keys.xml", ["c1", "c2"], q0)
    reduced = spec.compile()
    assert (reduced.nq, reduced.nv, reduced.nu, reduced.na, reduced.nkey) == (2, 2, 3, 1, 2)
    assert [reduced.key(i).name for i in range(2)] == ["home", "short"]
    assert reduced.key_time.tolist() == [0.5, 0.0]
    assert reduced.key_qpos.tolist() == [[0.1, 0.2], [0.3, -0.1]]
    assert reduced.key_qvel.tolist() == [[1.0, 5.0], [0.0, 0.0]]
    assert reduced.key_ctrl.tolist() == [[0.1, 0.2, 0.4], [0.0, 0.0, 0.0]]
    assert reduced.key_act.tolist() == [[0.8], [0.0]]
    assert reduced.key_mpos.tolist() == [[1.0, 0.0, 0.5], [1.0, 0.0, 0.0]]
    assert reduced.key_mquat.tolist() == [[0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]]
    assert [reduced.sensor(i).name for i in range(reduced.nsensor)] == ["s_ball_free", "tip_in_f"]  # f is welded, not gone
    assert held.held == {"ball": [0.5, 0.5, -0.5, 0.5], "h": [0.01]}
    assert held.lines() == [
        "held joints (rigid at q0): 'ball' at [0.5, 0.5, -0.5, 0.5], 'h' at 0.01",
        "removed with them: actuator 'hact', sensor 's_ball'",
        STATIC,
    ]
    # every body where the full model puts it with the held joints at q0 (the ball's quaternion normalised)
    df, dr = mujoco.MjData(full), mujoco.MjData(reduced)
    rng = np.random.default_rng(7)
    for _ in range(3):
        q = q0.copy()
        q[[0, 5]] += rng.uniform(-0.5, 0.5, 2)
        df.qpos[:], dr.qpos[:] = q, q[[0, 5]]
        mujoco.mj_forward(full, df)
        mujoco.mj_forward(reduced, dr)
        np.testing.assert_allclose(dr.xpos[1:], df.xpos[1:], atol=1e-12)
        np.testing.assert_allclose(dr.xquat[1:] * np.sign(dr.xquat[1:, :1]), df.xquat[1:] * np.sign(df.xquat[1:, :1]), atol=1e-12)
        Hf, Hr = np.zeros((6, 6)), np.zeros((2, 2))
        mujoco.mj_fullM(full, df, Hf)
        mujoco.mj_fullM(reduced, dr, Hr)
        np.testing.assert_allclose(Hr, Hf[np.ix_([0, 4], [0, 4])], rtol=1e-12, atol=1e-12)


def test_a_model_where_nothing_is_held_is_left_as_it_is():
    xml = KEYS.replace('<joint name="ball" type="ball" pos="0.01 0 0"/>', "").replace(
        '<joint name="h" type="slide" axis="1 0 0"/>', ""
    )
    xml = xml.replace('<general name="hact" joint="h" dyntype="integrator" gainprm="1" biasprm="0"/>', "")
    xml = xml.replace('<ballquat name="s_ball" joint="ball"/>', "").replace(
        '<framepos name="tip_in_f" objtype="body" objname="l3"\n    reftype="body" refname="f"/>', ""
    )
    xml = xml.replace(
        'qpos="0.1 0.5 0.5 -0.5 0.5 0.2 0.01" qvel="1 2 3 4 5 6" ctrl="0.1 0.2 0.3 0.4"\n      act="0.7 0.8"',
        'qpos="0.1 0.2" qvel="1 5" ctrl="0.1 0.2 0.4" act="0.8"',
    ).replace('qpos="0.3 1 0 0 0 -0.1 0.02"', 'qpos="0.3 -0.1"')
    spec = mujoco.MjSpec.from_string(xml)
    full = spec.compile()
    held = hold_joints(spec, full, "k.xml", ["c1", "c2"], full.qpos0)
    assert held == Held(["c1", "c2"], {}, [], [STATIC])
    assert held.lines() == [STATIC]
    reduced = spec.compile()
    assert reduced.key_qvel.tolist() == [[1.0, 5.0], [0.0, 0.0]] and reduced.nkey == 2


def test_joint_and_tendon_equalities_on_controlled_joints_are_refused_naming_them():
    base = KEYS.replace(
        "</actuator>",
        "</actuator><tendon><fixed name='tc'><joint joint='c1' coef='1'/><joint joint='c2' coef='1'/>"
        "</fixed><fixed name='th'><joint joint='h' coef='1'/></fixed></tendon>",
    )
    cases = {
        "<joint name='j' joint1='c1' joint2='h'/>": "equality 'j': a joint constraint that couples controlled joint 'c1'",
        "<joint name='j' joint1='c1' joint2='c2'/>": "equality 'j': a joint constraint that couples controlled joints 'c1', 'c2'",
        "<tendon name='t' tendon1='tc' tendon2='th'/>": (
            "equality 't': a tendon constraint that couples controlled joints 'c1', 'c2'"
        ),
    }
    for eq, why in cases.items():
        spec = mujoco.MjSpec.from_string(base.replace("<keyframe>", f"<equality>{eq}</equality><keyframe>"))
        m = spec.compile()
        with pytest.raises(ModelError) as exc:
            hold_joints(spec, m, "k.xml", ["c1", "c2"], m.key_qpos[0])
        assert str(exc.value) == (
            f"k.xml: {why}; only constraints within held parts are removed (hold the joints it ties, or delete it)"
        )
    # a tendon equality between a held tendon and none: removed with the tendon
    spec = mujoco.MjSpec.from_string(
        base.replace("<keyframe>", "<equality><tendon name='t1' tendon1='th'/></equality><keyframe>")
    )
    m = spec.compile()
    held = hold_joints(spec, m, "k.xml", ["c1", "c2"], m.key_qpos[0])
    assert held.removed == ["actuator 'hact'", "tendon 'th'", "equality 't1'", "sensor 's_ball'"]
    assert spec.compile().ntendon == 1


def test_a_connect_across_two_branches_names_the_controlled_joints_of_both():
    xml = """
<mujoco><worldbody><body name="base"><joint name="c0" axis="0 0 1"/><geom size="0.05"/>
  <body name="a" pos="0.2 0 0"><joint name="a1" axis="0 1 0"/><geom size="0.03"/></body>
  <body name="b" pos="-0.2 0 0"><joint name="b1" axis="0 1 0"/><geom size="0.03"/></body>
</body></worldbody>
<equality><connect name="tie" body1="a" body2="b" anchor="0 0 0"/></equality>
<actuator><motor joint="c0"/><motor joint="a1"/><motor joint="b1"/></actuator></mujoco>"""
    spec = mujoco.MjSpec.from_string(xml)
    m = spec.compile()
    with pytest.raises(ModelError) as exc:
        hold_joints(spec, m, "two.xml", ["c0", "a1", "b1"], m.qpos0)
    assert str(exc.value) == (
        "two.xml: equality 'tie': a connect constraint that couples controlled joints 'a1', 'b1'; "
        "only constraints within held parts are removed (hold the joints it ties, or delete it)"
    )


def test_a_held_actuator_after_a_kept_one_with_activations_takes_only_its_own_activation_out_of_the_keyframes():
    """hact's activation comes second here (m1b's first): the keyframes keep m1b's, 0.7."""
    hact = '<general name="hact" joint="h" dyntype="integrator" gainprm="1" biasprm="0"/>'
    xml = KEYS.replace(hact + "\n", "").replace('dynprm="0.1"/>', 'dynprm="0.1"/>\n    ' + hact)
    spec = mujoco.MjSpec.from_string(xml)
    full = spec.compile()
    assert [full.actuator(a).name for a in range(full.nu)] == ["m1", "m2", "m1b", "hact"]
    assert (full.actuator_actadr[2], full.actuator_actadr[3]) == (0, 1)
    hold_joints(spec, full, "keys.xml", ["c1", "c2"], full.key_qpos[0])
    reduced = spec.compile()
    assert reduced.key_act.tolist() == [[0.7], [0.0]]
    assert reduced.key_ctrl.tolist() == [[0.1, 0.2, 0.3], [0.0, 0.0, 0.0]]


def test_keyframes_of_a_model_without_actuators_keep_the_controlled_entries():
    """hold_joints takes the controlled joints as given: a model with no actuator at all still has its keyframes trimmed."""
    xml = (
        "<mujoco><worldbody><body name='a'><joint name='c' axis='0 0 1'/><geom size='.05'/>"
        "<body name='b' pos='.2 0 0'><joint name='h' axis='0 1 0'/><geom size='.02'/></body></body></worldbody>"
        "<keyframe><key name='home' qpos='0.3 0.1' qvel='1 2'/></keyframe></mujoco>"
    )
    spec = mujoco.MjSpec.from_string(xml)
    full = spec.compile()
    assert full.nu == 0
    held = hold_joints(spec, full, "bare.xml", ["c"], full.key_qpos[0])
    reduced = spec.compile()
    assert held.held == {"h": [0.1]}
    assert (reduced.key_qpos.tolist(), reduced.key_qvel.tolist(), reduced.key_ctrl.size) == ([[0.3]], [[1.0]], 0)
