"""Numbers that must not move by accident: every shipped scenario with every model-free controller,
200 control steps, against tests/golden/short_runs.json (written by the code before the package
restructure, to the 6 digits the tables print). A change meant to change numbers regenerates the
file (see tests/golden/make_golden.py) and says why in its commit.

The digits are reproduced exactly in the environment ``short_runs.env.json`` records (tests/_golden.py);
in another one each number may differ by one unit of its last printed digit (1e-5 of it at most).
Measured on 19 Dec 2026, mujoco 4.2.0 against 4.0.1: the unrounded metrics of these runs differ by at
most 1.5e-13 of their value (arm7/tde-nfttsm j6 chattering), no printed digit moved; a rounding can
only flip where a value lies that close to a boundary."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests._golden import exact_here, printed_match
from tests.golden.make_golden import short_runs

GOLDEN = Path(__file__).resolve().parent / "golden" / "short_runs.json"


@pytest.fixture(scope="module")
def fresh() -> dict:
    return short_runs()


def test_every_golden_run_is_reproduced_to_its_printed_digits(fresh):
    golden = json.loads(GOLDEN.read_text())
    exact = exact_here(GOLDEN, "tests/golden/short_runs.json")
    assert set(golden) <= set(fresh)  # a scenario may configure more controllers since; none may go
    diffs = [
        f"{run} {axis} {metric}: {value} != {golden[run]['axes'][axis][metric]}"
        for run, res in fresh.items()
        if run in golden
        for axis, metrics in res["axes"].items()
        for metric, value in metrics.items()
        if not printed_match(golden[run]["axes"][axis][metric], value, exact)
    ]
    assert diffs == [] and all(fresh[r]["status"] == golden[r]["status"] for r in golden)
