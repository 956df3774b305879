import json

import numpy as np
import pytest

from gpnft.files import atomic_path, write_json


def test_failed_write_leaves_no_file(tmp_path):
    target = tmp_path / "out" / "x.json"
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("boom")
    assert not target.exists() and not list(target.parent.iterdir())


def test_write_json_numpy_and_non_finite_as_null(tmp_path):
    p = write_json(tmp_path / "m.json", {"a": np.float64(1.5), "b": np.arange(3)})
    assert json.loads(p.read_text()) == {"a": 1.5, "b": [0, 1, 2]}
    obj = {"a": float("nan"), "b": [1.0, float("inf")], "c": {"d": np.float64(-np.inf), "e": np.array([np.nan, 2.0])}}
    text = write_json(tmp_path / "n.json", obj).read_text()
    assert json.loads(text) == {"a": None, "b": [1.0, None], "c": {"d": None, "e": [None, 2.0]}}
    assert "NaN" not in text and "Infinity" not in text


def test_open_viewer_without_rerun(monkeypatch, capsys, tmp_path):
    import gpnft.cli.core as cli

    monkeypatch.setattr(cli.shutil, "which", lambda name: None)
    cli.open_viewer(tmp_path / "run.rrd")
    assert (
        capsys.readouterr().out.strip() == f"no Rerun viewer found on PATH; open it elsewhere with: rerun {tmp_path / 'run.rrd'}"
    )
