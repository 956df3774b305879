"""Robots as published, part 2: grippers whose four-bar linkages are closed by connect constraints, a
scene around the arm, and a free-joint base welded to the world (tests/assets/, each written after
MuJoCo Menagerie's files, meshes stripped). Checked against MuJoCo on the unmodified files."""

import json
from pathlib import Path

import mujoco
import numpy as np
import pytest
from test_held import _compare
from typer.testing import CliRunner

from gpnft.cli import app
from gpnft.errors import GpnftError, ModelError
from gpnft.plants.base import Plant
from gpnft.plants.describe import describe
from gpnft.plants.held import hold_joints, select_joints
from gpnft.plants.scenario import load_scenario
from gpnft.sim.runner import make_controller, run_controller

ASSETS = Path(__file__).resolve().parent / "assets"
XARM, XARM_YAML = ASSETS / "xarm7_hand.xml", ASSETS / "xarm7_hand.yaml"
UR5E, UR5E_YAML = ASSETS / "ur5e_2f85.xml", ASSETS / "ur5e_2f85.yaml"
SCENE, FLOATING = ASSETS / "xarm7_scene.xml", ASSETS / "xarm7_floating.xml"
XARM_JOINTS = [f"joint{i}" for i in range(1, 8)]
UR5E_JOINTS = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]
runner = CliRunner()


def _residual(m: mujoco.MjModel, qpos: np.ndarray) -> float:
    """The largest equality-constraint residual of the full model at qpos (m or rad)."""
    d = mujoco.MjData(m)
    d.qpos[:] = qpos
    mujoco.mj_forward(m, d)
    rows = [i for i in range(d.nefc) if d.efc_type[i] == mujoco.mjtConstraint.mjCNSTR_EQUALITY]
    assert rows, "the full model's linkages are closed by active equality constraints"
    return float(np.max(np.abs(d.efc_pos[rows])))


def _held(path: Path, controlled: list[str], qpos=None, pinned=()):
    spec = mujoco.MjSpec.from_file(str(path))
    full = spec.compile()
    q = full.key_qpos[0].copy() if qpos is None else qpos
    held = hold_joints(spec, full, path, select_joints(full, path, controlled), q, pinned)
    return full, spec.compile(), held


@pytest.mark.parametrize("path,controlled", [(XARM, XARM_JOINTS), (UR5E, UR5E_JOINTS)], ids=["xarm7", "ur5e_2f85"])
def test_four_bar_gripper_held_matches_the_full_model_with_its_linkage_closed(path, controlled):
    full, reduced, held = _held(path, controlled)
    q0 = full.key_qpos[0].copy()
    assert _residual(full, q0) < 1e-12  # the keyframe closes both four-bars
    assert reduced.nv == len(controlled) and reduced.neq == 0 and reduced.ntendon == 0
    assert [line for line in held.notes if "connect" in line] == [
        f"equality #{e} (unnamed) removed: a connect between bodies {b}, rigid together once the joints are held"
        for e, b in enumerate(
            ["'right_finger' and 'right_inner_knuckle'", "'left_finger' and 'left_inner_knuckle'"]
            if path == XARM
            else ["'right_follower' and 'right_coupler'", "'left_follower' and 'left_coupler'"]
        )
    ]
    _compare(full, reduced, controlled, q0, seed=3)  # H, gravity, every body's position, to round-off


@pytest.mark.parametrize("path,controlled", [(XARM, XARM_JOINTS), (UR5E, UR5E_JOINTS)], ids=["xarm7", "ur5e_2f85"])
def test_gripper_held_half_closed_solves_the_linkage(path, controlled):
    spec = mujoco.MjSpec.from_file(str(path))
    full = spec.compile()
    q = full.key_qpos[0].copy()
    for name in ("left_driver_joint", "right_driver_joint"):
        q[full.jnt_qposadr[full.joint(name).id]] = 0.4
    assert _residual(full, q) > 1e-3  # the drivers alone open the linkage
    held = hold_joints(spec, full, path, controlled, q, ("left_driver_joint", "right_driver_joint"))
    assert held.held["left_driver_joint"] == [0.4] and not any(n.startswith("warning") for n in held.notes)
    solved = q.copy()
    for name, (value,) in held.held.items():
        solved[full.jnt_qposadr[full.joint(name).id]] = value
    assert _residual(full, solved) < 1e-10  # the followers moved so that both four-bars close
    _compare(full, spec.compile(), controlled, solved, seed=4)


def test_held_values_the_linkage_cannot_take_are_warned_about():
    q = mujoco.MjModel.from_xml_path(str(XARM)).key_qpos[0].copy()
    q[7], q[10] = 0.4, 0.1  # left and right drivers apart: the joint equality between them cannot hold
    _, _, held = _held(XARM, XARM_JOINTS, q, ("left_driver_joint", "right_driver_joint"))
    assert held.notes[-1] == (
        "warning: equality #2 (unnamed) stays violated by 0.3 (m or rad) at the held values: "
        "plant.hold asks for a pose the closed linkage cannot take"
    )


def test_a_constraint_on_a_controlled_joint_is_refused_naming_it():
    m = mujoco.MjModel.from_xml_path(str(XARM))
    spec = mujoco.MjSpec.from_file(str(XARM))
    controlled = select_joints(m, XARM, [*XARM_JOINTS, "left_driver_joint"])
    with pytest.raises(ModelError) as exc:
        hold_joints(spec, m, XARM, controlled, m.key_qpos[0])
    assert str(exc.value) == (
        f"{XARM}: equality #1 (unnamed): a connect constraint that couples controlled joint 'left_driver_joint'; "
        "only constraints within held parts are removed (hold the joints it ties, or delete it)"
    )


def test_describe_lists_what_went_with_the_held_gripper():
    text = describe(load_scenario(XARM_YAML))
    for line in (
        "- held joints (rigid at q0): 'left_driver_joint' at 0, 'left_finger_joint' at 0, 'left_inner_knuckle_joint' at 0, "
        "'right_driver_joint' at 0, 'right_finger_joint' at 0, 'right_inner_knuckle_joint' at 0",
        "- removed with them: actuator 'gripper', tendon 'split', equality #2 (unnamed)",
        "- equality #0 (unnamed) removed: a connect between bodies 'right_finger' and 'right_inner_knuckle', "
        "rigid together once the joints are held",
    ):
        assert line in text


def _run(sc, controller="nfttsm"):
    return run_controller(sc, make_controller(controller, sc)).rollout


def test_scene_gives_the_robot_files_trajectories_and_keeps_its_static_geometry(tmp_path):
    short = ["simulation.duration=0.3"]
    robot = load_scenario(XARM_YAML, short)
    scene = load_scenario(XARM_YAML, [*short, f"plant.model={SCENE}"])
    text = describe(scene)
    for line in (
        "- equality 'hand_to_target' removed: a weld of mocap body 'target' to body 'xarm_gripper_base_link'",
        "- body 'cube' left out: not part of the arm (joints 'cube_joint')",
        "- kept as static geometry (no contacts unless plant.truth.contacts: true): body 'table', 'target' (mocap, not driven)",
        "- removed with them: actuator 'gripper', tendon 'split', equality #2 (unnamed), sensor 'cube_pos'",
    ):
        assert line in text
    a, b = _run(robot), _run(scene)
    np.testing.assert_allclose(b.q, a.q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.u, a.u, rtol=0, atol=1e-9)
    plant = Plant(scene)
    m = plant.model
    assert m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    geoms = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) for g in range(m.ngeom)}
    assert {"floor", "table_top", "table_leg"} <= geoms and "cube" not in geoms

    from test_recording import read

    from gpnft.recording import write_recording

    path = write_recording(tmp_path / "s.rrd", [b], m, "")
    _, static, *_ = read(path)
    assert {"/world/nfttsm/bodies/table/table_top", "/world/nfttsm/bodies/table/table_leg"} <= static


def test_scene_contacts_on_keep_the_static_geometry_colliding():
    sc = load_scenario(XARM_YAML, ["simulation.duration=0.1", f"plant.model={SCENE}", "plant.truth.contacts=true"])
    assert not Plant(sc).model.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT


def test_free_joint_base_refused_by_default_and_fixed_on_request():
    with pytest.raises(GpnftError) as exc:
        load_scenario(XARM_YAML, [f"plant.model={FLOATING}"])
    assert str(exc.value) == (
        f"{FLOATING}: joint 'floating_base': free joints (a floating base or a loose body) are not supported; "
        "plant.base: fixed welds a free root body to the world at its keyframe pose"
    )
    short = ["simulation.duration=0.3"]
    fixed = load_scenario(XARM_YAML, [*short, f"plant.model={FLOATING}", "plant.base=fixed"])
    assert (
        "- plant.base: fixed: free joint 'floating_base' of body 'link_base' welded to the world at pos [0.3, -0.2, 0.5], "
        "quat [0.9239, 0, 0, 0.3827]"
    ) in describe(fixed)
    plant = Plant(fixed)
    base = plant.model.body("link_base")
    np.testing.assert_allclose(base.pos, [0.3, -0.2, 0.5], atol=1e-12)
    np.testing.assert_allclose(base.quat, [np.cos(np.pi / 8), 0, 0, np.sin(np.pi / 8)], atol=1e-9)
    # turned about the vertical and moved: the joint-space dynamics (and so the run) are the fixed arm's
    a, b = _run(load_scenario(XARM_YAML, short)), _run(fixed)
    np.testing.assert_allclose(b.q, a.q, rtol=0, atol=1e-9)


def test_plant_base_takes_fixed_or_refuse():
    with pytest.raises(GpnftError, match=r"field 'plant.base'"):
        load_scenario(XARM_YAML, ["plant.base=welded"])


@pytest.mark.slow
@pytest.mark.parametrize(
    "config,extra,axes",
    [
        (XARM_YAML, [], XARM_JOINTS),
        (UR5E_YAML, [], UR5E_JOINTS),
        (XARM_YAML, ["--set", f"plant.model={SCENE}"], XARM_JOINTS),
        (XARM_YAML, ["--set", f"plant.model={FLOATING}", "--set", "plant.base=fixed"], XARM_JOINTS),
    ],
    ids=["xarm7_four_bar", "ur5e_2f85", "xarm7_scene", "xarm7_floating_base_fixed"],
)
def test_collect_train_compare(tmp_path, config, extra, axes):
    data, model, out = tmp_path / "data.npz", tmp_path / "model.npz", tmp_path / "cmp"
    short = ["--set", "simulation.duration=1.0", *extra]
    res = runner.invoke(app, ["collect", str(config), "-o", str(data), "-n", "100", "--rounds", "1", *short, "-q"])
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["train", str(data), "-o", str(model), "--max-points", "100", "--isotropic"])
    assert res.exit_code == 0, res.output
    args = ["compare", str(config), "-o", str(out), "-m", str(model), "--duration", "0.5", "-q", *extra]
    res = runner.invoke(app, [*args, "--controllers", "gp-nfttsm,nfttsm"])
    assert res.exit_code == 0, res.output
    for c in ("gp-nfttsm", "nfttsm"):
        m = json.loads((out / c / "metrics.json").read_text())
        assert m["status"] == "ok" and list(m["axes"]) == axes


MIXED = """<mujoco>
  <worldbody>
    <body name="l1"><joint name="c1" axis="0 1 0"/><geom size="0.05"/><site name="s1" pos="0 0 0.1"/>
      <body name="f" pos="0.1 0 0"><joint name="h" axis="1 0 0"/><geom size="0.02"/><site name="s2"/></body>
    </body>
    <body name="box" pos="1 0 0"><freejoint name="box_free"/><geom name="box" size="0.1"/></body>
  </worldbody>
  <contact><exclude body1="box" body2="l1"/><pair geom1="box" geom2="box_other"/></contact>
  <tendon><spatial name="rope"><site site="s1"/><site site="s2"/></spatial></tendon>
  <equality>
    <weld name="glue" body1="box" body2="l1"/>
    <connect name="off" body1="l1" anchor="0 0 0" active="false"/>
  </equality>
  <actuator><motor name="m1" joint="c1"/></actuator>
  <keyframe><key name="home" qpos="0.1 0.2 1 0 0 1 0 0 0"/></keyframe>
</mujoco>"""


def test_spatial_tendon_weld_to_a_loose_body_inactive_constraint_each_one_line():
    xml = MIXED.replace("</worldbody>", '<body name="other" pos="2 0 0"><geom name="box_other" size="0.1"/></body></worldbody>')
    spec = mujoco.MjSpec.from_string(xml)
    full = spec.compile()
    held = hold_joints(spec, full, "mixed.xml", select_joints(full, "mixed.xml", None), full.key_qpos[0])
    reduced = spec.compile()
    assert (reduced.nq, reduced.neq, reduced.ntendon, reduced.nexclude, reduced.npair) == (1, 0, 0, 0, 0)
    assert reduced.key_qpos.tolist() == [[0.1]]
    assert held.lines() == [
        "held joints (rigid at q0): 'h' at 0.2",
        "tendon 'rope' removed: its path is rigid once the joints are held",
        "equality 'glue' removed: a weld to body 'box', left out",
        "equality 'off' removed: inactive in the file (gpnft never activates it)",
        "body 'box' left out: not part of the arm (joints 'box_free')",
        "kept as static geometry (no contacts unless plant.truth.contacts: true): body 'other'",
    ]
