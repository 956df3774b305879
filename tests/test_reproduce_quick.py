"""`gpnft reproduce --quick` end to end, and its report's numbers checked against its own tables.

The command runs as a user would (a subprocess, from an empty folder); then every gpnft number in
the report's tables is compared with the metrics.json files the same run wrote, to the printed
digits, and every sentence that states a number or an ordering is checked against the tables.
"""

import json
import math
import re
import subprocess
import sys

import pytest

pytestmark = pytest.mark.slow

NAMES = {
    "GP-NFTTSM (25)": "gp-nfttsm",
    "u_wGPR": "nfttsm",
    "PID": "pid",
    "(41)": "eso-ntsm",
    "(42)": "anftsm",
    "oracle: (25) with the true d, one step late": "oracle-nfttsm",
}


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    run = subprocess.run(
        [sys.executable, "-m", "gpnft", "reproduce", "--quick", "--no-robustness", "--no-arm7", "--out", str(out / "r")],
        cwd=out,
        capture_output=True,
        text=True,
        timeout=1800,
    )
    assert run.returncode == 0, run.stderr[-2000:]
    report = (out / "r" / "report.md").read_text()
    metrics = {
        scen: {p.parent.name: json.loads(p.read_text()) for p in (out / "r" / "compare" / scen).glob("*/metrics.json")}
        for scen in ("arm", "rendezvous")
    }
    return report, metrics


def _section(report, title):
    start = report.index(title)
    nxt = report.find("\n## ", start + 1)
    return report[start : nxt if nxt > 0 else len(report)]


def _rows(text):
    """Markdown table rows as lists of cells (header and separator rows left out)."""
    out = []
    for line in text.splitlines():
        if line.startswith("| ") and not line.startswith("|---"):
            out.append([c.strip() for c in line.strip("|").split("|")])
    return out


def _printed(cell: str, value, digits: int = 4) -> bool:
    """Whether the printed cell is value at its printed precision ("never" / "–" for None)."""
    if value is None:
        return cell in ("never", "–")
    x = float(cell)
    if value == 0:
        return x == 0
    mant = cell.lower().split("e")[0].lstrip("-")
    sig = max(len(mant.replace(".", "").lstrip("0")), 1) if "e" in cell.lower() else digits
    tol = 0.5 * 10 ** (math.floor(math.log10(abs(value))) - sig + 1)
    return abs(x - value) <= tol * (1 + 1e-9)


def _check_paper_table(text, metrics, axes, with_ess):
    seen = set()
    for row in _rows(text):
        if len(row) < 6 or row[1] != "gpnft":
            continue
        name = NAMES[row[0]]
        m = metrics[name]
        for cell, key in zip(row[2:6], ("IAE", "ITAE", "Tp", "Tv"), strict=True):
            for part, ax in zip(cell.split(" / "), axes, strict=True):
                assert _printed(part, m["axes"][ax][key]), (name, key, ax, part, m["axes"][ax][key])
        if with_ess:
            assert _printed(row[6], m["e_ss_norm"]), (name, row[6])
        seen.add(name)
    assert seen == set(metrics), "every controller the run compared has a row"
    return {NAMES[r[0]]: [float(x) for x in r[2].split(" / ")] for r in _rows(text) if len(r) > 2 and r[1] == "gpnft"}


def test_report_tables_equal_the_runs_metrics_files(quick):
    report, metrics = quick
    arm = _section(report, "## Two-link arm")
    rdv = _section(report, "## Spacecraft rendezvous")
    _check_paper_table(rdv.split("IAE order")[0], metrics["rendezvous"], ["x", "y", "z"], True)
    _check_paper_table(arm.split("Peak torques")[0], metrics["arm"], ["j1", "j2"], False)
    short = arm.split("Peak torques")[1].split("GP prediction")[0]
    for row in _rows(short)[1:]:
        m = metrics["arm"][NAMES[row[0]]]
        assert all(_printed(p, m["axes"][a]["IAE"]) for p, a in zip(row[1].split(" / "), ["j1", "j2"], strict=True))
        assert _printed(row[2], m["e_ss_norm"])
        assert all(_printed(p, m["axes"][a]["max_abs_u"]) for p, a in zip(row[3].split(" / "), ["j1", "j2"], strict=True))
        assert row[4] == m["status"]


def test_report_sentences_agree_with_its_tables(quick):
    report, metrics = quick
    rdv_iae = _check_paper_table(
        _section(report, "## Spacecraft rendezvous").split("IAE order")[0], metrics["rendezvous"], ["x", "y", "z"], True
    )
    arm_iae = _check_paper_table(
        _section(report, "## Two-link arm").split("Peak torques")[0], metrics["arm"], ["j1", "j2"], False
    )
    holds = all(rdv_iae["gp-nfttsm"][i] < rdv_iae["nfttsm"][i] < rdv_iae["pid"][i] for i in range(3))
    said = re.search(r"IAE order GP-NFTTSM < u_wGPR < PID: (holds|does NOT hold) on every axis", report).group(1)
    assert (said == "holds") == holds
    lowest = re.search(r"Lowest IAE per joint: j1 (\S+), j2 (\S+)\.", report).groups()
    for i, name in enumerate(lowest):
        assert arm_iae[name][i] == min(v[i] for v in arm_iae.values())
    # GP prediction along the run: the metrics of gp-nfttsm, to the printed digits
    for scen, axes in (("arm", ["j1", "j2"]), ("rendezvous", ["x", "y", "z"])):
        a = metrics[scen]["gp-nfttsm"]["axes"]
        for ax in axes:
            rmse, ratio, inside = re.search(
                rf"{ax}: RMSE (\S+) \((\S+) of RMS d\), (\S+)% inside ±2σ",
                _section(report, "## Two-link arm" if scen == "arm" else "## Spacecraft"),
            ).groups()
            assert _printed(rmse, a[ax]["d_rmse"]) and _printed(ratio, a[ax]["d_rmse_ratio"], 3)
            assert abs(float(inside) - 100 * a[ax]["d_in_2sigma"]) <= 0.05 + 1e-9


def test_deviations_are_this_runs_numbers(quick):
    report, metrics = quick
    dev = _section(report, "## Deviations")
    arm = metrics["arm"]
    eso = re.search(r"\(41\) reaches Tp (\S+) / (\S+) s with\s+a peak torque of (\S+) / (\S+) N m", dev).groups()
    for part, ax in zip(eso[:2], ["j1", "j2"], strict=True):
        assert _printed(part, arm["eso-ntsm"]["axes"][ax]["Tp"], 3)
    for part, ax in zip(eso[2:], ["j1", "j2"], strict=True):
        assert _printed(part, arm["eso-ntsm"]["axes"][ax]["max_abs_u"])
    orc = re.search(r"Tp is (\S+) / (\S+) s, against the paper's", dev).groups()
    for part, ax in zip(orc, ["j1", "j2"], strict=True):
        assert _printed(part, arm["oracle-nfttsm"]["axes"][ax]["Tp"], 3)
    ratios = re.search(r"GP-NFTTSM's IAE is (\S+) / (\S+) / (\S+) x the oracle's", dev).groups()
    rdv = metrics["rendezvous"]
    for part, ax in zip(ratios, ["x", "y", "z"], strict=True):
        want = rdv["gp-nfttsm"]["axes"][ax]["IAE"] / rdv["oracle-nfttsm"]["axes"][ax]["IAE"]
        assert abs(float(part) - want) <= 5e-5
    # no figure survives from an earlier run's text
    for stale in ("~0.16 s", "~2000 N m", "about 0.80 / 0.75 s", "~21 N"):
        assert stale not in report
