"""``gpnft reproduce``: from nothing, collect -> train -> compare for both benchmarks, robustness
scenarios and a GP-input ablation, and one Markdown report beside the paper's Tables 1 and 2."""

from __future__ import annotations

import datetime
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..config import Scenario
from ..files import write_text
from ..gp.dataset import save_dataset
from ..gp.exact import save_gp, train_gp
from ..plants.scenario import load_scenario
from ..sim.collect import collect
from ..sim.runner import make_controller, run_controller
from ..versions import versions
from .compare import compare, default_controllers
from .paper import (
    AGREE_TOL,
    PAPER_NAMES,
    READINGS_25,
    READINGS_41,
    READINGS_42,
    SCAN_CONTROLLERS,
    SCAN_LIMITS,
    SCAN_SETS,
    TABLE1,
    TABLE2,
)

ROBUSTNESS = ("arm_square_w2", "arm_square_w4", "arm_square_w6", "arm_load")
OWN_GP = "gp-nfttsm, GP trained on this scenario"
QUICK_HORIZON = 0.1  # --quick: fraction of each scenario's duration
QUICK_POINTS = 100  # --quick: at most this many training points, one collection round


def _loader(quick: bool):
    """load(name, overrides) of a shipped scenario, shortened for --quick."""

    def load(name: str, overrides: tuple[str, ...] = ()) -> Scenario:
        overrides = ("gp.method=exact", *overrides)  # the paper's predictor (arm7 learns online: gp.online)
        sc = load_scenario(name, overrides)
        if not quick:
            return sc
        short = [
            f"simulation.duration={max(sc.simulation.duration * QUICK_HORIZON, 10 * sc.simulation.dt)}",
            f"collect.samples={min(sc.collect.samples, QUICK_POINTS)}",
            f"gp.max_points={min(sc.gp.max_points, QUICK_POINTS)}",
            "collect.rounds=1",
        ]
        return load_scenario(name, [*overrides, *short])

    return load


class Stages:
    """Timed stages, echoed as they start and end."""

    def __init__(self, log: Callable[[str], None]):
        self.log = log
        self.times: list[tuple[str, float]] = []

    def run(self, label: str, fn):
        self.log(f"== {label}")
        t0 = time.perf_counter()
        out = fn()
        dt = time.perf_counter() - t0
        self.times.append((label, dt))
        self.log(f"   {label}: {dt:.1f} s")
        return out


def _pipeline(sc: Scenario, out: Path, stages: Stages, log, progress_factory, tag: str = "") -> Path:
    name = sc.name + tag
    ds = stages.run(
        f"{name}: collect",
        lambda: collect(sc, sc.collect.samples, sc.collect.strategy, sc.collect.seed, log=log, progress_factory=progress_factory),
    )
    save_dataset(ds, out / "data" / f"{name}.npz")
    g = sc.gp
    model = stages.run(
        f"{name}: train",
        lambda: train_gp(
            ds.X,
            ds.Y,
            ds.meta,
            ard=g.ard,
            restarts=g.restarts,
            max_points=g.max_points,
            holdout=g.holdout,
            noise_floor=g.noise_floor,
            seed=sc.collect.seed,
            log=log,
            fit_points=g.fit_points,
        ),
    )
    return save_gp(model, out / "models" / f"{name}.npz")


def _fmt(v, digits=4) -> str:
    if v is None:
        return "–"
    if isinstance(v, float) and (abs(v) >= 1e4 or (abs(v) < 1e-3 and v != 0)):
        return f"{v:.2e}"
    return f"{v:.{digits}g}"


def _paper_vs_ours(table: dict, ours: dict[str, dict], axes: list[str], with_ess: bool) -> str:
    cols = ["IAE", "ITAE", "Tp", "Tv"]
    head = "| controller | source | " + " | ".join(f"{c} ({' / '.join(axes)})" for c in cols)
    head += " | steady-state ‖e‖ |" if with_ess else " |"
    lines = [head, "|---|---|" + "---|" * (len(cols) + (1 if with_ess else 0))]
    for name in list(dict.fromkeys([*table, *ours])):
        label = PAPER_NAMES.get(name, name)
        if name in table:
            row = table[name]
            cells = [" / ".join(_fmt(v) for v in row[c]) for c in cols]
            lines.append(
                f"| {label} | paper | " + " | ".join(cells) + (f" | {_fmt(row.get('e_ss_norm'))} |" if with_ess else " |")
            )
        if name in ours:
            m = ours[name]
            cells = [" / ".join(_fmt(m["axes"][a][c]) if m["axes"][a][c] is not None else "never" for a in axes) for c in cols]
            lines.append(f"| {label} | gpnft | " + " | ".join(cells) + (f" | {_fmt(m['e_ss_norm'])} |" if with_ess else " |"))
    return "\n".join(lines)


def _short_table(metrics: dict[str, dict], axes: list[str]) -> str:
    lines = [
        "| controller | IAE (" + " / ".join(axes) + ") | e_ss ‖e(T)‖ | max abs u (" + " / ".join(axes) + ") | status |",
        "|---|---|---|---|---|",
    ]
    for name, m in metrics.items():
        iae = " / ".join(_fmt(m["axes"][a]["IAE"]) for a in axes)
        umax = " / ".join(_fmt(m["axes"][a]["max_abs_u"]) for a in axes)
        lines.append(f"| {PAPER_NAMES.get(name, name)} | {iae} | {_fmt(m['e_ss_norm'])} | {umax} | {m['status']} |")
    return "\n".join(lines)


def _gp_line(m: dict, axes: list[str]) -> str:
    parts = []
    for a in axes:
        x = m["axes"][a]
        if "d_rmse" in x:
            parts.append(
                f"{a}: RMSE {_fmt(x['d_rmse'])} ({_fmt(x['d_rmse_ratio'], 3)} of RMS d), "
                f"{100 * (x['d_in_2sigma'] or 0):.1f}% inside ±2σ"
            )
    return "; ".join(parts)


def _order(metrics: dict, names: list[str], axes: list[str]) -> str:
    """Whether IAE orders names[0] < names[1] < ... on every axis."""
    pairs = list(zip(names, names[1:], strict=False))
    ok = all(metrics[a]["axes"][ax]["IAE"] < metrics[b]["axes"][ax]["IAE"] for a, b in pairs for ax in axes)
    return "holds on every axis" if ok else "does NOT hold on every axis"


ARM7_CONTROLLERS = ["gp-nfttsm", "nfttsm", "pid", "oracle-nfttsm"]


def arm7_checks(metrics: dict[str, dict], axes: list[str]) -> str:
    """The 7-DoF arm's targets per joint (docs/your-own-robot.md): GP-NFTTSM Tp <= 2 s, |e(T)| <= 1e-3 rad,
    IAE below u_wGPR and PID, within 10 % of oracle-nfttsm's IAE; a Markdown table with the measured figures."""
    gp, wo, pid, orc = (metrics[c]["axes"] for c in ARM7_CONTROLLERS)
    lines = [
        "| joint | Tp (s) | abs e(T) (rad) | IAE GP-NFTTSM | IAE u_wGPR | IAE PID | IAE oracle | GP / oracle | all met |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for a in axes:
        tp, ess, iae = gp[a]["Tp"], gp[a]["e_ss"], gp[a]["IAE"]
        ratio = iae / orc[a]["IAE"] if orc[a]["IAE"] > 0 else float("inf")
        ok = tp is not None and tp <= 2.0 and ess <= 1e-3 and iae < wo[a]["IAE"] and iae < pid[a]["IAE"] and ratio <= 1.1
        lines.append(
            f"| {a} | {'never' if tp is None else _fmt(tp)} | {_fmt(ess)} | {_fmt(iae)} | {_fmt(wo[a]['IAE'])} | "
            f"{_fmt(pid[a]['IAE'])} | {_fmt(orc[a]['IAE'])} | {ratio:.3f} | {'yes' if ok else 'no'} |"
        )
    return "\n".join(lines)


def run_arm7(out: Path, stages: Stages, log, progress_factory, load=load_scenario) -> dict[str, dict]:
    """collect -> train -> compare on the arm7 scenario (the shipped 7-DoF MJCF arm)."""
    sc = load("arm7")
    path = _pipeline(sc, out, stages, log, progress_factory)
    res = stages.run(
        f"arm7: compare ({', '.join(ARM7_CONTROLLERS)})",
        lambda: compare(sc, ARM7_CONTROLLERS, out / "compare" / "arm7", path, True, progress_factory),
    )
    return {r.metrics["controller"]: r.metrics for r in res}


def reproduce(
    out: Path,
    log: Callable[[str], None] = print,
    progress_factory=None,
    ablation: bool = True,
    robustness: bool = True,
    quick: bool = False,
    arm7: bool = True,
    readings: bool = True,
) -> Path:
    """Run the reproduction on the shipped scenarios; ``quick`` is a smoke test (shorter horizons,
    fewer training points), its numbers not comparable with the paper's."""
    out.mkdir(parents=True, exist_ok=True)
    load = _loader(quick)
    stages = Stages(log)
    t_start = time.perf_counter()
    results: dict[str, dict[str, dict]] = {}
    scenarios: dict[str, Scenario] = {}
    models: dict[str, Path] = {}
    for scen in ("rendezvous", "arm"):
        sc = scenarios[scen] = load(scen)
        models[scen] = _pipeline(sc, out, stages, log, progress_factory)
        names = [*default_controllers(sc, True)[0], "oracle-nfttsm"]
        res = stages.run(
            f"{scen}: compare ({', '.join(names)})",
            lambda sc=sc, names=names, scen=scen: compare(
                sc, names, out / "compare" / scen, models[scen], True, progress_factory
            ),
        )
        results[scen] = {r.metrics["controller"]: r.metrics for r in res}
    ablations: dict[str, dict] = {}
    if ablation:
        for scen in ("rendezvous", "arm"):
            sc = load(scen, ("gp.features=[qdd, qd, q]",))
            path = _pipeline(sc, out, stages, log, progress_factory, tag="_paper_inputs")
            r = stages.run(
                f"{scen}: gp-nfttsm with the paper's inputs",
                lambda sc=sc, path=path: run_controller(sc, make_controller("gp-nfttsm", sc, path)),
            )
            ablations[scen] = r.metrics
    robust: dict[str, dict[str, dict]] = {}
    if robustness:
        for scen in ROBUSTNESS:
            sc = load(scen)
            names, _ = default_controllers(sc, True)
            res = stages.run(
                f"{scen}: compare",
                lambda sc=sc, names=names, scen=scen: compare(
                    sc, names, out / "compare" / scen, models["arm"], True, progress_factory
                ),
            )
            robust[scen] = {r.metrics["controller"]: r.metrics for r in res}
            own = _pipeline(sc, out, stages, log, progress_factory)
            r = stages.run(
                f"{scen}: gp-nfttsm with a GP trained on {scen}",
                lambda sc=sc, own=own: run_controller(sc, make_controller("gp-nfttsm", sc, own)),
            )
            robust[scen][OWN_GP] = r.metrics
    arm7_metrics = run_arm7(out, stages, log, progress_factory, load) if arm7 else None
    read = readings_report(results, scenarios, models, load, stages, out, log, progress_factory) if readings else ""
    total = time.perf_counter() - t_start
    report = _report(results, ablations, robust, stages, total, quick, arm7_metrics, scenarios, read)
    path = out / "report.md"
    write_text(path, report)
    log(f"wrote {path} ({total:.0f} s in all)")
    return path


def _report(
    results,
    ablations,
    robust,
    stages: Stages,
    total: float,
    quick: bool = False,
    arm7_metrics: dict | None = None,
    scenarios: dict[str, Scenario] | None = None,
    readings: str = "",
) -> str:
    rdv, arm = results["rendezvous"], results["arm"]
    v = versions()
    L = [
        "# gpnft reproduction of Li, Chen & Sun (Actuators 2025, 14, 349)",
        "",
        f"Generated by `gpnft reproduce` on {datetime.date.today().isoformat()} in {total:.0f} s "
        f"(gpnft {v['gpnft']}, mujoco {v['mujoco']}, scikit-learn {v['scikit-learn']}, rerun-sdk {v['rerun-sdk']}, "
        f"numpy {v['numpy']}). "
        "Every gpnft number below comes from this run; the paper's are from its Tables 1 and 2.",
        "",
        *(
            [
                f"**Quick mode** (`--quick`): horizons cut to {QUICK_HORIZON:g} of each scenario's duration, at most "
                f"{QUICK_POINTS} training points from one round. A smoke test; its numbers are not comparable with the paper's.",
                "",
            ]
            if quick
            else []
        ),
        "## Spacecraft rendezvous (paper's Table 1), scenario `rendezvous`",
        "",
        _paper_vs_ours(TABLE1, rdv, ["x", "y", "z"], True),
        "",
        f"IAE order GP-NFTTSM < u_wGPR < PID: {_order(rdv, ['gp-nfttsm', 'nfttsm', 'pid'], ['x', 'y', 'z'])}. "
        f"GP prediction along the run: {_gp_line(rdv['gp-nfttsm'], ['x', 'y', 'z'])}.",
        "",
        "## Two-link arm (paper's Table 2), scenario `arm`",
        "",
        _paper_vs_ours(TABLE2, arm, ["j1", "j2"], False),
        "",
        "Peak torques and steady state:",
        "",
        _short_table(arm, ["j1", "j2"]),
        "",
        f"GP prediction along the run: {_gp_line(arm['gp-nfttsm'], ['j1', 'j2'])}.",
        "",
    ]
    best = {ax: min(arm, key=lambda c: arm[c]["axes"][ax]["IAE"]) for ax in ("j1", "j2")}
    L.append(f"Lowest IAE per joint: j1 {best['j1']}, j2 {best['j2']}.")
    L.append("")
    if ablations:
        L += [
            "## GP inputs: the paper's [q'', q', q] against [q'', q', q, t]",
            "",
            "| scenario | inputs | IAE per axis | ‖e(T)‖ | prediction of d |",
            "|---|---|---|---|---|",
        ]
        for scen, ax in (("rendezvous", ["x", "y", "z"]), ("arm", ["j1", "j2"])):
            for label, m in (
                ("[q'', q', q, t] (default)", results[scen]["gp-nfttsm"]),
                ("[q'', q', q] (paper)", ablations.get(scen)),
            ):
                if m is None:
                    continue
                iae = " / ".join(_fmt(m["axes"][a]["IAE"]) for a in ax)
                L.append(f"| {scen} | {label} | {iae} | {_fmt(m['e_ss_norm'])} | {_gp_line(m, ax)} |")
        L.append("")
    if robust:
        L += [
            "## Robustness (paper's Sec. 5.2): square-wave u_d of amplitude w and a time-varying tip load",
            "",
            "GP-NFTTSM uses the GP trained on `arm`, which never saw these disturbances; the last row of each",
            "table uses a GP collected and trained (same defaults) on the robustness scenario itself.",
            "",
        ]
        for scen, metrics in robust.items():
            L += [f"### Scenario `{scen}`", "", _short_table(metrics, ["j1", "j2"]), ""]
    if arm7_metrics:
        axes = list(next(iter(arm7_metrics.values()))["axes"])
        L += [
            "## 7-DoF arm (not in the paper), scenario `arm7`",
            "",
            "Panda kinematics with Gaz et al. (2019) dynamics (`models/arm7.xml`), nominal masses and inertias off by",
            "tens of percent, damping and friction loss unknown to the controller, torque limits 87 / 12 N m.",
            "",
            _short_table(arm7_metrics, axes),
            "",
            "Targets (GP-NFTTSM: Tp <= 2 s, abs e(T) <= 1e-3 rad, IAE below u_wGPR and PID, within 10 % of oracle-nfttsm):",
            "",
            arm7_checks(arm7_metrics, axes),
            "",
        ]
    if readings:
        L += [readings, ""]
    L += ["## Stage times", "", "| stage | s |", "|---|---|"]
    L += [f"| {label} | {dt:.1f} |" for label, dt in stages.times]
    if scenarios:
        L += ["", deviations(results, scenarios)]
    return "\n".join(L) + "\n"


def _tp_text(m: dict, axes: list[str]) -> str:
    return " / ".join("never" if m["axes"][a]["Tp"] is None else _fmt(m["axes"][a]["Tp"], 3) for a in axes)


def deviations(results: dict[str, dict[str, dict]], scenarios: dict[str, Scenario]) -> str:
    """The report's "Deviations" section; every number comes from this run's metrics or from the scenario files."""
    import numpy as np

    rdv_sc, arm_sc = scenarios["rendezvous"], scenarios["arm"]
    rdv, arm = results["rendezvous"], results["arm"]
    t = np.arange(rdv_sc.steps + 1) * rdv_sc.simulation.dt
    ud_peak = max(float(np.max(np.abs(np.broadcast_to(f(t), t.shape)))) for f in rdv_sc.disturbance_formulas())
    limit = rdv_sc.plant.actuator_limit
    mass = rdv_sc.plant.truth.get("mass")
    c, ca = rdv_sc.controllers.nfttsm, arm_sc.controllers.nfttsm
    nom = rdv_sc.plant.nominal
    arm_axes, rdv_axes = list(arm_sc.axes), list(rdv_sc.axes)
    lines = [
        "## Deviations from the paper and why",
        "",
        "- **Resolved typos** (docs/theory.md#arm): H11 uses l_c2 where the print has l2, C21 = h q1' (not sin q1); the",
        "  MJCF defines the physics, and a test checks MuJoCo's H and C q' + g against the consistent Lagrangian.",
    ]
    if limit:
        accel = f" ({_fmt(max(limit) / mass, 2)} m/s² on {_fmt(mass)} kg)" if mass else ""
        lines += [
            f"- **Thrust limit** (rendezvous): ±{_fmt(max(limit))} N per axis{accel} through the actuators' ctrlrange. The",
            "  paper's gains ask for ~400 m/s at 80 m and unbounded thrust (docs/theory.md#rendezvous); u_d(t) alone",
            f"  reaches {_fmt(ud_peak, 3)} N on this run's horizon. α, β, ρ5, ρ6, K_c were retuned so that the sliding",
            f"  surface is flyable under the limit: α = {c.alpha:g}, β = {c.beta:g}, ρ5 = {c.rho5:g}, ρ6 = {c.rho6:g},"
            f" K_c = {', '.join(f'{k:g}' for k in c.K_c)}.",
        ]
    if nom:
        lines.append("- **Rendezvous nominal model** (not stated): " + ", ".join(f"{k} = {v:g}" for k, v in nom.items()) + ".")
    lines.append(
        f"- **K_c** is not stated: K_c = {', '.join(f'{k:g}' for k in ca.K_c)} on the arm, with K_GP = K_c + {ca.k_var:g}·var"
        f" clipped at {', '.join(f'{k:g}' for k in ca.K_max)} (var in the units of d squared)."
    )
    lines += [
        f"- **GP inputs and data**: the arm's inputs are [{', '.join(arm_sc.gp.features)}] (the paper's are [qdd, qd, q],",
        f"  ablation above); Algorithm 1 uses {arm_sc.collect.rounds} rollout round(s) of {arm_sc.collect.samples} samples",
        "  (docs/theory.md#algorithm-1). q'' at control time is the one measured on the previous step.",
    ]
    eso = arm.get("eso-ntsm")
    if eso:
        e = arm_sc.controllers.eso_ntsm
        best = {ax: min(arm, key=lambda n, ax=ax: arm[n]["axes"][ax]["IAE"]) for ax in arm_axes}
        lowest = all(b == "eso-ntsm" for b in best.values())
        lines += [
            f"- **Observer bandwidth** of (41) is not printed: {e.observer_bandwidth:g} rad/s on the arm; ξ is not defined in",
            f"  the paper (here {e.xi:g}). With the paper's printed gains, (41) reaches Tp {_tp_text(eso, arm_axes)} s with",
            f"  a peak torque of {' / '.join(_fmt(eso['axes'][a]['max_abs_u']) for a in arm_axes)} N m"
            + ("; it has the lowest IAE on every joint." if lowest else "."),
            f"  The paper reports Tp {' / '.join(f'{v:g}' for v in TABLE2['eso-ntsm']['Tp'])} s for it.",
        ]
    orc = arm.get("oracle-nfttsm")
    if orc:
        q0 = ", ".join(f"{v:g}" for v in arm_sc.simulation.q0)
        lines += [
            f"- **Unstated initial state**: q(0) = [{q0}] rad; with perfect compensation (the `oracle-nfttsm` rows: NFTTSM",
            f"  fed the true d one step late) Tp is {_tp_text(orc, arm_axes)} s, against the paper's GP-NFTTSM"
            f" {' / '.join(f'{v:g}' for v in TABLE2['gp-nfttsm']['Tp'])} s.",
        ]
    if "oracle-nfttsm" in rdv and "gp-nfttsm" in rdv:
        ratios = [rdv["gp-nfttsm"]["axes"][a]["IAE"] / rdv["oracle-nfttsm"]["axes"][a]["IAE"] for a in rdv_axes]
        lines.append(
            f"- **oracle-nfttsm** is ours, not the paper's: a diagnostic bound. On the rendezvous GP-NFTTSM's IAE is"
            f" {' / '.join(f'{r:.4f}' for r in ratios)} x the oracle's."
        )
    th = {name: res[next(iter(res))]["thresholds"] for name, res in results.items()}
    lines.append(
        "- **Thresholds** (not stated in the paper, so Tp/Tv compare only roughly): "
        + "; ".join(
            f"{name}: |δ1| > {', '.join(f'{v:g}' for v in x['position'])}, |δ2| > {', '.join(f'{v:g}' for v in x['velocity'])}"
            for name, x in th.items()
        )
        + "."
    )
    return "\n".join(lines) + "\n"


# --- readings of the paper and the effort-matched rendezvous (docs/reproduction.md) ---------


def _axes_value(m: dict, a: str, col: str, horizon: float, floor: float) -> float:
    v = m["axes"][a][col]
    return horizon if v is None else max(float(v), floor)


def distance(m: dict, paper_row: dict, axes: list[str], horizon: float, floor: float, cols=("IAE", "ITAE", "Tp", "Tv")) -> float:
    """Mean |log(ours / paper)| over the paper's printed cells of ``cols`` (illegible ones left out);
    "never" counts as the horizon, a time of 0 as ``floor`` (one step)."""
    vals = [
        abs(math.log(_axes_value(m, a, c, horizon, floor) / p))
        for c in cols
        for a, p in zip(axes, paper_row[c], strict=True)
        if p is not None
    ]
    return sum(vals) / len(vals)


def _cell_text(text: str) -> str:
    """Text for a Markdown table cell: its pipes (|δ2| in a reading's name) escaped."""
    return text.replace("|", "\\|")


def _cells(m: dict, axes: list[str], col: str) -> str:
    return " / ".join("never" if m["axes"][a][col] is None else _fmt(m["axes"][a][col]) for a in axes)


@dataclass
class Reading:
    label: str
    metrics: dict
    rollout: Any
    extra: dict


def run_readings(load, scen: str, controller: str, readings: dict, model=None) -> list[Reading]:
    """One closed-loop run of ``controller`` per reading (label -> overrides) of scenario ``scen``."""
    out = []
    for label, ov in readings.items():
        sc = load(scen, tuple(ov))
        ctrl = make_controller(controller, sc, model)
        r = run_controller(sc, ctrl)
        extra = {}
        if controller == "anftsm":  # the adaptive gains at the end and k|s(T)| (the residual k s balances)
            b = np.concatenate([ctrl.b0, ctrl.b1, ctrl.b2])
            extra = {"b_max": float(np.max(b)), "ks_end": np.abs(np.asarray(sc.controllers.anftsm.k) * r.rollout.s[-1]),
                     "varsigma": sc.controllers.anftsm.varsigma}  # fmt: skip
        out.append(Reading(label, r.metrics, r.rollout, extra))
    return out


def _gap_lines(paper_row: dict, r: Reading, axes: list[str], tol: float) -> list[str]:
    """One line per column and axis where reading r differs from the paper by more than tol, with its
    reason computed from the run (thresholds, error-weighted mean time, initial error)."""
    ro, m = r.rollout, r.metrics
    t, e = ro.t, np.abs(ro.pos_error)
    T = float(t[-1])
    lines = []
    for c in ("IAE", "ITAE", "Tp", "Tv"):
        for j, a in enumerate(axes):
            p, o = paper_row[c][j], m["axes"][a][c]
            if p is None or (o is not None and abs(o / p - 1) <= tol):
                continue
            rel = "never" if o is None else f"{_fmt(o)} ({100 * (o / p - 1):+.0f} %)"
            if c in ("Tp", "Tv") and not np.any(t >= p):
                why = f"the paper's {c} lies beyond this run's horizon of {T:g} s"
            elif c == "Tp":
                after = e[t >= p, j]
                why = (
                    f"on this run |δ1| stays below {_fmt(float(after.max()), 3)} after the paper's {p:g} s: "
                    f"the paper's Tp needs that position threshold (gpnft's: {_fmt(m['thresholds']['position'][j])})"
                )
            elif c == "Tv":
                ev = np.abs(ro.vel_error[t >= p, j])
                vt = _fmt(m["thresholds"]["velocity"][j])
                why = f"the paper's Tv needs a velocity threshold of {_fmt(float(ev.max()), 3)} on this run (gpnft's: {vt})"
            elif c == "ITAE":
                iae, itae, p_iae = m["axes"][a]["IAE"], o, paper_row["IAE"][j]
                cen, p_cen = itae / iae, p / p_iae
                tp = m["axes"][a]["Tp"] or 0.0
                eps = max(p - itae * p_iae / iae, 0.0) / ((T**2 - tp**2) / 2) if T > tp else float("nan")
                head = f"the error's mean time ITAE/IAE is {_fmt(cen, 3)} s here, {_fmt(p_cen, 3)} s in the paper"
                if p_cen > cen:
                    why = (
                        f"{head} (Tp {paper_row['Tp'][j]:g} s): the paper's error weighs later; a time origin "
                        f"{_fmt(p_cen - cen, 3)} s before the error's start, or a residual error of {_fmt(eps, 3)} from Tp "
                        f"to {T:g} s (this run's shape at the paper's IAE), would close it"
                    )
                else:
                    why = f"{head}: this run's error lingers longer than the paper's"
            else:
                e0 = float(e[0, j])
                ratio = o / e0 if o is not None and e0 > 0 else float("nan")
                why = f"|δ1(0)| = {_fmt(e0, 3)} here; IAE / |δ1(0)| = {_fmt(ratio, 3)} s"
                if r.extra.get("accel_limit"):  # bang-bang from rest: IAE >= e0 T / 2, T = 2 sqrt(e0 / A)
                    A = r.extra["accel_limit"][j]
                    floor_iae = _fmt(e0 * math.sqrt(e0 / A))
                    why += f"; from rest under |a| ≤ {_fmt(A, 3)} no approach has IAE below e0·sqrt(e0/A) = {floor_iae}"
                    if o is not None and p < o:
                        need = e0**3 / p**2  # the |a| whose bang-bang IAE is the paper's
                        mass = r.extra.get("mass")
                        why += f"; the paper's IAE needs |a| ≥ e0³/IAE² = {_fmt(need, 3)}" + (
                            f" ({_fmt(need * mass, 3)} N on {_fmt(mass)} kg)" if mass else ""
                        )
                if r.extra.get("b_max") is not None:
                    ks, top = _fmt(float(r.extra["ks_end"][j]), 3), _fmt(r.extra["varsigma"] + r.extra["b_max"], 3)
                    why += (
                        f"; k|s(T)| = {ks} against ς + b̂ ≤ {top}: the residual after C0 q' + g0 is balanced by k s,"
                        " not rejected by the switching term (the adaptive gains grow too slowly to take it over)"
                    )
            lines.append(f"  - {c} {a}: paper {_fmt(p)}, here {rel}; {why}.")
    return lines


def readings_section(
    title: str, paper_row: dict, readings: list[Reading], axes: list[str], tol: float
) -> tuple[str, Reading, float]:
    """A Markdown table of the readings with their distances to the paper's row, the closest named,
    and the remaining gaps' reasons."""
    horizon = float(readings[0].rollout.t[-1])
    floor = float(readings[0].rollout.dt)
    D = [distance(r.metrics, paper_row, axes, horizon, floor) for r in readings]
    k = int(np.argmin(D))
    L = [f"### {title}", "", "| reading | IAE | ITAE | Tp (s) | Tv (s) | max abs u | D |", "|---|---|---|---|---|---|---|"]
    L.append(
        "| paper | " + " | ".join(" / ".join(_fmt(v) for v in paper_row[c]) for c in ("IAE", "ITAE", "Tp", "Tv")) + " | – | 0 |"
    )
    for r, d in zip(readings, D, strict=True):
        cells = " | ".join(_cells(r.metrics, axes, c) for c in ("IAE", "ITAE", "Tp", "Tv", "max_abs_u"))
        L.append(f"| {_cell_text(r.label)}{' **(closest)**' if r is readings[k] else ''} | {cells} | {d:.3f} |")
    gaps = _gap_lines(paper_row, readings[k], axes, tol)
    agree = [
        f"{c} {a}" for c in ("IAE", "ITAE", "Tp", "Tv") for j, a in enumerate(axes)
        if paper_row[c][j] is not None and readings[k].metrics["axes"][a][c] is not None
        and abs(readings[k].metrics["axes"][a][c] / paper_row[c][j] - 1) <= tol
    ]  # fmt: skip
    spread = f" D over the readings: {min(D):.3f} to {max(D):.3f}." if len(D) > 1 else ""
    L += [
        "",
        f"Closest: {readings[k].label} (D = {D[k]:.3f}).{spread} Agrees within {100 * tol:g} %: {', '.join(agree) or 'nothing'}.",
    ]
    if gaps:
        L += ["Remaining gaps:", *gaps]
    return "\n".join(L) + "\n", readings[k], D[k]


def rendezvous_scan(
    load, models: dict, limits=SCAN_LIMITS, sets=SCAN_SETS, controllers=SCAN_CONTROLLERS, log=print
) -> list[dict]:
    """Every gain set × thrust limit × controller on the rendezvous; the GP of a set is trained once,
    at the set's own limit (``models[set]``), and reused at every limit."""
    rows = []
    for name in sets:
        for lim in limits:
            ov = (f"plant.actuator_limit=[{lim}, {lim}, {lim}]" if lim is not None else "plant.actuator_limit=null",)
            sc = load(name, ov)
            for c in controllers:
                r = run_controller(sc, make_controller(c, sc, models.get(name) if c == "gp-nfttsm" else None))
                rows.append({"set": name, "limit": lim, "controller": c, "metrics": r.metrics})
                log(f"   scan {name} {lim} N {c}: IAE {_cells(r.metrics, list(sc.axes), 'IAE')}")
    return rows


def scan_points(rows: list[dict], axes: list[str], horizon: float, floor: float) -> list[dict]:
    """Per (set, limit): the joint distance to Table 1 over every printed IAE, ITAE, Tp, Tv cell of
    the three controllers, each controller's distance, and the GP's IAE gain over u_wGPR per axis."""
    pts = {}
    for r in rows:
        pts.setdefault((r["set"], r["limit"]), {})[r["controller"]] = r["metrics"]
    out = []
    for (name, lim), ms in pts.items():
        per = {c: distance(m, TABLE1[c], axes, horizon, floor) for c, m in ms.items() if c in TABLE1}
        n = {c: sum(p is not None for col in ("IAE", "ITAE", "Tp", "Tv") for p in TABLE1[c][col]) for c in per}
        bad = sorted({m["status"] for m in ms.values() if m.get("status", "ok") != "ok"})
        joint = sum(per[c] * n[c] for c in per) / sum(n.values()) if not bad else math.inf  # a diverged run matches nothing
        gain = [1 - ms["gp-nfttsm"]["axes"][a]["IAE"] / ms["nfttsm"]["axes"][a]["IAE"] for a in axes]
        out.append({"set": name, "limit": lim, "metrics": ms, "D": joint, "D_per": per, "gain": gain, "status": bad})
    return out


def paper_gain(axes_n: int = 3) -> list[float]:
    return [1 - TABLE1["gp-nfttsm"]["IAE"][i] / TABLE1["nfttsm"]["IAE"][i] for i in range(axes_n)]


def scan_section(points: list[dict], axes: list[str]) -> tuple[str, dict]:
    """The scan's Markdown table and the point closest to Table 1."""
    lim = lambda x: "none" if x is None else f"{x:g}"  # noqa: E731
    L = [
        "| gain set | limit (N) | controller | IAE | ITAE | Tp (s) | Tv (s) | D (row) | GP gain over u_wGPR (IAE) | D (joint) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for p in points:
        for c, m in p["metrics"].items():
            gain = " / ".join(f"{100 * g:.1f} %" for g in p["gain"]) if c == "gp-nfttsm" else ""
            cells = " | ".join(_cells(m, axes, k) for k in ("IAE", "ITAE", "Tp", "Tv"))
            d = p["D_per"].get(c, float("nan"))
            status = m.get("status", "ok")
            if status != "ok":
                cells += f" ({status.split(':')[0]})"
            L.append(f"| {p['set']} | {lim(p['limit'])} | {PAPER_NAMES.get(c, c)} | {cells} | {d:.3f} | {gain} | {p['D']:.3f} |")
    best = min(points, key=lambda p: p["D"])
    ok = [p for p in points if not p["status"]]
    per_row = {c: min(ok, key=lambda p, c=c: p["D_per"][c]) for c in (ok[0]["D_per"] if ok else {})}
    pg = " / ".join(f"{100 * g:.1f} %" for g in paper_gain(len(axes)))
    L += [
        "",
        f"Closest to Table 1 jointly (D = mean |log(gpnft / paper)| over every printed IAE, ITAE, Tp and Tv cell of the "
        f"three controllers): gain set `{best['set']}` at {lim(best['limit'])} N (D = {best['D']:.3f}). The GP's IAE gain over "
        f"u_wGPR there: {' / '.join(f'{100 * g:.1f} %' for g in best['gain'])} (x / y / z); the paper's: {pg}. "
        f"Over all points the GP's IAE gain is at most {100 * max(g for p in ok for g in p['gain']):.1f} %. "
        "Closest point of each row alone: "
        + "; ".join(
            f"{PAPER_NAMES.get(c, c)} {p['set']} at {lim(p['limit'])} N (D = {p['D_per'][c]:.3f})" for c, p in per_row.items()
        )
        + (". A diverged run (status in the row) matches nothing (D = inf)." if any(p["status"] for p in points) else "."),
    ]
    return "\n".join(L) + "\n", best


def rows_summary(
    table: dict,
    default: dict[str, dict],
    closest: dict[str, tuple[str, dict, float]],
    axes: list[str],
    horizon: float,
    floor: float,
) -> str:
    """One block per controller row of a paper's table: the paper's row, gpnft's default, the closest reading."""
    L = ["| controller | source | IAE | ITAE | Tp (s) | Tv (s) | D |", "|---|---|---|---|---|---|---|"]
    for c, row in table.items():
        label = PAPER_NAMES.get(c, c)
        L.append(
            f"| {label} | paper | "
            + " | ".join(" / ".join(_fmt(v) for v in row[k]) for k in ("IAE", "ITAE", "Tp", "Tv"))
            + " | 0 |"
        )
        if c in default:
            m = default[c]
            L.append(
                f"| {label} | gpnft default | "
                + " | ".join(_cells(m, axes, k) for k in ("IAE", "ITAE", "Tp", "Tv"))
                + f" | {distance(m, row, axes, horizon, floor):.3f} |"
            )
        if c in closest:
            name, m, d = closest[c]
            L.append(
                f"| {label} | closest: {_cell_text(name)} | "
                + " | ".join(_cells(m, axes, k) for k in ("IAE", "ITAE", "Tp", "Tv"))
                + f" | {d:.3f} |"
            )
    return "\n".join(L) + "\n"


def readings_report(results: dict, scenarios: dict, models: dict, load, stages: Stages, out: Path, log, progress_factory) -> str:
    """The report's section on the readings tried (arm: (25)'s initial state, (41)'s factor, gains and
    limits, (42)'s adaptive laws) and the rendezvous' thrust-limit scan with both gain sets; for every
    row of Tables 1 and 2 the paper's numbers, gpnft's default, the closest reading and its gaps."""
    arm_axes, rdv_axes = list(scenarios["arm"].axes), list(scenarios["rendezvous"].axes)
    tol = AGREE_TOL
    secs, closest2 = [], {}
    for key, ctrl, table, model in (
        ("gp-nfttsm", "gp-nfttsm", READINGS_25, models["arm"]),
        ("eso-ntsm", "eso-ntsm", READINGS_41, None),
        ("anftsm", "anftsm", READINGS_42, None),
    ):
        rs = stages.run(
            f"arm: readings of {PAPER_NAMES[key]}", lambda c=ctrl, t=table, m=model: run_readings(load, "arm", c, t, m)
        )
        text, best, d = readings_section(f"{PAPER_NAMES[key]}, Table 2", TABLE2[key], rs, arm_axes, tol)
        secs.append(text)
        closest2[key] = (best.label, best.metrics, d)
    scan_models = {SCAN_SETS[0]: models["rendezvous"]}
    for name in SCAN_SETS[1:]:
        scan_models[name] = _pipeline(load(name), out, stages, log, progress_factory)
    rows = stages.run("rendezvous: thrust-limit scan", lambda: rendezvous_scan(load, scan_models, log=log))
    sc = scenarios["rendezvous"]
    horizon, floor = sc.simulation.duration, sc.simulation.dt
    points = scan_points(rows, rdv_axes, horizon, floor)
    scan_text, best = scan_section(points, rdv_axes)
    lim = best["limit"]
    ov = (f"plant.actuator_limit=[{lim}, {lim}, {lim}]" if lim is not None else "plant.actuator_limit=null",)
    bsc = load(best["set"], ov)
    mass = bsc.plant.truth.get("mass")
    gaps1, closest1 = [], {}
    for c in SCAN_CONTROLLERS:
        r = run_controller(bsc, make_controller(c, bsc, scan_models[best["set"]] if c == "gp-nfttsm" else None))
        extra = (
            {"accel_limit": [v / mass for v in bsc.plant.actuator_limit], "mass": mass}
            if bsc.plant.actuator_limit and mass
            else {}
        )
        reading = Reading(f"{best['set']}, {'no limit' if lim is None else f'{lim:g} N'}", r.metrics, r.rollout, extra)
        d = distance(r.metrics, TABLE1[c], rdv_axes, horizon, floor)
        closest1[c] = (reading.label, r.metrics, d)
        g = _gap_lines(TABLE1[c], reading, rdv_axes, tol)
        gaps1 += [f"- {PAPER_NAMES[c]} at the closest point: " + (f"{len(g)} gap(s)" if g else "agrees within the tolerance"), *g]
    arm_h, arm_f = scenarios["arm"].simulation.duration, scenarios["arm"].simulation.dt
    limits = ", ".join("none" if x is None else f"{x:g} N" for x in SCAN_LIMITS)
    L = [
        "## Readings tried and the closest reproduction",
        "",
        f'D = mean |log(gpnft / paper)| over the paper\'s printed IAE, ITAE, Tp and Tv cells of a row ("never" counts as the '
        f"horizon); a cell agrees when it is within {100 * tol:g} % of the paper's. The readings are documented in "
        "docs/theory.md (#baseline-41, #baseline-42, #rendezvous); every number below comes from this run.",
        "",
        "### Every row of Tables 1 and 2",
        "",
        "Table 2 (arm, j1 / j2):",
        "",
        rows_summary(TABLE2, results["arm"], closest2, arm_axes, arm_h, arm_f),
        "Table 1 (rendezvous, x / y / z; the closest point of the thrust-limit scan below):",
        "",
        rows_summary(TABLE1, results["rendezvous"], closest1, rdv_axes, horizon, floor),
        *secs,
        "### Rendezvous: thrust limit × gain set (Table 1)",
        "",
        f"The GP of each gain set is collected and trained once at the set's own limit and reused at every limit "
        f"(Algorithm 1's rollouts depend on the limit). Limits: {limits}.",
        "",
        scan_text,
        "Remaining gaps at the closest point:",
        "",
        *gaps1,
        "",
    ]
    return "\n".join(L)
