"""The zoo of published arm models (benchmarks/zoo/) and a fast subset of its benchmark (benchmarks/zoo.py).

Every zoo file loads through the scenario the benchmark derives from configs/arm7.yaml (describe), names its
source in its header and carries no mesh; the zoo covers the cases issue 26 asks for. Three models run
collect -> train -> run on a short horizon (3 s, 300 samples, one round: about 16 s on one core) against
targets measured first: at 3 s the largest |e(T)| of GP-NFTTSM was 1.1e-4 rad (ur5e_robosuite's last
wrist) and its IAE at most 0.70 of u_wGPR's (kuka_iiwa_14 joint1), so the asserted floor of issue 26
(|e(T)| <= 1e-3 rad, GP IAE < u_wGPR IAE on every joint) holds with a margin of 9x and 30 %.
"""

import importlib.util
import re
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
ZOO_DIR = ROOT / "benchmarks" / "zoo"
FAST = ("ur5e_robosuite", "trossen_vx300s", "kuka_iiwa_14")


def _zoo():
    """benchmarks/zoo.py as a module."""
    if "gpnft_zoo_bench" not in sys.modules:
        spec = importlib.util.spec_from_file_location("gpnft_zoo_bench", ROOT / "benchmarks" / "zoo.py")
        mod = importlib.util.module_from_spec(spec)
        sys.modules["gpnft_zoo_bench"] = mod
        spec.loader.exec_module(mod)
    return sys.modules["gpnft_zoo_bench"]


def _scenario(name: str, breakaway: bool = False, **simulation):
    """The zoo scenario of one model (validated), simulation fields overridden; ``breakaway``: law (25)'s
    gains raised where the stiction check asks (benchmarks/zoo.py --breakaway-gains)."""
    import gpnft

    zoo = _zoo()
    arm7 = yaml.safe_load((ROOT / "configs" / "arm7.yaml").read_text())
    data = zoo.derive_scenario(arm7, name, ZOO_DIR / f"{name}.xml")
    if breakaway:
        data = zoo.breakaway_gains(data)
    data["simulation"].update(simulation)
    return gpnft.scenario_from_dict(data, f"zoo:{name}")


def test_the_zoo_has_at_least_eight_models():
    assert len(_zoo().zoo_models()) >= 8


@pytest.mark.parametrize("name", sorted(p.stem for p in ZOO_DIR.glob("*.xml")))
def test_each_zoo_file_names_its_source_carries_no_mesh_and_loads(name):
    from gpnft.plants.describe import describe

    text = (ZOO_DIR / f"{name}.xml").read_text()
    header = text[: text.index("<mujoco")]
    assert header.lstrip().startswith("<!--") and "-->" in header
    assert re.search(r"Source: [\w.-]+/[\w.-]+, [\w./-]+\.xml", header), "header must name repository and path"
    assert "Stripped:" in header and "Kept as published:" in header
    assert "<mesh" not in text and 'type="mesh"' not in text
    sc = _scenario(name)
    out = describe(sc)
    assert f"{len(sc.axes)} controlled DoF" in out


def _models():
    return {p.stem: mujoco.MjModel.from_xml_path(str(p)) for p in ZOO_DIR.glob("*.xml")}


def test_the_zoo_covers_the_cases_of_issue_26():
    zoo = _zoo()
    models = _models()
    bias = {n: {int(b) for b in m.actuator_biastype} for n, m in models.items()}
    affine = int(mujoco.mjtBias.mjBIAS_AFFINE)
    dofs = {len(zoo.arm_joints(ZOO_DIR / f"{n}.xml").names) for n in models}
    assert {6, 7} <= dofs
    # position servos (<position>) and general-affine servos (<general biastype="affine">), and plain motors
    text = {n: (ZOO_DIR / f"{n}.xml").read_text() for n in models}
    assert any("<position " in t for t in text.values())
    assert any('<general' in t and 'biastype="affine"' in t for t in text.values())
    assert any(affine not in b for b in bias.values())
    # a held gripper: joints that no arm actuator drives
    assert any(not zoo.arm_joints(ZOO_DIR / f"{n}.xml").all_driven for n in models)
    # the last wrist: armature-dominated on one model, armature-free with friction loss on another
    ur = models["ur5e_robosuite"]
    assert ur.dof_armature[-1] == 0 and ur.dof_frictionloss[-1] > 0
    assert models["universal_robots_ur5e"].dof_armature[-1] == pytest.approx(0.1)
    # a low-cost hobby arm with small torque limits (<= 10 N m on one joint)
    vx = models["trossen_vx300s"]
    assert min(abs(vx.actuator_forcerange[a, 1]) for a in range(vx.nu) if vx.actuator_forcelimited[a]) <= 10


def test_derived_references_stay_inside_every_joint_range_and_gains_fit_n():
    zoo = _zoo()
    t = np.linspace(0.0, 30.0, 3001)
    for name in zoo.zoo_models():
        arm7 = yaml.safe_load((ROOT / "configs" / "arm7.yaml").read_text())
        sc = zoo.derive_scenario(arm7, name, ZOO_DIR / f"{name}.xml")
        j = zoo.arm_joints(ZOO_DIR / f"{name}.xml")
        n = len(j.names)
        assert len(sc["reference"]) == len(sc["disturbance"]) == n
        assert all(len(sc["controllers"]["pid"][k]) == n for k in ("kp", "ki", "kd"))
        for ref, rng in zip(sc["reference"], j.ranges, strict=True):
            c, a, w = (float(x) for x in re.fullmatch(r"(\S+) \+ (\S+)\*sin\((\S+)\*t\)", ref).groups())
            if rng is not None:
                q = c + a * np.sin(w * t)
                assert rng[0] < q.min() and q.max() < rng[1], (name, ref, rng)
        assert len({r.split("sin(")[1] for r in sc["reference"]}) == n  # distinct frequencies


@pytest.mark.parametrize("name", FAST)
def test_fast_subset_gp_nfttsm_beats_u_wgpr_and_converges(name):
    """Short horizon (3 s), 300 samples in one round: |e(T)| <= 1e-3 rad and GP IAE < u_wGPR IAE per joint."""
    import gpnft

    sc = _scenario(name, duration=3.0)
    data = gpnft.collect(sc, samples=300, rounds=1)
    model = gpnft.train(data)
    plant = gpnft.build_plant(sc)
    gp = gpnft.run(sc, "gp-nfttsm", model=model, plant=plant).metrics
    nf = gpnft.run(sc, "nfttsm", plant=plant).metrics
    assert gp["status"] == nf["status"] == "ok"
    for j in sc.axes:
        e, a, b = gp["axes"][j]["e_ss"], gp["axes"][j]["IAE"], nf["axes"][j]["IAE"]
        assert e <= 1e-3, (name, j, e)
        assert a < b, (name, j, a, b)


def test_the_stiction_check_names_the_light_wrists_that_miss_at_arm7s_gains():
    """At arm7's K_c = 5, K_max = 20 the zoo misses only on joints whose friction loss the nominal lacks needs more
    gain to break away than K_max (measured, docs/gp-speed.md "Issue 26"); the check names exactly those joints and
    --breakaway-gains raises K_c = K_max to 1.5x that there, nothing else."""
    from gpnft.plants.stiction import StictionCheck

    zoo = _zoo()
    expected = {"ur5e_robosuite": {"wrist_3_joint"}, "ufactory_xarm7": {"joint5", "joint6", "joint7"},
                "unitree_z1": {"joint2", "joint4", "joint5", "joint6"}, "kinova_gen3": set(), "franka_emika_panda": set()}
    for name, joints in expected.items():
        sc = _scenario(name)
        plant = gpnft_plant(sc)
        check = StictionCheck.of(list(sc.axes), plant.model, plant.nominal.frictionloss, plant.nominal.model,
                                 sc.simulation.q0, sc.controllers.nfttsm.K_max)
        assert {sc.axes[i] for i in check.outliers()} == joints, name
        raised = _scenario(name, breakaway=True).controllers.nfttsm
        for i, axis in enumerate(sc.axes):
            k = 1.5 * check.breakaway[i] if axis in joints else None
            assert np.broadcast_to(raised.K_c, (len(sc.axes),))[i] == pytest.approx(k if k else 5.0, rel=1e-2)
            assert np.broadcast_to(raised.K_max, (len(sc.axes),))[i] == pytest.approx(k if k else 20.0, rel=1e-2)
    assert zoo.BREAKAWAY_MARGIN == 1.5


def gpnft_plant(sc):
    import gpnft

    return gpnft.build_plant(sc)


@pytest.mark.slow
def test_ur5e_robosuite_last_wrist_with_the_breakaway_gain():
    """The armature-free light wrist (10 s, 1005 samples, two rounds, arm7's GP settings) with K_c = K_max raised on
    that joint to break its 0.01 N m friction loss: |e(T)| <= 2e-4 rad (measured 1.3e-4). At arm7's K_max = 20 it
    ends at 1.6e-3 (stiction; docs/your-own-robot.md "Friction loss"): not asserted, documented."""
    import gpnft

    sc = _scenario("ur5e_robosuite", breakaway=True)
    model = gpnft.train(gpnft.collect(sc))
    gp = gpnft.run(sc, "gp-nfttsm", model=model).metrics
    assert gp["axes"]["wrist_3_joint"]["e_ss"] <= 2e-4


def test_the_floor_per_joint_and_the_tables():
    """|e(T)| <= 1e-3 rad and GP IAE < u_wGPR IAE per joint; 2e-4 rad on ur5e_robosuite's last wrist."""
    zoo = _zoo()
    r = zoo.ModelResult("ur5e_robosuite", joints=["wrist_2_joint", "wrist_3_joint"], e_gp=[9e-4, 3e-4],
                        iae_gp=[0.02, 0.03], iae_nfttsm=[1.0, 1.0], e_offline=[0.1, 0.2], train_s=5.0, p99_us=60.0)
    assert r.passes() == [True, False]
    other = zoo.ModelResult("x", joints=["a", "b"], e_gp=[1e-4, 1e-4], iae_gp=[0.5, 2.0], iae_nfttsm=[1.0, 1.0],
                            e_offline=[0.0, 0.0])
    assert other.passes() == [True, False]
    failed = zoo.ModelResult("y", error="error: diverged at t = 1 s")
    md = zoo.markdown([r, other, failed], "this code")
    assert "| ur5e_robosuite | wrist_3_joint | 0.0003 |" in md and "MISSED" in md and "failed: error: diverged" in md
    assert "floor met on 0 of 3 models" in md
    text = zoo.csv_text([("after", [r]), ("before abc", [r])])
    assert text.splitlines()[0].startswith("code,model,joint,e_T_gp") and len(text.splitlines()) == 5
    side = zoo.side_by_side([r], [r])
    assert "(1.00)" in side


def test_unknown_model_is_one_error_line(capsys):
    with pytest.raises(SystemExit) as exc:
        _zoo().parse(["--models", "ur5e_robosuite,nope"])
    assert exc.value.code == 2
    assert "--models: unknown nope" in capsys.readouterr().err


def test_the_runner_imports_the_tree_it_names_not_the_working_directorys(tmp_path, monkeypatch):
    """--baseline runs another checkout's code: started from a checkout (a gpnft/ folder in the working directory),
    each command must still import the tree it names (python -m puts the working directory first on sys.path)."""
    stub = tmp_path / "tree" / "gpnft"
    stub.mkdir(parents=True)
    (stub / "__init__.py").write_text("")
    (stub / "__main__.py").write_text("import sys, pathlib\npathlib.Path(sys.argv[1]).write_text(__file__)\n")
    monkeypatch.chdir(ROOT)  # holds the real gpnft/
    runner = _zoo().Runner(tmp_path / "tree", tmp_path / "work", [], None, lambda _s: None)
    marker = tmp_path / "ran"
    runner.gpnft(str(marker))
    assert marker.read_text() == str(stub / "__main__.py")
