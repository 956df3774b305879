"""Property-based: mutated shipped scenarios (wrong types, extremes, zeros, deletions, unknown
fields, hostile formulas) either load or fail with one ConfigError line naming the file; through
``gpnft run`` they exit 0 or 2 with at most one error line and never leave a partial file."""

from __future__ import annotations

import json

import yaml
from _cli import error_line, invoke, part_files
from _fuzz import bounded, fresh_dir, mutated_scenario
from hypothesis import given
from hypothesis import strategies as st

from gpnft.errors import ConfigError, GpnftError
from gpnft.plants.scenario import load_scenario


def _write(folder, data) -> object:
    path = folder / "mutated.yaml"
    path.write_text(yaml.safe_dump(data, allow_unicode=True))
    return path


@bounded(150)
@given(case=mutated_scenario())
def test_loader_accepts_or_names_the_field(tmp_path_factory, case):
    _, data = case
    path = _write(fresh_dir(tmp_path_factory.getbasetemp()), data)
    try:
        sc = load_scenario(path)
    except ConfigError as exc:
        text = str(exc)
        assert text.startswith(f"{path}: field '") and "\n" not in text and len(text) < 400, text
    except GpnftError as exc:  # e.g. a model file the mjcf plant cannot read
        assert "\n" not in str(exc) and len(str(exc)) < 400
    else:
        assert sc.n == len(sc.axes) >= 1
        assert sc.steps >= 1


@bounded(60)
@given(case=mutated_scenario(), record=st.booleans())
def test_run_on_mutated_scenarios(tmp_path_factory, case, record):
    folder = fresh_dir(tmp_path_factory.getbasetemp())
    path = _write(folder, case[1])
    out = folder / "out"
    res = invoke("run", path, "-o", out, "--duration", 0.02, "-q", "--record" if record else "--no-record")
    assert res.exit_code in (0, 2), res.output
    assert not part_files(folder)
    if res.exit_code == 2:
        line = error_line(res)
        if line.startswith(f"error: {path}: "):  # refused at load: nothing written
            assert not out.exists()
    if out.exists():  # a run happened (finished or diverged): its metrics are complete JSON
        text = (out / "metrics.json").read_text()
        assert "NaN" not in text and "Infinity" not in text
        assert json.loads(text)["steps"] >= 1
        assert (out / "run.rrd").exists() == record
