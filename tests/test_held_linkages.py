"""Closing a held linkage and placing held bodies: the closing sees only the constraints it removes (not a
weld to a mocap body, none when the file disables equality constraints), takes held values given as
integers, ends at round-off; held bodies sit where MuJoCo puts them for a slide before a hinge on one
body, a ball held at an unnormalised quaternion, and a free base held at the identity orientation."""

from pathlib import Path

import mujoco
import numpy as np
import pytest
from test_held import _compare

from gpnft.plants.held import CLOSE_TOL, hold_joints, select_joints

ASSETS = Path(__file__).resolve().parent / "assets"

# two held hinges on one link, tied by a joint equality (ha = hb): the nearest pose to (ha, hb) that
# satisfies it is the orthogonal projection onto ha = hb, both at the mean
MIRROR = """
<mujoco>
  <worldbody>
    <body name="l1" pos="0 0 0.3"><joint name="c1" axis="0 0 1"/><geom type="capsule" fromto="0 0 0 0.2 0 0" size="0.02"/>
      <body name="fa" pos="0.2 0.03 0"><joint name="ha" axis="0 1 0"/><geom type="capsule" fromto="0 0 0 0.1 0 0" size="0.01"/>
        </body>
      <body name="fb" pos="0.2 -0.03 0"><joint name="hb" axis="0 1 0"/><geom type="capsule" fromto="0 0 0 0.1 0 0" size="0.01"/>
        </body>
    </body>
    <body name="target" mocap="true" pos="0.5 0.5 0.5"><geom size="0.01" contype="0" conaffinity="0"/></body>
  </worldbody>
  <equality><joint name="mirror" joint1="ha" joint2="hb"/></equality>
  <actuator><motor joint="c1"/></actuator>
</mujoco>
"""


def _hold(xml: str, qpos, pinned=()):
    spec = mujoco.MjSpec.from_string(xml)
    full = spec.compile()
    held = hold_joints(spec, full, "link.xml", ["c1"], qpos, pinned)
    return full, spec.compile(), held


def _equality_rows(m: mujoco.MjModel, qpos) -> np.ndarray:
    d = mujoco.MjData(m)
    d.qpos[:] = qpos
    mujoco.mj_forward(m, d)
    return np.array([d.efc_pos[i] for i in range(d.nefc) if d.efc_type[i] == mujoco.mjtConstraint.mjCNSTR_EQUALITY])


def test_the_linkage_closes_to_the_projection_and_a_weld_to_a_mocap_body_is_not_part_of_it():
    xml = MIRROR.replace("</equality>", "<weld name='reach' body1='fa' body2='target'/></equality>")
    full, reduced, held = _hold(xml, [0.0, 0.4, 0.0])
    assert _equality_rows(full, [0.0, 0.4, 0.0]).size == 7  # the full model: the mirror's row and the weld's six, open
    assert held.held == {"ha": pytest.approx([0.2], abs=1e-12), "hb": pytest.approx([0.2], abs=1e-12)}
    assert held.lines() == [
        "held joints (rigid at q0): 'ha' at 0.2, 'hb' at 0.2",
        "removed with them: equality 'mirror'",
        "equality 'reach' removed: a weld of mocap body 'target' to body 'fa'",
        "kept as static geometry (no contacts unless plant.truth.contacts: true): body 'target' (mocap, not driven)",
    ]
    _compare(full, reduced, ["c1"], np.array([0.0, *held.held["ha"], *held.held["hb"]]), seed=21)


def test_held_values_given_as_integers_close_the_same():
    _, _, held = _hold(MIRROR, [0, 1, 0])
    assert held.held == {"ha": pytest.approx([0.5], abs=1e-12), "hb": pytest.approx([0.5], abs=1e-12)}


def test_a_file_that_disables_equality_constraints_has_no_linkage_to_close():
    """MuJoCo does not enforce the mirror in this file, so the held values are the ones given."""
    xml = MIRROR.replace("<worldbody>", '<option><flag equality="disable"/></option><worldbody>')
    q = np.array([0.0, 0.4, 0.0])
    full, reduced, held = _hold(xml, q)
    assert _equality_rows(full, q).size == 0
    assert held.held == {"ha": [0.4], "hb": [0.0]}
    assert held.lines() == [
        "held joints (rigid at q0): 'ha' at 0.4, 'hb' at 0",
        "removed with them: equality 'mirror'",
        "kept as static geometry (no contacts unless plant.truth.contacts: true): body 'target' (mocap, not driven)",
    ]
    _compare(full, reduced, ["c1"], q, seed=22)


@pytest.mark.parametrize("name", ["xarm7_hand.xml", "ur5e_2f85.xml"])
def test_a_four_bar_closes_to_round_off_from_every_driver_value(name):
    """The closing iterates to its own target, a thousandth of the warning's CLOSE_TOL (1e-13 m, near round-off
    for a gripper's dimensions), not merely below the warning threshold: MuJoCo's residuals at the held values."""
    path = ASSETS / name
    spec0 = mujoco.MjSpec.from_file(str(path))
    full = spec0.compile()
    controlled = select_joints(full, path, None)
    drivers = ("left_driver_joint", "right_driver_joint")
    for value in np.linspace(0.05, 0.75, 8):
        spec = mujoco.MjSpec.from_file(str(path))
        q = full.key_qpos[0].copy()
        for d in drivers:
            q[full.jnt_qposadr[full.joint(d).id]] = value
        held = hold_joints(spec, full, path, controlled, q, drivers)
        solved = q.copy()
        for joint, (v,) in held.held.items():
            solved[full.jnt_qposadr[full.joint(joint).id]] = v
        assert np.max(np.abs(_equality_rows(full, solved))) <= CLOSE_TOL * 1e-3, value


# a slide then a hinge (off its body's origin, with refs) held on one body, and a ball held off its origin
POSES = """
<mujoco>
  <worldbody>
    <body name="l1" pos="0 0 0.3"><joint name="c1" axis="0 0 1"/><geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03"/>
      <body name="l2" pos="0.3 0 0" euler="0.2 0 0.1">
        <joint name="hs" type="slide" axis="1 0.5 0" ref="0.01"/><joint name="hh" axis="0 1 1" pos="0.02 0.01 0" ref="0.1"/>
        <geom type="capsule" fromto="0 0 0 0.2 0 0.03" size="0.02"/>
        <body name="l3" pos="0.2 0 0.03">
          <joint name="hb" type="ball" pos="0.03 0.01 -0.02"/><geom type="box" size="0.04 0.02 0.01" pos="0.04 0 0"/>
          <body name="l4" pos="0.1 0 0"><joint name="c2" axis="1 0 0"/><geom type="sphere" size="0.03" pos="0.02 0.01 0"/></body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator><motor joint="c1"/><motor joint="c2"/></actuator>
</mujoco>
"""


def test_held_bodies_sit_where_mujoco_puts_them_slide_before_hinge_and_an_unnormalised_ball():
    """A ball's quaternion in the given qpos need not be unit (mj_forward normalises it): the held body goes by its direction."""
    spec = mujoco.MjSpec.from_string(POSES)
    full = spec.compile()
    q = full.qpos0.copy()
    q[full.jnt_qposadr[full.joint("hs").id]] = 0.05
    q[full.jnt_qposadr[full.joint("hh").id]] = 0.7
    b = full.jnt_qposadr[full.joint("hb").id]
    q[b : b + 4] = 2.0 * np.array([0.8, 0.2, -0.4, 0.4]) / np.linalg.norm([0.8, 0.2, -0.4, 0.4])
    held = hold_joints(spec, full, "poses.xml", ["c1", "c2"], q)
    assert sorted(held.held) == ["hb", "hh", "hs"]
    _compare(full, spec.compile(), ["c1", "c2"], q, seed=23)


# a floating base (free joint, 7 qpos) with one controlled hinge and one held slide: nq = 9
FLOAT = """
<mujoco>
  <worldbody>
    <body name="base"><freejoint name="float"/><geom size="0.05"/>
      <body name="link" pos="0 0 0.1"><joint name="c" axis="0 0 1"/><geom type="capsule" fromto="0 0 0 0.2 0 0" size="0.02"/>
        <body name="finger" pos="0.2 0 0"><joint name="fj" type="slide" axis="0 1 0"/><geom size="0.01"/></body>
      </body>
    </body>
  </worldbody>
  <actuator><motor joint="c"/></actuator>
  <keyframe><key name="home" qpos="0.3 -0.2 0.5 1 0 0 0 0.1 0.02"/></keyframe>
</mujoco>
"""


def test_a_fixed_free_base_at_the_identity_orientation_and_the_joints_after_it_are_held():
    spec = mujoco.MjSpec.from_string(FLOAT)
    full = spec.compile()
    controlled = select_joints(full, "float.xml", None, base="fixed")
    assert controlled == ["c"]
    held = hold_joints(spec, full, "float.xml", controlled, full.key_qpos[0])
    reduced = spec.compile()
    assert held.held == {"fj": [0.02]}  # the held joint after the free one; the free one is on its own line
    assert held.notes == [
        "plant.base: fixed: free joint 'float' of body 'base' welded to the world at pos [0.3, -0.2, 0.5], quat [1, 0, 0, 0]"
    ]
    np.testing.assert_array_equal(reduced.body("base").pos, [0.3, -0.2, 0.5])
    np.testing.assert_array_equal(reduced.body("base").quat, [1.0, 0.0, 0.0, 0.0])
    _compare(full, reduced, controlled, full.key_qpos[0], seed=24)
