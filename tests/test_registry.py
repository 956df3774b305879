"""The controller registry's tables: the docs table, the schema's names, the refusals, one line each."""

from pathlib import Path

import pytest

from gpnft.config.schema import scenario_schema
from gpnft.controllers import registry
from gpnft.controllers.oracle import OneStepLateTruth, TimeDelayEstimate
from gpnft.controllers.registry import (
    CONTROLLERS,
    ESTIMATORS,
    LAWS,
    ControllerSpec,
    annotate_schema,
    help_text,
    knobs,
    lookup,
    markdown_table,
    needs_model,
    register,
    unregister,
)
from gpnft.errors import GpnftError

DOCS = Path(__file__).resolve().parents[1] / "docs" / "controllers.md"


def test_the_docs_controller_table_is_the_registry_table():
    table = markdown_table()
    assert table in DOCS.read_text()
    lines = table.splitlines()
    assert lines[0] == "| controller | law | estimator | knobs of `gpnft front` | needs a GP | what |"
    assert len(lines) == 2 + len(CONTROLLERS)
    assert lines[2:7] == [
        "| `gp-nfttsm` | nfttsm (25) | gp | `alpha+beta` | yes | law (25) with the GP's mean and variance "
        "(the paper's GP-NFTTSM) |",
        "| `nfttsm` | nfttsm (25) | none | `alpha+beta` | no | law (25) without compensation (the paper's u_wGPR) |",
        "| `eso-ntsm` | ntsm41 (41) | eso | `K`, `sigma` | no | baseline (41): NTSM with its extended state observer |",
        "| `anftsm` | anftsm (42) | none | `k` | no | baseline (42): adaptive NFTSM |",
        "| `pid` | pid | none | `gain` | no | PID |",
    ]


def test_a_controller_with_its_own_factory_is_one_row_and_goes_again():
    spec = ControllerSpec("mine", "my own", factory=lambda sc, gp: None, needs_gp=True)
    assert register(spec) is spec
    try:
        assert markdown_table().splitlines()[-1] == "| `mine` | own | none | - | yes | my own |"
        assert needs_model("mine") is True and knobs(spec) == {}
        assert help_text() == ", ".join([*CONTROLLERS]) + " (or a controllers.combinations entry of the config)"
    finally:
        unregister("mine")
    assert "mine" not in CONTROLLERS
    unregister("mine")  # an unknown name: nothing to do, no error
    assert needs_model("gp-nfttsm") is True and needs_model("eso-ntsm") is False


def test_help_text_lists_every_controller():
    assert help_text() == (
        "gp-nfttsm, nfttsm, eso-ntsm, anftsm, pid, oracle-nfttsm, tde-nfttsm, gp-eso-ntsm, gp-eso-nfttsm, gp-ntsm, "
        "eso-nfttsm (or a controllers.combinations entry of the config)"
    )


def test_the_schema_lists_the_laws_and_estimators_a_combination_takes():
    schema = annotate_schema(scenario_schema())
    defs = schema["definitions"]
    combos = [k for k in defs if k.split(".")[0] == "CombinationConfig"]
    collects = [k for k in defs if k.split(".")[0] == "CollectConfig"]
    assert len(combos) == 2 and len(collects) == 2  # the full and the partial form
    for k in combos:
        props = defs[k]["properties"]
        assert props["law"] == {"title": "law", "enum": ["nfttsm", "ntsm41", "anftsm", "pid"]}
        assert props["estimator"] == {"title": "estimator", "enum": list(ESTIMATORS)}
    assert list(ESTIMATORS) == ["none", "gp", "eso", "gp+eso", "tde", "oracle"]  # registration order (controllers/__init__.py)
    for k in collects:
        assert defs[k]["properties"]["controller"]["description"] == "a controller: " + help_text()
        assert defs[k]["properties"]["controller"]["default"] == "nfttsm"  # the rest of the property kept


def test_a_pair_the_law_does_not_take_is_refused_naming_both():
    with pytest.raises(GpnftError) as exc:
        register(ControllerSpec("bad", "d", "nolaw", "none"))
    assert str(exc.value) == "controller 'bad': unknown law 'nolaw' (allowed: nfttsm, ntsm41, anftsm, pid)"
    with pytest.raises(GpnftError) as exc:
        register(ControllerSpec("bad", "d", "pid", "gp"))
    assert str(exc.value) == "controller 'bad': law 'pid' takes the estimators none, not 'gp'"
    assert "bad" not in CONTROLLERS
    with pytest.raises(GpnftError) as exc:
        lookup("nope")
    assert str(exc.value).startswith("unknown controller 'nope' (allowed: gp-nfttsm, nfttsm, eso-ntsm, ")


def test_laws_built_through_the_registry_are_their_classes():
    from gpnft.controllers.anftsm import ANFTSM
    from gpnft.controllers.pid import PID

    pid_cfg, anftsm_cfg = object(), object()
    assert isinstance(LAWS["pid"].factory(pid_cfg, None, "pid"), PID)
    assert LAWS["pid"].factory(pid_cfg, None, "pid").cfg is pid_cfg
    assert LAWS["anftsm"].factory(anftsm_cfg, None, "anftsm").cfg is anftsm_cfg
    assert isinstance(LAWS["anftsm"].factory(anftsm_cfg, None, "anftsm"), ANFTSM)


def test_time_delay_estimators_are_named_for_their_signals():
    tde, oracle = ESTIMATORS["tde"].factory(None, None), ESTIMATORS["oracle"].factory(None, None)
    assert (tde.name, tde.truth) == ("tde", False)
    assert (oracle.name, oracle.truth) == ("oracle", True)
    assert (OneStepLateTruth().name, OneStepLateTruth().truth) == ("oracle", True)
    assert TimeDelayEstimate().name == "tde"
    assert registry.ESTIMATORS["none"].factory(None, None) is None


def test_a_law_registered_by_register_law_is_looked_up_and_its_estimators_listed():
    """register_law files the law under its name; a pair outside the estimators it takes is refused
    with all of them listed, comma-separated."""
    pid = LAWS["pid"]
    law = registry.Law("two-takes", "(t)", pid.section, pid.factory, {}, ("none", "eso"), "a law taking two estimators")
    try:
        assert registry.register_law(law) is law and LAWS["two-takes"] is law
        with pytest.raises(GpnftError) as exc:
            register(ControllerSpec("bad", "d", "two-takes", "gp"))
        assert str(exc.value) == "controller 'bad': law 'two-takes' takes the estimators none, eso, not 'gp'"
    finally:
        del LAWS["two-takes"]
    assert "two-takes" not in LAWS and "bad" not in CONTROLLERS


def test_describe_lists_every_controller_its_sections_and_the_configured_values(tmp_path):
    """``gpnft describe``'s controller table on the arm without its eso_ntsm section and with a combination
    of its own: the header, rows whose sections are configured and rows whose are not, then every configured
    section with the values of the YAML (a section left out is skipped, the one after it still listed)."""
    import yaml

    from gpnft.api import load_scenario
    from gpnft.controllers.registry import describe_controllers

    root = Path(__file__).resolve().parents[1]
    data = yaml.safe_load((root / "configs" / "arm.yaml").read_text())
    del data["controllers"]["eso_ntsm"]
    data["controllers"]["combinations"] = {"mine": {"law": "pid", "estimator": "none"}}
    (tmp_path / "arm.yaml").write_text(yaml.safe_dump(data))
    text = describe_controllers(load_scenario(tmp_path / "arm.yaml"))
    blocks = text.split("\n\n")
    table = blocks[1].splitlines()
    assert blocks[0] == "## Controllers"
    assert table[:2] == ["| controller | law | estimator | reads | needs a GP | in this scenario |", "|---|---|---|---|---|---|"]
    assert len(table) == 2 + len(CONTROLLERS) + 1
    assert table[2] == "| `gp-nfttsm` | nfttsm (25) | gp | controllers.nfttsm | yes | yes |"
    off = "no: controllers.eso_ntsm not configured"
    assert f"| `eso-ntsm` | ntsm41 (41) | eso | controllers.eso_ntsm | no | {off} |" in table
    assert f"| `gp-eso-nfttsm` | nfttsm (25) | gp+eso | controllers.nfttsm, controllers.eso_ntsm | yes | {off} |" in table
    assert table[-1] == "| `mine` | pid | none | controllers.pid | no | yes |"
    assert [b.split("`: ")[0] for b in blocks[2:]] == ["`controllers.nfttsm", "`controllers.pid", "`controllers.anftsm"]
    assert blocks[3] == "`controllers.pid`: kp = [400, 200], ki = [200, 100], kd = [40, 20]"
    assert blocks[4].endswith(", adaptive_exponent = xi2, norms = joint")


def _combos(**combos):
    from types import SimpleNamespace

    entries = {k: SimpleNamespace(law=law, estimator=est, description=d) for k, (law, est, d) in combos.items()}
    return SimpleNamespace(source="s.yaml", controllers=SimpleNamespace(combinations=entries))


def test_a_scenarios_combinations_are_looked_up_checked_and_described():
    sc = _combos(mine=("pid", "none", ""), told=("nfttsm", "eso", "said so"))
    assert lookup("mine", sc) == ControllerSpec("mine", "law pid with estimator none", "pid", "none")
    assert lookup("told", sc) == ControllerSpec("told", "said so", "nfttsm", "eso")
    with pytest.raises(GpnftError) as exc:
        lookup("theirs", sc)
    said = str(exc.value)
    assert said.endswith(", mine, told)") and said.startswith("unknown controller 'theirs' (allowed: gp-nfttsm,")
    with pytest.raises(GpnftError) as exc:
        lookup("x", _combos(x=("pid", "gp", "")))
    assert str(exc.value) == "s.yaml: controllers.combinations.x: law 'pid' takes the estimators none, not 'gp'"
    with pytest.raises(GpnftError) as exc:
        lookup("mine", _combos(mine=("pid", "none", ""), pid=("pid", "none", "")))
    assert str(exc.value) == "s.yaml: controllers.combinations.pid: 'pid' is a built-in controller; choose another name"


def test_build_names_the_controller_and_refuses_what_it_cannot_build(tmp_path):
    """A combination's law gets the combination's name; a controller needing a GP asks for make_gp, which
    receives the scenario, the model and the name; a controller whose section is absent is refused."""
    import yaml

    from gpnft.api import load_scenario

    sc = load_scenario(Path(__file__).resolve().parents[1] / "configs" / "arm.yaml",
                       ["controllers.combinations={mine: {law: nfttsm, estimator: none}}"])  # fmt: skip
    assert registry.build("mine", sc).name == "mine"
    with pytest.raises(GpnftError) as exc:
        registry.build("gp-nfttsm", sc)
    assert str(exc.value) == "controller 'gp-nfttsm' needs a GP: build it with gpnft.sim.runner.make_controller"
    seen = []
    registry.build("oracle-nfttsm", sc, "M.npz", lambda *a: seen.append(a))  # needs no GP: make_gp is not called
    with pytest.raises(AttributeError):  # the estimator then reads the (absent) GP
        registry.build("gp-nfttsm", sc, "M.npz", lambda *a: seen.append(a))
    assert seen == [(sc, "M.npz", "gp-nfttsm")]
    data = yaml.safe_load((Path(__file__).resolve().parents[1] / "configs" / "arm.yaml").read_text())
    del data["controllers"]["anftsm"]
    (tmp_path / "arm.yaml").write_text(yaml.safe_dump(data))
    bare = load_scenario(tmp_path / "arm.yaml")
    with pytest.raises(GpnftError) as exc:
        registry.build("anftsm", bare)
    assert str(exc.value) == f"{bare.source}: controllers.anftsm is not configured (controller 'anftsm' needs it)"


@pytest.mark.parametrize(
    "sets, field, rule",
    [
        (["controllers.anftsm.xi1=1.0"], "xi1", "must satisfy 1 < xi1 < 2"),
        (["controllers.anftsm.xi1=2.0"], "xi1", "must satisfy 1 < xi1 < 2"),
        (["controllers.anftsm.xi1=1.5", "controllers.anftsm.xi2=1.5"], "xi2", "must satisfy xi2 > xi1"),
        (["controllers.anftsm.xi1=1.999", "controllers.anftsm.xi2=2.5"], None, None),
        (["controllers.anftsm.xi1=1.001", "controllers.anftsm.xi2=1.0011"], None, None),
    ],
)
def test_the_fast_terminal_surface_needs_1_lt_xi1_lt_2_lt_xi2_open_at_both_ends(sets, field, rule):
    """Law (42)'s surface exponents: xi1 in the open interval (1, 2), xi2 strictly above xi1."""
    _check_rule(sets, "anftsm", field, rule, "fast terminal surface")


@pytest.mark.parametrize(
    "sets, field, rule",
    [
        (["alpha=0.0"], "alpha", "must be > 0"),
        (["beta=0.0"], "beta", "must be > 0"),
        (["r=1.0"], "r", "must be > 1"),
        (["rho2=1.0"], "rho2", "must be > 1"),
        (["r=2.0", "e=0.5"], "e", "must satisfy e*r > 1"),  # e r = 1 exactly
        (["r=2.0", "e=1.0", "p=0.5"], "p", "must satisfy 1/rho2 < p*r < 1"),  # p r = 1
        (["r=2.0", "e=1.0", "rho2=2.0", "p=0.25"], "p", "must satisfy 1/rho2 < p*r < 1"),  # p r = 1/rho2
        (["rho4=1.0"], "rho4", "must be > 1"),
        (["rho1=0.0"], "rho1", "must satisfy 0 < rho1 and rho4*rho1 < 1"),
        (["rho4=2.0", "rho1=0.5"], "rho1", "must satisfy 0 < rho1 and rho4*rho1 < 1"),  # rho4 rho1 = 1
        (["rho4=2.0", "rho3=0.5"], "rho3", "must satisfy 1 < rho3*rho4 < rho4"),  # rho3 rho4 = 1
        (["rho3=1.0"], "rho3", "must satisfy 1 < rho3*rho4 < rho4"),  # rho3 rho4 = rho4
        (["rho5=0.0"], "rho5", "must be > 0"),
        (["rho6=0.0"], "rho6", "must be > 0"),
        (["theta=0.0"], "theta", "must be in (0, 1)"),
        (["theta=1.0"], "theta", "must be in (0, 1)"),
        (["psi=0.0"], "psi", "must be in (0, 1)"),
        (["psi=1.0"], "psi", "must be in (0, 1)"),
        (["r=2.0", "e=0.5000001", "p=0.4999999", "rho2=2.0000001", "rho4=2.0", "rho1=0.4999999", "rho3=0.5000001",
          "theta=0.9999999", "psi=1e-7", "alpha=1e-9", "beta=1e-9", "rho5=1e-9", "rho6=1e-9"], None, None),  # fmt: skip
    ],
)
def test_law_25s_exponent_and_gain_rules_hold_at_their_strict_bounds(sets, field, rule):
    """Each condition of the surface and law (25) refuses its bound itself (every inequality is strict)
    with its one line; values just inside every bound at once are accepted."""
    _check_rule([f"controllers.nfttsm.{s}" for s in sets], "nfttsm", field, rule, "docs/theory.md#law-25")


def _check_rule(sets: list[str], section: str, field: str | None, rule: str | None, where: str) -> None:
    """The arm with ``sets`` loads (field None) or is refused with the rule's one line."""
    from gpnft.api import load_scenario

    path = Path(__file__).resolve().parents[1] / "configs" / "arm.yaml"
    if field is None:
        load_scenario(path, sets)
        return
    with pytest.raises(GpnftError) as exc:
        load_scenario(path, sets)
    assert str(exc.value) == f"{path}: field 'controllers.{section}.{field}': {rule} ({where})"
