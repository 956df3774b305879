"""The reproduction's distances, "agrees" and gap reasons (gpnft/studies/reproduce.py, issue 29) on
hand-made metrics whose answers are known."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from gpnft.studies.paper import AGREE_TOL, TABLE1, TABLE2
from gpnft.studies.reproduce import Reading, _fmt, distance, readings_section, scan_points

AXES = ["j1", "j2"]


def _metrics(iae, itae, tp, tv):
    axes = {a: {"IAE": iae[i], "ITAE": itae[i], "Tp": tp[i], "Tv": tv[i], "max_abs_u": 1.0} for i, a in enumerate(AXES)}
    return {"axes": axes, "thresholds": {"position": [1e-3, 1e-3], "velocity": [1e-2, 1e-2]}}


def _rollout(e0=(0.8, 0.5), T=10.0, dt=0.01, tau=0.2):
    t = np.arange(0, T + dt / 2, dt)
    e = np.exp(-t / tau)[:, None] * np.asarray(e0)
    return SimpleNamespace(t=t, dt=dt, pos_error=e, vel_error=-e / tau)


def test_distance_is_the_mean_abs_log_ratio_over_the_printed_cells():
    row = TABLE2["gp-nfttsm"]
    m = _metrics([2 * v for v in row["IAE"]], list(row["ITAE"]), list(row["Tp"]), list(row["Tv"]))
    assert distance(m, row, AXES, 10.0, 0.001) == pytest.approx(2 * math.log(2) / 8)
    m["axes"]["j1"]["Tp"] = None  # "never" counts as the horizon
    want = (2 * math.log(2) + math.log(10.0 / row["Tp"][0])) / 8
    assert distance(m, row, AXES, 10.0, 0.001) == pytest.approx(want)


def test_illegible_paper_cells_are_left_out():
    row = TABLE1["pid"]  # ITAE x and y are None in the paper
    m = {
        "axes": {
            a: {k: (row[k][i] if row[k][i] is not None else 1e9) for k in ("IAE", "ITAE", "Tp", "Tv")}
            for i, a in enumerate("xyz")
        }
    }
    assert distance(m, row, list("xyz"), 200.0, 0.01) == 0.0


def test_agrees_only_within_the_tolerance_and_every_other_cell_has_a_reason():
    row = TABLE2["gp-nfttsm"]
    # j2's IAE 42 % below the paper's must not agree; j1's within the tolerance must
    iae = [row["IAE"][0] * (1 + AGREE_TOL / 2), row["IAE"][1] * 0.58]
    close = Reading("close", _metrics(iae, list(row["ITAE"]), list(row["Tp"]), list(row["Tv"])), _rollout(), {})
    far = Reading("far", _metrics([1.0, 1.0], [1.0, 1.0], [None, None], [None, None]), _rollout(), {})
    text, best, d = readings_section("t", row, [far, close], AXES, AGREE_TOL)
    assert best is close and d == pytest.approx(abs(math.log(1 + AGREE_TOL / 2)) / 8 + abs(math.log(0.58)) / 8)
    agrees = text.split("Agrees within")[1].split("\n")[0]
    assert "IAE j1" in agrees and "IAE j2" not in agrees
    gaps = [line for line in text.splitlines() if line.startswith("  - ")]
    assert len(gaps) == 1 and gaps[0].startswith(f"  - IAE j2: paper 0.1357, here {_fmt(iae[1])} (-42 %)")
    assert "|δ1(0)| = 0.5" in gaps[0]


def test_tp_and_itae_reasons_are_computed_from_the_run():
    row = TABLE2["anftsm"]
    ro = _rollout()
    r = Reading("x", _metrics(list(row["IAE"]), [0.01, 0.01], [0.5, 0.5], list(row["Tv"])), ro, {})
    text, _, _ = readings_section("t", row, [r], AXES, AGREE_TOL)
    tp = next(line for line in text.splitlines() if line.startswith("  - Tp j1"))
    after = float(np.max(np.abs(ro.pos_error[ro.t >= row["Tp"][0], 0])))
    assert f"below {_fmt(after, 3)} after the paper's 4.1 s" in tp
    itae = next(line for line in text.splitlines() if line.startswith("  - ITAE j1"))
    cen, p_cen = 0.01 / row["IAE"][0], row["ITAE"][0] / row["IAE"][0]
    assert f"{_fmt(cen, 3)} s here, {_fmt(p_cen, 3)} s in the paper" in itae


def test_scan_points_joint_distance_and_gp_gain():
    rows = []
    for c in ("gp-nfttsm", "nfttsm", "pid"):
        rows.append(
            {
                "set": "s",
                "limit": 265.0,
                "controller": c,
                "metrics": {
                    "axes": {a: {k: (TABLE1[c][k][i] or 5.0) for k in ("IAE", "ITAE", "Tp", "Tv")} for i, a in enumerate("xyz")}
                },
            }
        )
    (p,) = scan_points(rows, list("xyz"), 200.0, 0.01)
    assert p["D"] == pytest.approx(0.0)
    assert p["gain"] == pytest.approx([1 - 758.9 / 1100, 1 - 506.3 / 779.5, 1 - 393.4 / 610.5])
