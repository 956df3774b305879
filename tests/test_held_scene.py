"""A scene around the arm, element by element: what names a left-out loose object (actuators on its body
or sites, a tendon on it, sensors on its sites, cameras or as their reference, welds to it) goes with it,
the same kinds of element on the arm stay and read what the full model reads, and a free joint is judged
by the tree it is in whatever the bodies' order."""

import mujoco
import numpy as np
import pytest

from gpnft.errors import ModelError
from gpnft.plants.held import FREE_BASE, hold_joints, select_joints

# the loose object comes first (body 1, site 0, camera 0) so that no index of it is 0 or the last; the weld to the
# mocap body comes before the weld to the loose object, which must still be judged
SCENE = """
<mujoco>
  <worldbody>
    <body name="ball" pos="1 0 0.1">
      <freejoint name="ball_free"/><geom name="ball" size="0.05"/><site name="ball_site"/>
      <camera name="ball_cam" pos="0 0 0.2" resolution="64 48"/>
      <body name="lid" pos="0 0 0.05"><joint name="lid_hinge" axis="1 0 0"/><geom name="lid" size="0.02"/>
        <site name="lid_site" pos="0 0.01 0"/></body>
    </body>
    <body name="l1" pos="0 0 0.3">
      <joint name="c1" axis="0 0 1"/><geom name="l1" type="capsule" fromto="0 0 0 0.3 0 0" size="0.03"/>
      <site name="s1" pos="0.1 0 0"/><camera name="arm_cam" pos="0 0 0.1" resolution="64 48"/>
      <body name="l2" pos="0.3 0 0">
        <joint name="c2" axis="0 1 0"/><geom name="l2" type="capsule" fromto="0 0 0 0.2 0 0" size="0.02"/>
        <site name="s2" pos="0.1 0 0"/>
        <body name="f" pos="0.2 0 0"><joint name="h" type="slide" axis="1 0 0"/><geom name="f" size="0.01"/></body>
      </body>
    </body>
    <body name="target" mocap="true" pos="0.5 0 0.3"><geom name="target" size="0.02" contype="0" conaffinity="0"/></body>
  </worldbody>
  <contact><exclude body1="l1" body2="f"/><pair geom1="l1" geom2="f"/></contact>
  <tendon><spatial name="ball_rope"><site site="ball_site"/><site site="lid_site"/></spatial></tendon>
  <equality>
    <weld name="to_target" body1="l2" body2="target"/>
    <weld name="hold_ball" body1="l2" body2="ball"/>
  </equality>
  <actuator>
    <motor name="m1" joint="c1"/><motor name="m2" joint="c2"/>
    <adhesion name="ball_grip" body="ball" ctrlrange="0 1"/><adhesion name="arm_grip" body="f" ctrlrange="0 1"/>
    <motor name="ball_push" site="ball_site" gear="1 0 0 0 0 0"/><motor name="arm_push" site="s2" gear="0 0 1 0 0 0"/>
  </actuator>
  <sensor>
    <clock name="clk"/>
    <framepos name="ball_from_arm" objtype="site" objname="s1" reftype="site" refname="ball_site"/>
    <framepos name="arm_site" objtype="site" objname="s2"/>
    <camprojection name="arm_view" site="s2" camera="arm_cam"/>
    <camprojection name="ball_view" site="s1" camera="ball_cam"/>
    <distance name="gap" geom1="l1" geom2="f"/>
    <framepos name="lid_pos" objtype="body" objname="lid"/>
  </sensor>
</mujoco>
"""


def _names(m: mujoco.MjModel, kind: mujoco.mjtObj, n: int) -> list[str]:
    return [mujoco.mj_id2name(m, kind, i) for i in range(n)]


def test_what_names_a_loose_object_goes_with_it_and_the_same_kinds_on_the_arm_stay():
    spec = mujoco.MjSpec.from_string(SCENE)
    full = spec.compile()
    assert full.body("ball").id == 1 and full.site("ball_site").id == 0 and full.camera("ball_cam").id == 0
    controlled = select_joints(full, "scene.xml", None)
    assert controlled == ["c1", "c2"]  # the joint motors' joints; the loose object's free joint is not the arm's
    held = hold_joints(spec, full, "scene.xml", controlled, full.qpos0)
    reduced = spec.compile()
    assert held.lines() == [
        "held joints (rigid at q0): 'h' at 0",
        "removed with them: actuator 'ball_grip', actuator 'ball_push', tendon 'ball_rope', sensor 'ball_from_arm', "
        "sensor 'ball_view', sensor 'lid_pos'",
        "equality 'to_target' removed: a weld of mocap body 'target' to body 'l2'",
        "equality 'hold_ball' removed: a weld to body 'ball', left out",
        "body 'ball' left out: not part of the arm (joints 'ball_free', 'lid_hinge')",
        "kept as static geometry (no contacts unless plant.truth.contacts: true): body 'target' (mocap, not driven)",
    ]
    assert _names(reduced, mujoco.mjtObj.mjOBJ_ACTUATOR, reduced.nu) == ["m1", "m2", "arm_grip", "arm_push"]
    assert _names(reduced, mujoco.mjtObj.mjOBJ_SENSOR, reduced.nsensor) == ["clk", "arm_site", "arm_view", "gap"]
    assert (reduced.ntendon, reduced.neq, reduced.nexclude, reduced.npair, reduced.ncam) == (0, 0, 1, 1, 1)
    assert _names(reduced, mujoco.mjtObj.mjOBJ_BODY, reduced.nbody) == ["world", "l1", "l2", "f", "target"]
    # the exclusion and the pair between two arm bodies are the file's, and each kept element is the same one
    assert [
        mujoco.mj_id2name(reduced, mujoco.mjtObj.mjOBJ_GEOM, int(g)) for g in (reduced.pair_geom1[0], reduced.pair_geom2[0])
    ] == [
        "l1",
        "f",
    ]
    sig = int(reduced.exclude_signature[0])
    assert {mujoco.mj_id2name(reduced, mujoco.mjtObj.mjOBJ_BODY, b) for b in (sig >> 16, sig & 0xFFFF)} == {"l1", "f"}
    # the kept sensors read what the full model's read, at a pose of the controlled joints
    df, dr = mujoco.MjData(full), mujoco.MjData(reduced)
    df.qpos[:] = full.qpos0
    df.qpos[[full.jnt_qposadr[full.joint(n).id] for n in controlled]] = [0.4, -0.3]
    dr.qpos[:] = [0.4, -0.3]
    mujoco.mj_forward(full, df)
    mujoco.mj_forward(reduced, dr)
    for name in ("clk", "arm_site", "arm_view", "gap"):
        np.testing.assert_allclose(dr.sensor(name).data, df.sensor(name).data, atol=1e-12)


def test_a_free_joint_is_judged_by_its_tree_not_by_where_it_comes_in_the_file():
    """A loose object's free joint (first in the file) is skipped, and the arm's free base after it is still refused."""
    xml = (
        "<mujoco><worldbody><body name='box'><freejoint name='box_free'/><geom size='.1'/></body>"
        "<body name='base' pos='1 0 0'><freejoint name='base_free'/><geom size='.1'/>"
        "<body name='link'><joint name='c' axis='0 0 1'/><geom size='.05'/></body></body></worldbody>"
        "<actuator><motor joint='c'/></actuator></mujoco>"
    )
    m = mujoco.MjModel.from_xml_string(xml)
    with pytest.raises(ModelError) as exc:
        select_joints(m, "two.xml", None)
    assert str(exc.value) == f"two.xml: joint 'base_free': {FREE_BASE}"
    assert select_joints(m, "two.xml", None, base="fixed") == ["c"]


def test_with_nothing_to_control_a_free_joint_is_refused_even_with_a_fixed_base():
    """No controlled joint, so no arm: every free joint is a loose body's, refused before the missing actuator."""
    m = mujoco.MjModel.from_xml_string(
        "<mujoco><worldbody><body name='b'><freejoint name='f'/><geom size='.1'/></body></worldbody></mujoco>"
    )
    for base in ("refuse", "fixed"):
        with pytest.raises(ModelError) as exc:
            select_joints(m, "one.xml", None, base=base)
        assert str(exc.value) == f"one.xml: joint 'f': {FREE_BASE}"
