"""The README's headline arm row against a fresh run of the commands it names, to its printed digits.

The row is the README line that starts with ``| arm, GP-NFTTSM (25) |``; its cells are
IAE j1 / j2 (rad s), Tp j1 / j2 (s) and ‖e(T)‖ (rad) of GP-NFTTSM on the shipped ``arm`` scenario
after Algorithm 1 and training with the scenario's defaults (``gpnft collect``, ``gpnft train``,
``gpnft run arm -c gp-nfttsm``), then the paper's figures, which are not checked here.
"""

import math

import pytest

import gpnft
from tests.conftest import ROOT

pytestmark = pytest.mark.slow

ROW = "| arm, GP-NFTTSM (25) |"


def _row() -> list[str]:
    rows = [line for line in (ROOT / "README.md").read_text().splitlines() if line.startswith(ROW)]
    assert len(rows) == 1, f"README.md needs exactly one line starting with {ROW!r}"
    return [c.strip() for c in rows[0].strip().strip("|").split("|")]


def _digits(cell: str) -> int:
    mant = cell.lower().split("e")[0].lstrip("-").replace(".", "").lstrip("0")
    return max(len(mant), 1)


def _same_to_printed_digits(cell: str, value: float) -> bool:
    tol = 0.5 * 10 ** (math.floor(math.log10(abs(value))) - _digits(cell) + 1)
    return abs(float(cell) - value) <= tol * (1 + 1e-9)


def test_readme_headline_arm_row_is_a_fresh_run():
    cells = _row()
    sc = gpnft.load_scenario("arm")
    model = gpnft.train(gpnft.collect(sc, log=lambda *_: None), log=lambda *_: None)
    m = gpnft.run(sc, "gp-nfttsm", model=model).metrics
    fresh = {
        1: [m["axes"][a]["IAE"] for a in ("j1", "j2")],
        2: [m["axes"][a]["Tp"] for a in ("j1", "j2")],
        3: [m["e_ss_norm"]],
    }
    for col, values in fresh.items():
        printed = cells[col].split(" / ")
        assert len(printed) == len(values), (cells[col], values)
        for p, v in zip(printed, values, strict=True):
            assert v is not None and _same_to_printed_digits(p, v), f"README {ROW} column {col}: {p} printed, {v:.6g} now"
