"""The 7-DoF arm's target checker (`gpnft reproduce`'s "7-DoF arm" table) on metrics made up to pass and
to fail each target by a hair: GP-NFTTSM's Tp <= 2 s, |e(T)| <= 1e-3 rad, IAE below u_wGPR's and PID's,
and at most 1.1 times oracle-nfttsm's IAE (tests/test_arm7_targets.py runs it on a real 3 s run)."""

import pytest

from gpnft.studies.reproduce import ARM7_CONTROLLERS, arm7_checks

AXES = ["j1", "j2"]


def _metrics(**gp) -> dict:
    """Every target met on both joints with a margin; ``gp`` overrides GP-NFTTSM's figures on j2,
    keys ``Tp``, ``e_ss``, ``IAE``, or ``wo``/``pid``/``oracle`` for those controllers' IAE on j2."""
    axis = {"gp-nfttsm": {"Tp": 0.5, "e_ss": 1e-4, "IAE": 0.10}, "nfttsm": {"IAE": 0.30}, "pid": {"IAE": 0.40}}
    axis["oracle-nfttsm"] = {"IAE": 0.095}
    m = {c: {"axes": {a: dict(axis[c]) for a in AXES}} for c in ARM7_CONTROLLERS}
    other = {"wo": "nfttsm", "pid": "pid", "oracle": "oracle-nfttsm"}
    for k, v in gp.items():
        m[other.get(k, "gp-nfttsm")]["axes"]["j2"]["IAE" if k in other else k] = v
    return m


def _rows(table: str) -> dict[str, list[str]]:
    lines = table.splitlines()
    assert lines[0].startswith("| joint | Tp (s) | abs e(T) (rad) |") and lines[1].startswith("|---|")
    return {cells[0]: cells[1:] for cells in ([c.strip() for c in line.strip("|").split("|")] for line in lines[2:])}


def test_metrics_that_meet_every_target_pass_on_every_joint_with_their_figures():
    rows = _rows(arm7_checks(_metrics(), AXES))
    assert list(rows) == AXES
    assert rows["j1"] == ["0.5", "1.00e-04", "0.1", "0.3", "0.4", "0.095", "1.053", "yes"]


@pytest.mark.parametrize(
    "change",
    [
        {"Tp": 2.0},  # each bound itself is met (<=)
        {"e_ss": 1e-3},
        {"IAE": 1.1 * 0.25, "oracle": 0.25},  # 1.1 x the oracle's IAE, exactly in floats (0.25 is a power of 2)
        {"IAE": 0.29, "oracle": 0.29},
    ],
    ids=["Tp=2", "e=1e-3", "ratio=1.1", "ratio=1"],
)
def test_a_figure_on_its_bound_passes(change):
    rows = _rows(arm7_checks(_metrics(**change), AXES))
    assert rows["j1"][-1] == "yes" and rows["j2"][-1] == "yes", rows


@pytest.mark.parametrize(
    "change",
    [
        {"Tp": None},  # never reaches the band
        {"Tp": 2.001},
        {"e_ss": 1.001e-3},
        {"IAE": 0.30, "oracle": 0.30},  # not below u_wGPR's (equal)
        {"IAE": 0.40, "wo": 0.5, "oracle": 0.40},  # not below PID's (equal)
        {"IAE": 0.1051, "oracle": 0.0955},  # 1.1005 x the oracle's
        {"IAE": 0.01, "oracle": 0.0},  # an oracle with IAE 0: the ratio is infinite
    ],
    ids=["Tp-never", "Tp", "e_ss", "IAE=wo", "IAE=pid", "ratio", "oracle-0"],
)
def test_each_target_missed_by_a_hair_fails_that_joint_only(change):
    rows = _rows(arm7_checks(_metrics(**change), AXES))
    assert rows["j1"][-1] == "yes" and rows["j2"][-1] == "no", rows
    if change.get("Tp", 0.5) is None:
        assert rows["j2"][0] == "never"
    if change.get("oracle") == 0.0:
        assert rows["j2"][6] == "inf"
