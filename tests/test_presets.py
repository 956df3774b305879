"""The named controllers of earlier releases, now law × estimator pairs of the registry, give the
same numbers bit for bit as the code before the split.

The reference arrays (q, q', u, s, μ, var over 0.4 s, arm and arm_encoder, the GP preset exact,
sparse and online) are the outputs of the checkout before the law × estimator split (46b1828), with the
GP models stored beside them (``benchmarks/preset_reference.py write``, then ``rerun`` to remake the
arrays in another environment). They are compared bit for bit in the environment
``preset_reference.env.json`` records (constraints.txt's versions on the machine that reran them), in
any other one within the tolerances below (tests/_golden.py), which the test run's warnings say.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

import gpnft
from gpnft.controllers import registry
from gpnft.kernels import jit
from tests._golden import array_differences, exact_here

ROOT = Path(__file__).resolve().parent.parent
REF = ROOT / "tests" / "assets" / "preset_reference.npz"
# Outside the reference's environment: max |new - ref| <= RTOL x max |ref| per array. Measured on
# 19 Dec 2026 (docs/testing.md, "Golden files"): mujoco 4.2.0 against the reference's 4.0.1 (every other
# library the same, same machine) moves the model-free runs by at most 4.3e-14 of their array's scale
# (arm_encoder/tde-nfttsm/qd) and the GP runs not at all; another machine (the arrays of 15 Dec 2026,
# same versions, written on a machine this one does not reproduce bit for bit) moved the model-free runs
# by at most 1.2e-13 and the GP runs by at most 1.2e-8 (arm/gp-nfttsm/sparse/var: the GP's solve
# amplifies last-bit differences); scipy's BLAS on 2 threads instead of 1 moved the sparse GP runs by
# 9.1e-11 (the runs limit BLAS to one thread, as gpnft's commands do). The tolerances leave a margin of
# ~100x over the worst of those; a change of the code moves these arrays by far more (a gain, a sign or a
# step: 1e-4 of their scale or more).
RTOL = {"arm/gp-nfttsm/": 1e-6, "arm_encoder/gp-nfttsm/": 1e-6, "": 1e-11}


def config_with(entry: str) -> str:
    return f"extends: {ROOT / 'configs' / 'arm.yaml'}\ncontrollers:\n  combinations:\n    {entry}\n"


def _script():
    spec = importlib.util.spec_from_file_location("preset_reference", ROOT / "benchmarks" / "preset_reference.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_every_preset_reproduces_the_pre_split_outputs_exactly():
    ref = np.load(REF)
    with jit.disabled():  # the NumPy path (the compiled law equals it given the same pow: test_kernels.py)
        new = _script().runs(REF)
    assert sorted(new) == sorted(ref.files)
    # the online GP is a different algorithm since issue 18 (features shared by the outputs): its runs
    # are checked against batch Bayesian regression in test_gp_online.py, not against these arrays
    same = [k for k in ref.files if "/online/" not in k]
    exact = exact_here(REF, "preset_reference.npz")  # bit for bit in the reference's environment only
    differ = array_differences(ref, new, same, exact, RTOL)
    assert not differ, ("bit for bit" if exact else f"within {RTOL}", differ)


def test_the_presets_are_the_documented_pairs():
    pairs = {n: (s.law, s.estimator) for n, s in registry.CONTROLLERS.items()}
    assert pairs["gp-nfttsm"] == ("nfttsm", "gp") and pairs["eso-ntsm"] == ("ntsm41", "eso")
    assert pairs["gp-eso-ntsm"] == ("ntsm41", "gp+eso") and pairs["gp-eso-nfttsm"] == ("nfttsm", "gp+eso")
    assert tuple(registry.CONTROLLERS)[:7] == ("gp-nfttsm", "nfttsm", "eso-ntsm", "anftsm", "pid", "oracle-nfttsm", "tde-nfttsm")


def test_a_config_combination_is_the_same_controller_as_its_preset(tmp_path):
    """`controllers.combinations` entry (law nfttsm, estimator tde) = the preset tde-nfttsm, bit for bit."""
    cfg = tmp_path / "c.yaml"
    cfg.write_text(config_with("my-tde: {law: nfttsm, estimator: tde}"))
    sc = gpnft.load_scenario(cfg, ["simulation.duration=0.3"])
    a, b = gpnft.simulate(sc, "my-tde"), gpnft.simulate(sc, "tde-nfttsm")
    np.testing.assert_array_equal(a.u, b.u)
    assert a.controller == "my-tde" and "my-tde" in registry.names(sc)


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ("{law: ntsm42, estimator: eso}", "combinations.x: unknown law 'ntsm42' \\(allowed: nfttsm, ntsm41, anftsm, pid\\)"),
        ("{law: pid, estimator: gp}", "controllers.combinations.x: law 'pid' takes the estimators none, not 'gp'"),
        ("{law: nfttsm}", "field 'controllers.combinations.x.estimator': missing"),
    ],
)
def test_a_bad_combination_is_a_one_line_error(tmp_path, entry, message):
    cfg = tmp_path / "c.yaml"
    cfg.write_text(config_with(f"x: {entry}"))
    with pytest.raises(gpnft.GpnftError, match=message):
        sc = gpnft.load_scenario(cfg)
        gpnft.make_controller("x", sc)


def test_a_combination_may_not_take_a_preset_name(tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text(config_with("pid: {law: nfttsm, estimator: tde}"))
    with pytest.raises(gpnft.GpnftError, match="controllers.combinations.pid: 'pid' is a built-in controller"):
        gpnft.make_controller("pid", gpnft.load_scenario(cfg))


def test_gp_combinations_need_a_model_and_eso_ones_their_section(arm):
    with pytest.raises(gpnft.GpnftError, match="controller 'gp-eso-ntsm' needs a trained model"):
        gpnft.make_controller("gp-eso-ntsm", arm)
    sc = gpnft.load_scenario("arm7")
    assert registry.missing_section(registry.lookup("eso-nfttsm"), sc) is None
    with pytest.raises(gpnft.GpnftError, match="controllers.anftsm is not configured"):
        gpnft.make_controller("anftsm", sc)


def test_the_docs_table_is_the_registry():
    """docs/controllers.md shows registry.markdown_table() verbatim (regenerate it when a controller is added)."""
    assert registry.markdown_table() in (ROOT / "docs" / "controllers.md").read_text(encoding="utf-8")
