"""Tendons and equality constraints as holding leaves them: a spatial tendon is judged by every body on its
path (its sites and the geoms it wraps), a tendon equality by both tendons, each equality on its own
whatever comes before it, and a model where nothing is held still loses what only ties rigid parts."""

import mujoco
import numpy as np
import pytest
from test_held import _compare

from gpnft.errors import ModelError
from gpnft.plants.held import hold_joints

# site 0 and geom 0 on link a, so that an index 0 is a real one; the wrapping geoms are on a, the sites on b
TENDONS = """
<mujoco>
  <worldbody>
    <body name="a" pos="0 0 0.3">
      <joint name="c1" axis="0 0 1"/>
      <geom name="ga" type="sphere" size="0.03" pos="0.3 0.06 0.02"/>
      <geom name="ga2" type="cylinder" size="0.02 0.05" pos="0.3 -0.06 0.02" euler="90 0 0"/>
      <site name="sa" pos="0.05 0 0"/>
      <body name="b" pos="0.3 0 0">
        <joint name="c2" axis="0 1 0"/><geom name="gb" type="capsule" fromto="0 0 0 0.2 0 0" size="0.02"/>
        <site name="sb" pos="0.05 0 0.03"/>
        <body name="f" pos="0.2 0 0"><joint name="h" type="slide" axis="1 0 0"/><geom name="gf" size="0.01"/>
          <site name="sf" pos="0 0 0.02"/></body>
        <body name="g" pos="0.2 0 0.05"><joint name="h2" type="slide" axis="0 0 1"/><geom name="gg" size="0.01"/></body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <spatial name="rope"><site site="sa"/><site site="sb"/></spatial>
    <spatial name="wrap0"><site site="sb"/><geom geom="ga"/><site site="sf"/></spatial>
    <spatial name="wrap1"><site site="sb"/><geom geom="ga2"/><site site="sf"/></spatial>
    <spatial name="short"><site site="sb"/><site site="sf"/></spatial>
    <fixed name="th"><joint joint="h" coef="1"/></fixed>
    <fixed name="th2"><joint joint="h2" coef="1"/></fixed>
  </tendon>
  <actuator><motor name="m1" joint="c1"/><motor name="m2" joint="c2"/></actuator>
</mujoco>
"""
REFUSED = "; only constraints within held parts are removed (hold the joints it ties, or delete it)"


def _hold(xml: str, controlled=("c1", "c2")):
    spec = mujoco.MjSpec.from_string(xml)
    full = spec.compile()
    held = hold_joints(spec, full, "t.xml", list(controlled), full.qpos0)
    return full, spec.compile(), held


def test_a_spatial_tendon_stays_unless_every_site_and_wrapping_geom_on_its_path_is_rigid_together():
    full, reduced, held = _hold(
        TENDONS.replace("</tendon>", "</tendon><equality><tendon name='te' tendon1='th' tendon2='th2'/></equality>")
    )
    assert full.site("sa").id == 0 and full.geom("ga").id == 0 and full.site("sb").id == 1 and full.geom("ga2").id == 1
    # rope: a to b; wrap0: a, a's sphere, f (on b once h is held); wrap1: a, a's cylinder, b: each spans c2
    names = [mujoco.mj_id2name(reduced, mujoco.mjtObj.mjOBJ_TENDON, t) for t in range(reduced.ntendon)]
    assert names == ["rope", "wrap0", "wrap1"]
    assert held.lines() == [
        "held joints (rigid at q0): 'h' at 0, 'h2' at 0",
        "removed with them: tendon 'th', tendon 'th2', equality 'te'",  # a tendon equality between two removed tendons
        "tendon 'short' removed: its path is rigid once the joints are held",
    ]
    # the kept tendons are as long as the full model's (wrapping included) at poses of the controlled joints
    df, dr = mujoco.MjData(full), mujoco.MjData(reduced)
    rng = np.random.default_rng(11)
    for _ in range(3):
        q = rng.uniform(-0.6, 0.6, 2)
        df.qpos[:2], dr.qpos[:] = q, q
        mujoco.mj_forward(full, df)
        mujoco.mj_forward(reduced, dr)
        np.testing.assert_allclose(dr.ten_length, df.ten_length[:3], rtol=0, atol=1e-12)
    _compare(full, reduced, ["c1", "c2"], full.qpos0, seed=12)


def test_a_tendon_equality_tying_a_removed_tendon_to_one_that_stays_is_refused_naming_what_moves_it():
    """tendon2 is tendon 0 (the spatial 'rope' from a to b): the controlled joint between its bodies is named."""
    xml = TENDONS.replace("</tendon>", "</tendon><equality><tendon name='te' tendon1='th' tendon2='rope'/></equality>")
    with pytest.raises(ModelError) as exc:
        _hold(xml)
    assert str(exc.value) == "t.xml: equality 'te': a tendon constraint that couples controlled joint 'c2'" + REFUSED


def test_each_equality_is_judged_whatever_was_removed_or_left_before_it():
    """A flex's equality (left to the model checks), a tendon equality of removed tendons, a connect between
    two bodies held to the same link and an inactive one on controlled joints, each followed by the next:
    the joint equality of two held joints at the end is still removed."""
    xml = TENDONS.replace(
        "</tendon>",
        "</tendon><deformable><flex name='cord' dim='1' body='a b' vertex='0 0 0 0 0 0' element='0 1'/></deformable>"
        "<equality><flex flex='cord'/><tendon name='te' tendon1='th' tendon2='th2'/>"
        "<connect name='fg' body1='f' body2='g' anchor='0 0 0'/><joint name='off' joint1='c1' joint2='c2' active='false'/>"
        "<joint name='hh' joint1='h' joint2='h2'/></equality>",
    )
    full, reduced, held = _hold(xml)
    assert held.removed == ["tendon 'th'", "tendon 'th2'", "equality 'te'", "equality 'hh'"]
    assert held.notes == [
        "tendon 'short' removed: its path is rigid once the joints are held",
        "equality 'fg' removed: a connect between bodies 'f' and 'g', rigid together once the joints are held",
        "equality 'off' removed: inactive in the file (gpnft never activates it)",
    ]
    assert reduced.neq == 1 and int(reduced.eq_type[0]) == int(mujoco.mjtEq.mjEQ_FLEX)


def test_a_connect_between_sites_is_judged_by_the_sites_bodies():
    """site1 is site 0 (on fa), site2 on fb: both held to l1, so the connect goes, naming the two bodies."""
    xml = """
<mujoco><worldbody><body name="l1"><joint name="c1" axis="0 0 1"/><geom size="0.03"/>
  <body name="fa" pos="0.1 0 0"><joint name="ha" axis="0 1 0"/><geom size="0.01"/><site name="sa" pos="0.05 0 0"/></body>
  <body name="fb" pos="0.2 0 0"><joint name="hb" axis="0 1 0"/><geom size="0.01"/><site name="sb" pos="-0.05 0 0"/></body>
</body></worldbody>
<equality><connect name="tie" site1="sa" site2="sb"/></equality><actuator><motor joint="c1"/></actuator></mujoco>"""
    full, reduced, held = _hold(xml, ["c1"])
    assert full.site("sa").id == 0 and int(full.eq_objtype[0]) == int(mujoco.mjtObj.mjOBJ_SITE)
    assert held.notes == [
        "equality 'tie' removed: a connect between bodies 'fa' and 'fb', rigid together once the joints are held"
    ]
    assert reduced.neq == 0
    _compare(full, reduced, ["c1"], full.qpos0, seed=13)


@pytest.mark.parametrize(
    "extra,line,count",
    [
        (
            "<equality><joint name='off' joint1='c1' joint2='c2' active='false'/></equality>",
            "equality 'off' removed: inactive in the file (gpnft never activates it)",
            "neq",
        ),
        (
            "<tendon><spatial name='short'><site site='sb'/><site site='sb2'/></spatial></tendon>",
            "tendon 'short' removed: its path is rigid once the joints are held",
            "ntendon",
        ),
    ],
    ids=["inactive_equality", "rigid_tendon"],
)
def test_nothing_held_still_removes_what_only_ties_rigid_parts(extra, line, count):
    xml = (
        "<mujoco><worldbody><body name='a'><joint name='c1' axis='0 0 1'/><geom size='0.03'/>"
        "<body name='b' pos='0.2 0 0'><joint name='c2' axis='0 1 0'/><geom size='0.02'/><site name='sb'/>"
        "<site name='sb2' pos='0.05 0 0'/></body></body></worldbody>"
        f"{extra}<actuator><motor joint='c1'/><motor joint='c2'/></actuator></mujoco>"
    )
    full, reduced, held = _hold(xml)
    assert getattr(full, count) == 1 and getattr(reduced, count) == 0
    assert held.lines() == [line] and held.held == {}
    assert reduced.nq == full.nq == 2
