"""Shipped scenarios by name, `extends` onto them, `gpnft scenarios`, `gpnft init`, `--version`."""

import dataclasses
import json
from importlib import metadata

import mujoco
import pytest
import sklearn
import yaml
from rerun.chunk import RrdReader
from typer.testing import CliRunner

import gpnft
from gpnft.cli import app
from gpnft.config import scenarios
from gpnft.errors import ConfigError, GpnftError
from gpnft.plants.scenario import init_scenario, load_scenario
from tests.conftest import ROOT

runner = CliRunner()
CONFIGS = sorted(ROOT.joinpath("configs").glob("*.yaml"))
NAMES = [p.stem for p in CONFIGS]


def _same(a, b) -> bool:
    """Equal scenarios, whatever file they were read from and however `extends` was spelt."""
    return dataclasses.replace(a, source="", extends=None) == dataclasses.replace(b, source="", extends=None)


def test_every_file_in_configs_is_a_shipped_name():
    assert scenarios.names() == NAMES
    for p in CONFIGS:
        assert scenarios.resolve(p.stem).resolve() == p.resolve()


@pytest.mark.parametrize("name", NAMES)
def test_load_by_name_equals_load_by_path(name):
    assert _same(load_scenario(name), load_scenario(ROOT / "configs" / f"{name}.yaml"))


def test_an_existing_file_wins_over_a_name(tmp_path, monkeypatch):
    data = yaml.safe_load((ROOT / "configs" / "arm.yaml").read_text())
    data["name"] = "mine"
    (tmp_path / "arm").write_text(yaml.safe_dump(data))
    monkeypatch.chdir(tmp_path)
    assert load_scenario("arm").name == "mine"
    assert load_scenario("rendezvous").name == "rendezvous"


def test_unknown_name_is_one_line_listing_the_names(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = runner.invoke(app, ["run", "armm", "--no-record"])
    assert r.exit_code == 2
    assert r.output == f"error: armm: no such file, and no shipped scenario of that name (scenarios: {', '.join(NAMES)})\n"
    (tmp_path / "configs").mkdir()  # a folder is not a scenario file
    r = runner.invoke(app, ["compare", "configs", "-o", "out"])
    assert r.exit_code == 2 and r.output.startswith("error: configs: not a file, and no shipped scenario of that name")


def test_user_file_extends_a_shipped_scenario_by_name(tmp_path):
    child = tmp_path / "child.yaml"
    child.write_text("extends: arm\nname: child\nsimulation:\n  duration: 2.0\n")
    sc, arm = load_scenario(child), load_scenario("arm")
    assert sc.simulation.duration == 2.0
    assert sc.lineage == ["child", "arm"]
    assert sc.controllers == arm.controllers and sc.reference == arm.reference and sc.plant == arm.plant


def test_a_file_beside_wins_over_a_shipped_name(tmp_path):
    data = yaml.safe_load((ROOT / "configs" / "arm.yaml").read_text())
    data["name"] = "local_arm"
    data["simulation"]["dt"] = 0.002
    (tmp_path / "arm").write_text(yaml.safe_dump(data))
    (tmp_path / "child.yaml").write_text("extends: arm\nname: child\n")
    sc = load_scenario(tmp_path / "child.yaml")
    assert sc.lineage == ["child", "local_arm"] and sc.simulation.dt == 0.002


def test_extends_of_nothing_is_one_line(tmp_path):
    child = tmp_path / "child.yaml"
    child.write_text("extends: armm\nname: child\n")
    with pytest.raises(ConfigError) as exc:
        load_scenario(child)
    assert str(exc.value) == (
        f"{child}: field 'extends': 'armm': no such file beside this one, and no shipped scenario of that name "
        f"(scenarios: {', '.join(NAMES)})"
    )


def test_scenarios_lists_every_name_with_its_description():
    r = runner.invoke(app, ["scenarios"])
    assert r.exit_code == 0
    lines = r.output.splitlines()
    assert len(lines) == len(NAMES) + 1
    for line, p in zip(lines, CONFIGS, strict=False):
        assert line.split()[0] == p.stem
        assert line.split(None, 1)[1] == load_scenario(p).description


@pytest.mark.parametrize("name", NAMES)
def test_init_writes_a_copy_that_loads_the_same_from_anywhere(tmp_path, name):
    r = runner.invoke(app, ["init", name, str(tmp_path / "a")])
    assert r.exit_code == 0, r.output
    copy = tmp_path / "a" / f"{name}.yaml"
    original = (ROOT / "configs" / f"{name}.yaml").read_text()
    text = copy.read_text()
    comments = [ln for ln in original.splitlines() if ln.lstrip().startswith("#")]
    assert comments == [ln for ln in text.splitlines() if ln.lstrip().startswith("#")]
    assert _same(load_scenario(copy), load_scenario(name))
    moved = tmp_path / "b" / "c" / "mine.yaml"  # the copy has no relative path left to break
    moved.parent.mkdir(parents=True)
    moved.write_text(text)
    assert _same(load_scenario(moved), load_scenario(name))
    if load_scenario(name).extends is not None:
        assert yaml.safe_load(text)["extends"] in NAMES


def test_init_refuses_to_overwrite_without_force(tmp_path):
    dest = tmp_path / "arm.yaml"
    dest.write_text("# my edits\n")
    r = runner.invoke(app, ["init", "arm", str(tmp_path)])
    assert r.exit_code == 2
    assert r.output == f"error: {dest} exists; pass --force to overwrite it\n"
    assert dest.read_text() == "# my edits\n"
    r = runner.invoke(app, ["init", "arm", str(tmp_path), "--force"])
    assert r.exit_code == 0 and dest.read_text() == (ROOT / "configs" / "arm.yaml").read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["arm.yaml"]


def test_init_of_an_unknown_name_writes_nothing(tmp_path):
    with pytest.raises(GpnftError, match=r"^armm: no shipped scenario of that name \(scenarios: arm, "):
        init_scenario("armm", tmp_path)
    r = runner.invoke(app, ["init", "../arm", str(tmp_path)])
    assert r.exit_code == 2 and r.output.startswith("error: ../arm: no shipped scenario of that name")
    assert list(tmp_path.iterdir()) == []


def test_version_names_the_libraries():
    r = runner.invoke(app, ["--version"])
    assert r.exit_code == 0
    assert r.output.startswith(f"gpnft {gpnft.__version__} (mujoco {mujoco.__version__}, ")
    for part in (f"scikit-learn {sklearn.__version__}", f"rerun-sdk {metadata.version('rerun-sdk')}"):
        assert part in r.output


def _scenario_doc(path) -> str:
    store = RrdReader(path).stream().collect()
    for ch in store.stream():
        if ch.entity_path == "/docs/scenario":
            batch = ch.to_record_batch()
            for col in batch.schema.names:
                if col.endswith("TextDocument:text"):
                    return batch.column(col).to_pylist()[0][0]
    raise AssertionError("no /docs/scenario in the recording")


def test_metrics_and_recording_carry_the_versions(tmp_path):
    r = runner.invoke(app, ["run", "arm", "--duration", "0.05", "-q", "-o", str(tmp_path)])
    assert r.exit_code == 0, r.output
    v = json.loads((tmp_path / "metrics.json").read_text())["versions"]
    assert v["gpnft"] == gpnft.__version__ and v["mujoco"] == mujoco.__version__
    assert v["scikit-learn"] == sklearn.__version__ and v["rerun-sdk"] == metadata.version("rerun-sdk")
    doc = _scenario_doc(tmp_path / "run.rrd")
    assert "Versions: " + ", ".join(f"{k} {x}" for k, x in v.items()) in doc


def test_only_the_resolver_knows_the_configs_folder():
    """Every other module reaches scenarios through gpnft.config.scenarios (names, or paths it is given)."""
    package = ROOT / "gpnft"
    users = [p.relative_to(ROOT).as_posix() for p in package.rglob("*.py") if "configs" in p.read_text(encoding="utf-8")]
    assert users == ["gpnft/config/scenarios.py"]


def test_quick_reproduce_shortens_every_shipped_scenario():
    from gpnft.studies.reproduce import QUICK_HORIZON, QUICK_POINTS, _loader

    for name in NAMES:
        full, quick = _loader(False)(name), _loader(True)(name)
        assert full == load_scenario(name, ["gp.method=exact"])  # reproduce runs the paper's (exact) predictor
        assert quick.simulation.duration == pytest.approx(max(full.simulation.duration * QUICK_HORIZON, 10 * full.simulation.dt))
        assert quick.collect.samples == min(full.collect.samples, QUICK_POINTS) and quick.collect.rounds == 1
        assert quick.gp.max_points == min(full.gp.max_points, QUICK_POINTS)
        assert dataclasses.replace(quick, simulation=full.simulation, collect=full.collect, gp=full.gp) == full


def test_init_writes_nothing_when_the_copy_would_not_resolve(tmp_path, monkeypatch):
    """A shipped scenario whose model sits beside it (not a packaged model) cannot be copied alone."""
    shipped = tmp_path / "shipped"
    shipped.mkdir()
    (shipped / "beside.xml").write_text((ROOT / "models" / "arm7.xml").read_text())
    text = (ROOT / "configs" / "arm7.yaml").read_text().replace("model: arm7.xml", "model: beside.xml")
    (shipped / "odd.yaml").write_text(text)
    monkeypatch.setattr(scenarios, "scenarios_dir", lambda: shipped)
    assert load_scenario("odd").n == 7
    user = tmp_path / "user"
    with pytest.raises(ConfigError, match="field 'plant.model': no MJCF file 'beside.xml'"):
        init_scenario("odd", user)
    assert list(user.iterdir()) == []
