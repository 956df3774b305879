"""Held joints: the reduced model's mass matrix and gravity equal the full model's, restricted to the
controlled DoFs with the held joints at q0 and zero velocity (both from MuJoCo)."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from gpnft.errors import ModelError
from gpnft.plants.held import hold_joints, select_joints

MODELS = Path(__file__).resolve().parents[1] / "models"

# a chain mixing every case: held hinge with an off-origin anchor and a ref, held slide, held ball,
# a body with a held joint before a controlled one, a fixed tendon + equality between held joints
CHAIN = """
<mujoco>
  <worldbody>
    <body name="l1" pos="0 0 0.3">
      <joint name="c1" axis="0 0 1"/><geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03"/>
      <body name="l2" pos="0.3 0 0" euler="0.3 0 0.2">
        <joint name="h_hinge" axis="0 1 1" pos="0.05 0.02 0" ref="0.2"/>
        <joint name="c2" axis="0 1 0"/><geom type="capsule" fromto="0 0 0 0.25 0 0.05" size="0.03"/>
        <body name="l3" pos="0.25 0 0.05">
          <joint name="h_slide" type="slide" axis="1 0.5 0" ref="0.01"/><geom type="box" size="0.05 0.03 0.02"/>
          <body name="l4" pos="0.1 0 0">
            <joint name="h_ball" type="ball" pos="0.02 0 0"/><geom type="capsule" fromto="0 0 0 0.15 0 0" size="0.02"/>
            <body name="l5" pos="0.15 0 0"><joint name="c3" axis="1 0 0"/><geom type="sphere" size="0.04" pos="0.03 0.01 0"/>
              <body name="fa" pos="0.05 0 0"><joint name="fa" type="slide" axis="0 1 0"/>
                <geom type="box" size="0.01 0.01 0.02"/></body>
              <body name="fb" pos="0.05 0 0"><joint name="fb" type="slide" axis="0 -1 0"/>
                <geom type="box" size="0.01 0.01 0.02"/></body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon><fixed name="split"><joint joint="fa" coef="0.5"/><joint joint="fb" coef="0.5"/></fixed></tendon>
  <equality><joint name="couple" joint1="fa" joint2="fb"/></equality>
  <actuator>
    <motor name="m1" joint="c1"/><motor name="m2" joint="c2"/><motor name="m3" joint="c3"/>
    <motor name="mh" joint="h_hinge"/><position name="grip" tendon="split" kp="10"/>
  </actuator>
  <sensor><jointpos name="s_fa" joint="fa"/><jointpos name="s_c1" joint="c1"/></sensor>
</mujoco>
"""


def _compare(full: mujoco.MjModel, reduced: mujoco.MjModel, controlled: list[str], qfull: np.ndarray, seed: int) -> None:
    rng = np.random.default_rng(seed)
    dofs = [int(full.jnt_dofadr[full.joint(n).id]) for n in controlled]
    qadr = [int(full.jnt_qposadr[full.joint(n).id]) for n in controlled]
    for _ in range(3):
        q = qfull.copy()
        q[qadr] += rng.uniform(-0.5, 0.5, len(qadr))
        df, dr = mujoco.MjData(full), mujoco.MjData(reduced)
        df.qpos[:] = q
        dr.qpos[:] = q[qadr]
        mujoco.mj_forward(full, df)
        mujoco.mj_forward(reduced, dr)
        Hf, Hr = np.zeros((full.nv, full.nv)), np.zeros((reduced.nv, reduced.nv))
        mujoco.mj_fullM(full, df, Hf)
        mujoco.mj_fullM(reduced, dr, Hr)
        np.testing.assert_allclose(Hr, Hf[np.ix_(dofs, dofs)], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(dr.qfrc_bias, df.qfrc_bias[dofs], rtol=1e-12, atol=1e-12)  # gravity (q' = 0)
        np.testing.assert_allclose(dr.xpos, df.xpos, atol=1e-12)  # every body where the full model puts it


def test_chain_held_joints_match_full_model():
    spec = mujoco.MjSpec.from_string(CHAIN)
    full = spec.compile()
    controlled = select_joints(full, "chain.xml", ["c1", "c2", "c3"])
    q0 = full.qpos0.copy()
    q0[full.jnt_qposadr[full.joint("h_hinge").id]] = 0.9
    q0[full.jnt_qposadr[full.joint("h_slide").id]] = -0.04
    b = full.jnt_qposadr[full.joint("h_ball").id]
    q0[b : b + 4] = np.array([0.9, 0.1, -0.3, 0.2]) / np.linalg.norm([0.9, 0.1, -0.3, 0.2])
    q0[full.jnt_qposadr[full.joint("fa").id]] = 0.02
    q0[full.jnt_qposadr[full.joint("fb").id]] = 0.015
    held = hold_joints(spec, full, "chain.xml", controlled, q0)
    reduced = spec.compile()
    # the joint equality 'couple' closes fa = fb: both move to where it holds (neither is set by plant.hold)
    assert held.held["fa"] == pytest.approx([0.0175], abs=1e-12) and held.held["fb"] == pytest.approx([0.0175], abs=1e-12)
    for name in ("fa", "fb"):
        q0[full.jnt_qposadr[full.joint(name).id]] = held.held[name][0]
    assert reduced.nv == 3 and reduced.ntendon == 0 and reduced.neq == 0
    assert [reduced.actuator(i).name for i in range(reduced.nu)] == ["m1", "m2", "m3"]
    assert [reduced.sensor(i).name for i in range(reduced.nsensor)] == ["s_c1"]
    assert held.removed == ["actuator 'mh'", "actuator 'grip'", "tendon 'split'", "equality 'couple'", "sensor 's_fa'"]
    _compare(full, reduced, controlled, q0, seed=1)


def test_panda_fingers_held_open_and_closed():
    path = MODELS / "panda_servo.xml"
    for fingers in ([0.04, 0.04], [0.0, 0.0]):
        spec = mujoco.MjSpec.from_file(str(path))
        full = spec.compile()
        controlled = select_joints(full, path, None)  # default: the joints driven by a joint actuator
        assert controlled == [f"joint{i}" for i in range(1, 8)]
        q0 = full.key_qpos[0].copy()
        q0[7:] = fingers
        held = hold_joints(spec, full, path, controlled, q0)
        reduced = spec.compile()
        assert held.held == {"finger_joint1": [fingers[0]], "finger_joint2": [fingers[1]]}
        np.testing.assert_array_equal(reduced.key_qpos[0], full.key_qpos[0][:7])
        assert reduced.key_ctrl.shape == (1, 7)
        _compare(full, reduced, controlled, q0, seed=2)


def test_free_joint_refused():
    xml = "<mujoco><worldbody><body><freejoint name='base'/><geom size='.1'/></body></worldbody></mujoco>"
    m = mujoco.MjModel.from_xml_string(xml)
    with pytest.raises(
        ModelError, match=r"^f.xml: joint 'base': free joints \(a floating base or a loose body\) are not supported"
    ):
        select_joints(m, "f.xml", None)


def test_unknown_controlled_joint_names_the_allowed_ones():
    m = mujoco.MjModel.from_xml_string(CHAIN)
    with pytest.raises(
        ModelError, match=r"plant.joints: no hinge or slide joint 'elbow' \(allowed: c1, h_hinge, c2, h_slide, c3, fa, fb\)"
    ):
        select_joints(m, "chain.xml", ["c1", "elbow"])


def test_held_joint_after_a_controlled_one_on_the_same_body_refused():
    spec = mujoco.MjSpec.from_string(
        CHAIN.replace('<joint name="c2" axis="0 1 0"/>', "").replace(
            '<joint name="h_hinge" axis="0 1 1" pos="0.05 0.02 0" ref="0.2"/>',
            '<joint name="c2" axis="0 1 0"/><joint name="h_hinge" axis="0 1 1" pos="0.05 0.02 0" ref="0.2"/>',
        )
    )
    m = spec.compile()
    with pytest.raises(ModelError, match="joint 'c2': a held joint follows this controlled joint on the same body"):
        hold_joints(spec, m, "chain.xml", ["c1", "c2", "c3"], m.qpos0)


def test_refusals_name_the_file_the_element_and_why():
    """select_joints: a model without an actuated hinge or slide, a joint listed twice; hold_joints: a
    loose free body (left out, not refused), a held joint on a body inside a <frame>: one line naming file and element."""
    bare = "<mujoco><worldbody><body><joint name='j' axis='0 0 1'/><geom size='.1'/></body></worldbody></mujoco>"
    with pytest.raises(ModelError) as exc:
        select_joints(mujoco.MjModel.from_xml_string(bare), "b.xml", None)
    assert str(exc.value) == "b.xml: <actuator>: no hinge or slide joint is driven by an actuator (nothing to control)"
    m = mujoco.MjModel.from_xml_string(CHAIN)
    with pytest.raises(ModelError) as exc:
        select_joints(m, "chain.xml", ["c1", "c2", "c1"], "plant.joints")
    assert str(exc.value) == "chain.xml: plant.joints: lists a joint twice"
    # a loose body with a free joint (MuJoCo allows one only at the top level) is not the arm's: it is left
    # out with one note, not refused (a scene's object; the free base of the arm itself: plant.base)
    free = (
        "<mujoco><worldbody><body name='arm'><joint name='c' axis='0 0 1'/><geom size='.1'/></body>"
        "<body name='loose' pos='1 0 0'><freejoint name='f'/><geom size='.1'/></body></worldbody>"
        "<actuator><motor joint='c'/></actuator></mujoco>"
    )
    spec = mujoco.MjSpec.from_string(free)
    mf = spec.compile()
    held = hold_joints(spec, mf, "f.xml", ["c"], mf.qpos0)
    assert held.controlled == ["c"] and "f" not in held.held
    assert any("'loose'" in note and "'f'" in note for note in held.notes), held.notes
    assert spec.compile().njnt == 1
    framed = (
        "<mujoco><worldbody><body name='arm'><joint name='c' axis='0 0 1'/><geom size='.1'/>"
        "<frame pos='0.2 0 0'><body name='tip'><joint name='h' axis='0 1 0'/><geom size='.05'/></body></frame>"
        "</body></worldbody><actuator><motor joint='c'/></actuator></mujoco>"
    )
    spec = mujoco.MjSpec.from_string(framed)
    mf = spec.compile()
    with pytest.raises(ModelError) as exc:
        hold_joints(spec, mf, "fr.xml", ["c"], mf.qpos0)
    assert str(exc.value) == "fr.xml: body 'tip': holding a joint of a body inside a <frame> is not supported"
