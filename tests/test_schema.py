"""`gpnft schema`: generated from the config dataclasses, it accepts what the loader accepts and
rejects a misspelt field, checked with a JSON Schema validator."""

import copy
import dataclasses
import json
import typing

import jsonschema
import pytest
import yaml
from typer.testing import CliRunner

from gpnft import config
from gpnft.cli import app
from gpnft.config import read_raw as _read_raw
from gpnft.config.convert import INTERNAL_FIELDS
from gpnft.config.schema import LOADER_FILLED, PARTIAL, scenario_schema
from gpnft.errors import ConfigError
from gpnft.plants.scenario import load_scenario, scenario_from_dict
from tests.conftest import ROOT

CONFIGS = sorted(ROOT.joinpath("configs").glob("*.yaml"))


@pytest.fixture(scope="module")
def validator():
    schema = scenario_schema()
    cls = jsonschema.validators.validator_for(schema)
    cls.check_schema(schema)
    return cls(schema)


def _resolved(path) -> dict:
    data, _ = _read_raw(path)
    data.pop("extends", None)
    return data


def _errors(validator, data) -> list[str]:
    return [e.message for e in validator.iter_errors(data)]


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: p.stem)
def test_every_shipped_scenario_validates(validator, path):
    assert _errors(validator, _resolved(path)) == []  # the full scenario, extends resolved
    assert _errors(validator, yaml.safe_load(path.read_text())) == []  # the file as written


@pytest.mark.parametrize(
    "where, typo",
    [((), "descripton"), (("gp",), "restart"), (("controllers", "nfttsm"), "Kc"), (("simulation",), "durration")],
)
def test_a_misspelt_field_is_rejected_by_schema_and_loader(validator, tmp_path, where, typo):
    data = _resolved(ROOT / "configs" / "arm.yaml")
    node = data
    for key in where:
        node = node[key]
    node[typo] = 1.0
    assert _errors(validator, data) == [f"Additional properties are not allowed ('{typo}' was unexpected)"]
    with pytest.raises(ConfigError, match=f"field '{'.'.join((*where, typo))}': unknown field"):
        scenario_from_dict(data, "x.yaml")
    child = node = {"extends": "arm", "name": "child"}  # a file that extends is checked too
    for key in where:
        node = node.setdefault(key, {})
    node[typo] = 1.0
    assert f"'{typo}' was unexpected" in " ".join(_errors(validator, child))
    (tmp_path / "child.yaml").write_text(yaml.safe_dump(child))
    with pytest.raises(ConfigError, match="unknown field"):
        load_scenario(tmp_path / "child.yaml")


@pytest.mark.parametrize(
    "field, value, ok",
    [
        (("controllers", "nfttsm", "K_c"), 5.0, True),  # one value for every axis
        (("controllers", "nfttsm", "K_c"), [5.0, 4.0], True),
        (("controllers", "nfttsm", "K_c"), -1.0, False),  # the loader's >= 0
        (("simulation", "dt"), "1e-3", True),  # YAML 1.1 reads 1e-3 as text; the loader takes it
        (("simulation", "dt"), 0.0, False),  # > 0
        (("simulation", "dt"), "fast", False),
        (("disturbance",), ["0", 0], True),  # a formula may be a bare number
        (("disturbance",), [{"f": 1}, "0"], False),
        (("collect", "strategy"), "grid", False),
        (("gp", "ard"), "yes", False),
        (("plant", "actuator_limit"), None, True),
    ],
)
def test_schema_and_loader_agree(validator, field, value, ok):
    data = copy.deepcopy(_resolved(ROOT / "configs" / "arm.yaml"))
    node = data
    for key in field[:-1]:
        node = node[key]
    node[field[-1]] = value
    assert (_errors(validator, data) == []) is ok
    if ok:
        scenario_from_dict(data, "x.yaml")
    else:
        with pytest.raises(ConfigError):
            scenario_from_dict(data, "x.yaml")


def _sections(cls, seen=None) -> dict:
    """Every config dataclass reachable from cls, by name."""
    seen = {} if seen is None else seen
    seen[cls.__name__] = cls
    for tp in typing.get_type_hints(cls).values():
        for arg in (tp, *typing.get_args(tp)):
            if dataclasses.is_dataclass(arg) and arg.__name__ not in seen:
                _sections(arg, seen)
    return seen


def test_every_section_and_field_is_in_the_schema():
    defs = scenario_schema()["definitions"]
    for name, cls in _sections(config.Scenario).items():
        fields = [f for f in dataclasses.fields(cls) if f.name not in INTERNAL_FIELDS]
        filled = LOADER_FILLED.get(name, ())
        required = [
            f.name
            for f in fields
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING and f.name not in filled
        ]
        assert list(defs[name]["properties"]) == [f.name for f in fields], name
        assert defs[name].get("required", []) == required, name
        assert defs[name]["additionalProperties"] is False
        assert "required" not in defs[PARTIAL.format(name)]


def test_cli_writes_the_schema(tmp_path):
    from gpnft.controllers.registry import annotate_schema
    from gpnft.gp import methods

    out = tmp_path / "gpnft.config.schema.json"
    r = CliRunner().invoke(app, ["schema", "-o", str(out)])
    assert r.exit_code == 0 and r.output == f"wrote {out}\n"
    expected = methods.annotate_schema(annotate_schema(scenario_schema()))
    assert json.loads(out.read_text()) == expected
    r = CliRunner().invoke(app, ["schema"])
    assert json.loads(r.output) == expected
    combo = json.loads(r.output)["definitions"]["CombinationConfig"]["properties"]
    assert combo["law"]["enum"] == ["nfttsm", "ntsm41", "anftsm", "pid"] and "gp+eso" in combo["estimator"]["enum"]
