"""Config validation: exact one-line messages; formulas are parsed, never executed."""

import numpy as np
import pytest
import yaml

from gpnft.config.formula import Formula, FormulaError
from gpnft.errors import ConfigError
from gpnft.plants.scenario import load_scenario


def _write(tmp_path, arm_path, edit):
    data = yaml.safe_load(arm_path.read_text())
    edit(data)
    p = tmp_path / "bad.yaml"
    p.write_text(yaml.safe_dump(data))
    return p


@pytest.mark.parametrize(
    "edit,message",
    [
        (lambda d: d["simulation"].update(dt=-1), "field 'simulation.dt': must be in [1e-6, 1], got -1.0"),
        (
            lambda d: d["simulation"].update(dtt=1),
            "field 'simulation.dtt': unknown field (allowed: dt, duration, q0, qd0, scene_hz, record_hz, controller_budget)",
        ),
        (
            lambda d: d["plant"].update(kind="robot"),
            "field 'plant.kind': got 'robot', allowed: 'two_link_arm', 'cw_chaser', 'mjcf'",
        ),
        (
            lambda d: d["controllers"]["nfttsm"].update(p=0.9),
            "field 'controllers.nfttsm.p': must satisfy 1/rho2 < p*r < 1 (docs/theory.md#law-25)",
        ),
        (
            lambda d: d["controllers"]["nfttsm"].update(K_c=[1.0, 2.0, 3.0]),
            "field 'controllers.nfttsm.K_c': expected 1 or 2 values (one per axis), got 3",
        ),
        (
            lambda d: d.update(disturbance=["__import__('os').system('echo hi')", "0"]),
            "field 'disturbance[0]': function '?' is not allowed (allowed: sin, cos, exp, tanh, sign, abs, sqrt)",
        ),
        (
            lambda d: d.update(reference=["open('x')", "0"]),
            "field 'reference[0]': function 'open' is not allowed (allowed: sin, cos, exp, tanh, sign, abs, sqrt)",
        ),
        (lambda d: d["simulation"].pop("q0"), "field 'simulation.q0': missing (expected a list of numbers)"),
        (lambda d: d["gp"].update(features=["q", "u"]), "field 'gp.features': got ['q', 'u'], allowed: qdd, qd, q, t, phase"),
        (lambda d: d["plant"]["truth"].update(m1=0), "field 'plant.truth.m1': must be in [0.001, 1e6], got 0.0"),
        (
            lambda d: d["plant"].update(base="fixed"),
            "field 'plant.base': applies to plant.kind: mjcf only (an MJCF model's joints and actuators)",
        ),
        (lambda d: d["gp"].update(online_units="si"), "field 'gp.online_units': got 'si', allowed: 'output', 'physical'"),
    ],
)
def test_bad_fields_give_one_line_errors(tmp_path, arm_path, edit, message):
    p = _write(tmp_path, arm_path, edit)
    with pytest.raises(ConfigError) as exc:
        load_scenario(p)
    text = str(exc.value)
    assert text == f"{p}: {message}"  # the whole message, one line


def test_not_yaml_and_python_tags_are_refused(tmp_path):
    p = tmp_path / "x.yaml"
    p.write_text("!!python/object/apply:os.system ['echo pwned']\n")
    with pytest.raises(ConfigError) as exc:
        load_scenario(p)
    assert str(exc.value) == f"{p}: field 'line 1': not valid YAML"


def test_override(arm_path):
    sc = load_scenario(arm_path, ["simulation.duration=2.5", "controllers.nfttsm.K_c=7"])
    assert sc.simulation.duration == 2.5 and sc.controllers.nfttsm.K_c == [7.0, 7.0]


@pytest.mark.parametrize(
    "text",
    [
        "1.25 - 7/5*exp(-0.5*t) + 7/20*exp(-t)",
        "sin(t) + 0.25*sin(pi*t)",
        "tanh(2*t)**3 / (1 + t**2) - sqrt(1 + t)",
        "-cos(2*t)*abs(t - 3)",
    ],
)
def test_formula_derivatives_match_finite_differences(text):
    f = Formula(text)
    t = np.linspace(0.1, 5.0, 37) + 0.013
    h = 1e-5
    np.testing.assert_allclose(f.derivative(t, 1), (f(t + h) - f(t - h)) / (2 * h), rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(
        f.derivative(t, 2), (f.derivative(t + h, 1) - f.derivative(t - h, 1)) / (2 * h), rtol=1e-6, atol=1e-7
    )


def test_formula_values():
    np.testing.assert_allclose(Formula("2*(5 + 3.5*sin(pi*t/100))")(np.array([50.0])), [17.0])
    assert Formula(3)(np.array([1.0, 2.0])).tolist() == [3.0, 3.0]


@pytest.mark.parametrize("text", ["t.__class__", "x + 1", "t**t", "[1, 2]", "lambda: 1", "sin(t, 2)"])
def test_formula_whitelist(text):
    with pytest.raises(FormulaError):
        Formula(text)


def test_extends_merges_and_records_lineage(tmp_path, arm_path):
    child = tmp_path / "child.yaml"
    child.write_text(f"extends: {arm_path}\nname: child\nsimulation:\n  duration: 2.0\n")
    sc = load_scenario(child)
    assert sc.name == "child" and sc.lineage == ["child", "arm"]
    assert sc.simulation.duration == 2.0 and sc.simulation.dt == 0.001  # the rest comes from arm.yaml


def test_circular_extends_is_refused(tmp_path):
    a, b = tmp_path / "a.yaml", tmp_path / "b.yaml"
    a.write_text("extends: b.yaml\nname: a\n")
    b.write_text("extends: a.yaml\nname: b\n")
    with pytest.raises(ConfigError) as exc:
        load_scenario(a)
    assert str(exc.value) == f"{b}: field 'extends': circular: a.yaml extends this file again"


def test_robustness_scenarios_load(arm_path):
    for name in ("arm_square_w2", "arm_square_w4", "arm_square_w6", "arm_load"):
        sc = load_scenario(arm_path.parent / f"{name}.yaml")
        assert "arm" in sc.lineage
    sc = load_scenario(arm_path.parent / "arm_square_w4.yaml")
    t = np.array([1.0, 25.0])
    np.testing.assert_allclose(sc.disturbance_formulas()[0](t), [4.0, -4.0])


def test_phase_needs_periods(arm_path):
    with pytest.raises(ConfigError) as exc:
        load_scenario(arm_path, ["gp.features=[qdd, qd, q, phase]"])
    assert str(exc.value) == f"{arm_path}: field 'gp.phase_periods': the 'phase' input needs at least one period (s)"
    sc = load_scenario(arm_path, ["gp.features=[qdd, qd, q, phase]", "gp.phase_periods=[6.283185307179586, 2.0]"])
    assert sc.gp.phase_periods == [6.283185307179586, 2.0]


def test_a_number_beyond_float_range_in_a_formula_is_a_one_line_error(tmp_path, arm_path):
    """An integer literal of 400 digits overflows float(): a ConfigError naming the field, not a traceback
    (found by the property-based suite in an unconstrained environment)."""
    from gpnft.plants.scenario import load_scenario as load

    with pytest.raises(ConfigError) as exc:
        load(arm_path, [f"reference=['{'9' * 400} * t', '0']"])
    assert str(exc.value).endswith("field 'reference[0]': a number in the formula is too large")


def test_a_nul_character_in_a_formula_is_a_one_line_error(arm_path):
    from gpnft.plants.scenario import load_scenario as load

    with pytest.raises(ConfigError) as exc:
        load(arm_path, ['reference=["t\\0", "0"]'])  # YAML's "\0" is a NUL character
    assert str(exc.value).endswith("field 'reference[0]': a formula cannot contain NUL characters")
