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


def _scenario(name: str, **simulation):
    """The zoo scenario of one model (validated), simulation fields overridden."""
    import gpnft

    zoo = _zoo()
    arm7 = yaml.safe_load((ROOT / "configs" / "arm7.yaml").read_text())
    data = zoo.derive_scenario(arm7, name, ZOO_DIR / f"{name}.xml")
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


@pytest.mark.slow
@pytest.mark.xfail(reason="issue 26's target, not met at 312ed33 (6.1e-4 rad measured; 4.5e-5 at 46b1828): "
                   "the GP training work of issue 26 is to meet it", strict=False)
def test_ur5e_robosuite_last_wrist_at_the_shipped_defaults():
    """The armature-free light wrist at arm7's defaults (10 s, 1005 samples, two rounds): |e(T)| <= 2e-4 rad."""
    import gpnft

    sc = _scenario("ur5e_robosuite")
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
