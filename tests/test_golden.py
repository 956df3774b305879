"""Numbers that must not move by accident: every shipped scenario with every model-free controller,
200 control steps, against tests/golden/short_runs.json (written by the code before the package
restructure, to the 6 digits the tables print). A change meant to change numbers regenerates the
file (see tests/golden/make_golden.py) and says why in its commit."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.golden.make_golden import short_runs

GOLDEN = Path(__file__).resolve().parent / "golden" / "short_runs.json"


@pytest.fixture(scope="module")
def fresh() -> dict:
    return short_runs()


def test_every_golden_run_is_reproduced_to_its_printed_digits(fresh):
    golden = json.loads(GOLDEN.read_text())
    assert set(golden) <= set(fresh)  # a scenario may configure more controllers since; none may go
    diffs = [
        f"{run} {axis} {metric}: {value} != {golden[run]['axes'][axis][metric]}"
        for run, res in fresh.items()
        if run in golden
        for axis, metrics in res["axes"].items()
        for metric, value in metrics.items()
        if value != golden[run]["axes"][axis][metric]
    ]
    assert diffs == [] and all(fresh[r]["status"] == golden[r]["status"] for r in golden)
