"""The zoo benchmark: collect -> train -> compare on every published arm model of ``benchmarks/zoo/``.

Each model gets a scenario derived from ``configs/arm7.yaml`` (written by this script): the model file as
published, the arm's hinge joints controlled (a gripper held), arm7's PID gains cut or extended to the
model's n joints (the first joints' values for the first half, the wrist values for the rest), 0.5 N m
sinusoidal disturbances on the first half of the joints and 0.1 N m on the wrists, q_d = q0 + 0.15 +
0.3 sin(w_i t) from the model's 'home' keyframe (else qpos0) with distinct w_i, clipped into every joint's
range, and a nominal with every mass and inertia x 0.8 (damping and friction loss dropped, armature kept:
docs/your-own-robot.md, "Armature"). The rest is arm7's: the online GP on the offline prior, its
collect settings, gains and thresholds.

Per model and joint it prints and writes |e(T)| of GP-NFTTSM (rad), its IAE against u_wGPR's (the
``nfttsm`` controller, rad s), the offline GP's |e(T)| (``gp.online=false``), the train time (s, wall
time of ``gpnft train``) and the controller's p99 latency in the loop (µs, ``metrics.json`` timing), and
the issue-26 floor: |e(T)| <= 1e-3 rad on every joint and GP IAE < u_wGPR IAE (and |e(T)| <= 2e-4 rad
on the last wrist of ``ur5e_robosuite``).

Every step is the ``gpnft`` CLI in a subprocess whose PYTHONPATH names the code under test, so
``--baseline REV`` runs the same models with git revision REV (checked out into a temporary
``git worktree``, removed at the end; its scenarios are derived from *its* ``configs/arm7.yaml``, i.e. each
code at its own shipped defaults, so a field the old code does not know cannot break it; ``--same-scenarios``
runs it on this code's scenarios instead) and prints both side by side with ratios (after / before).
Train time is the wall time of the ``gpnft train`` process (start-up included); p99 is measured with
whatever else runs on the machine (``--jobs 1`` keeps the benchmark itself from adding to it).

    python benchmarks/zoo.py --out runs/zoo
    python benchmarks/zoo.py --models ur5e_robosuite,unitree_z1 --duration 5 --set gp.size=100
    python benchmarks/zoo.py --baseline 46b1828 --jobs 2

Outputs in ``--out``: zoo.md, zoo.csv, scenarios/*.yaml (the derived scenarios). Nothing is written
there until every run has finished; Ctrl-C exits 130 and leaves no file behind.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
ZOO = Path(__file__).resolve().parent / "zoo"
E_T_FLOOR = 1e-3  # rad, |e(T)| on every joint (issue 26, "done when")
E_T_FLOOR_STRICT = {("ur5e_robosuite", "wrist_3_joint"): 2e-4}  # rad, the armature-free light wrist
RANGE_MARGIN = 0.05  # rad kept between q_d (or q0) and a joint's limit
AMPLITUDE = 0.3  # rad, of q_d's sinusoid (less where a range is narrower)
OFFSET = 0.15  # rad, q_d(0) - q0 before clipping
BIG_TORQUE, WRIST_TORQUE = 0.5, 0.1  # N m, disturbance amplitudes on the first half / the wrists


def zoo_models() -> list[str]:
    """Names of the zoo's MJCF files (benchmarks/zoo/*.xml, without the suffix), sorted."""
    return sorted(p.stem for p in ZOO.glob("*.xml"))


# --------------------------------------------------------------------------------------------- scenarios


@dataclass(frozen=True)
class ArmJoints:
    """The controlled joints of a zoo model: names, start q0 (rad) and ranges (rad; None if unlimited)."""

    names: list[str]
    q0: list[float]
    ranges: list[tuple[float, float] | None]
    all_driven: bool  # True when these are all the model's joints (no plant.joints needed)


def arm_joints(path: Path) -> ArmJoints:
    """Hinge joints driven by an actuator of their own (a joint transmission), in DoF order; q0 from
    the keyframe 'home' if present, else qpos0."""
    m = mujoco.MjModel.from_xml_path(str(path))
    driven = {int(m.actuator_trnid[a, 0]) for a in range(m.nu) if m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT}
    key = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "home")
    qpos = m.key_qpos[key] if key >= 0 else m.qpos0
    names, q0, ranges = [], [], []
    for j in range(m.njnt):
        if j in driven and m.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE:
            names.append(mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j))
            q0.append(float(qpos[m.jnt_qposadr[j]]))
            ranges.append((float(m.jnt_range[j, 0]), float(m.jnt_range[j, 1])) if m.jnt_limited[j] else None)
    return ArmJoints(names, q0, ranges, len(names) == m.njnt)


def start_inside(q0: float, rng: tuple[float, float] | None) -> float:
    """q0 (rad) moved at least RANGE_MARGIN inside the joint's range (unchanged if unlimited)."""
    if rng is None:
        return q0
    return float(np.clip(q0, rng[0] + RANGE_MARGIN, rng[1] - RANGE_MARGIN))


def reference_terms(q0: float, rng: tuple[float, float] | None) -> tuple[float, float]:
    """Centre and amplitude (rad) of q_d = c + a sin(w t): c = q0 + OFFSET, a = AMPLITUDE, both
    reduced so that q_d stays RANGE_MARGIN inside the joint's range."""
    c, a = q0 + OFFSET, AMPLITUDE
    if rng is None:
        return c, a
    lo, hi = rng[0] + RANGE_MARGIN, rng[1] - RANGE_MARGIN
    a = min(a, max(0.0, (hi - lo) / 2))
    return float(np.clip(c, lo + a, hi - a)), a


def disturbance_terms(n: int) -> list[str]:
    """u_d(t) per joint (N m): 0.5 N m sinusoids on the first half of the joints, 0.1 N m on the rest."""
    big = (n + 1) // 2
    out = []
    for i in range(n):
        amp = BIG_TORQUE if i < big else WRIST_TORQUE
        first = f"{amp:g}*sin(t)" if i % 2 == 0 else f"{amp:g}*cos(2*t)"
        out.append(f"{first} + {amp / 2:g}*sin(pi*t)")
    return out


def cut_gains(vec, n: int) -> list[float] | float:
    """arm7's per-joint gain vector for n joints: its first value on the first half, its last on the rest."""
    if not isinstance(vec, list):
        return vec
    big = (n + 1) // 2
    return [float(vec[0]) if i < big else float(vec[-1]) for i in range(n)]


def derive_scenario(arm7: dict, name: str, model_path: Path) -> dict:
    """The zoo scenario of one model from arm7.yaml's content (a dict, not modified)."""
    j = arm_joints(model_path)
    n = len(j.names)
    sc = json.loads(json.dumps(arm7))  # a deep copy of plain YAML data
    sc["name"] = f"zoo_{name}"
    sc["description"] = f"zoo: {name} ({model_path.name}) under arm7's scenario, nominal masses x 0.8"
    plant = sc["plant"]
    plant["model"] = str(model_path)
    if not j.all_driven:
        plant["joints"] = list(j.names)
    plant["nominal"] = {"mass_scale": 0.8, "keep_damping": False, "keep_frictionloss": False, "keep_armature": True}
    q0 = [start_inside(q, r) for q, r in zip(j.q0, j.ranges, strict=True)]
    if q0 != j.q0:
        sc["simulation"]["q0"] = q0
    terms = [reference_terms(q, r) for q, r in zip(q0, j.ranges, strict=True)]
    sc["reference"] = [f"{c:.6g} + {a:.6g}*sin({0.6 + 0.1 * i:.1f}*t)" for i, (c, a) in enumerate(terms)]
    sc["disturbance"] = disturbance_terms(n)
    pid = sc["controllers"]["pid"]
    for k in ("kp", "ki", "kd"):
        pid[k] = cut_gains(pid[k], n)
    return sc


# --------------------------------------------------------------------------------------------- running


@dataclass
class ModelResult:
    """One model's figures: per joint |e(T)| (rad) and IAE (rad s) of each run; train time (s); p99 (µs)."""

    name: str
    joints: list[str] = field(default_factory=list)
    e_gp: list[float] = field(default_factory=list)
    iae_gp: list[float] = field(default_factory=list)
    iae_nfttsm: list[float] = field(default_factory=list)
    e_offline: list[float] = field(default_factory=list)
    train_s: float = math.nan
    p50_us: float = math.nan
    p99_us: float = math.nan
    p99_offline_us: float = math.nan
    error: str | None = None

    def passes(self) -> list[bool]:
        """Per joint: the issue-26 floor (|e(T)| bound and GP IAE < u_wGPR IAE)."""
        out = []
        for j, e, a, b in zip(self.joints, self.e_gp, self.iae_gp, self.iae_nfttsm, strict=True):
            bound = E_T_FLOOR_STRICT.get((self.name, j), E_T_FLOOR)
            out.append(bool(e <= bound and a < b))
        return out


class Runner:
    """Runs ``gpnft`` commands with one code tree on PYTHONPATH, each in its own subprocess."""

    def __init__(self, tree: Path, work: Path, overrides: list[str], duration: float | None, log):
        self.tree, self.work, self.overrides, self.duration, self.log = tree, work, overrides, duration, log
        self.live: set[subprocess.Popen] = set()
        self.stopped = threading.Event()

    def gpnft(self, *args: str) -> float:
        """One CLI command (quiet); returns its wall time (s); raises RuntimeError with its last error line,
        KeyboardInterrupt once :meth:`stop` was called."""
        if self.stopped.is_set():
            raise KeyboardInterrupt
        env = dict(os.environ, PYTHONPATH=str(self.tree))
        t0 = time.perf_counter()
        # cwd = the tree: `python -m` puts the working directory before PYTHONPATH on sys.path, so a gpnft/ folder
        # where the script was started (another checkout) would otherwise be imported instead of the tree's
        proc = subprocess.Popen([sys.executable, "-m", "gpnft", *args], env=env, text=True, cwd=self.tree,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        self.live.add(proc)
        try:
            out, err = proc.communicate()
        finally:
            self.live.discard(proc)
        wall = time.perf_counter() - t0
        if self.stopped.is_set() or proc.returncode in (130, -signal.SIGINT):
            raise KeyboardInterrupt
        if proc.returncode != 0:
            lines = [ln for ln in (err + out).splitlines() if ln.strip()]
            raise RuntimeError(lines[-1] if lines else f"exit {proc.returncode}")
        return wall

    def stop(self) -> None:
        """Ctrl-C: start no more commands; SIGINT to the running ones (each removes its own temporary files)."""
        self.stopped.set()
        for proc in list(self.live):
            proc.send_signal(signal.SIGINT)
        for proc in list(self.live):
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()

    def sets(self) -> list[str]:
        """--set flags for every scenario (this script's --set options, then --duration)."""
        extra = [f"simulation.duration={self.duration:g}"] if self.duration else []
        return [x for o in [*self.overrides, *extra] for x in ("--set", o)]

    def model(self, name: str, scenario: Path) -> ModelResult:
        """collect -> train -> compare (GP-NFTTSM online and u_wGPR) -> GP-NFTTSM offline, on one scenario."""
        d = self.work / name
        d.mkdir(parents=True, exist_ok=True)
        res = ModelResult(name)
        try:
            self.log(f"{name}: collect")
            self.gpnft("collect", str(scenario), "-o", str(d / "data.npz"), "-q", *self.sets())
            self.log(f"{name}: train")
            res.train_s = self.gpnft("train", str(d / "data.npz"), "-o", str(d / "model.npz"))
            self.log(f"{name}: compare gp-nfttsm, nfttsm")
            cmp = ["compare", str(scenario), "-m", str(d / "model.npz"), "--no-record", "-q", *self.sets()]
            self.gpnft(*cmp, "--controllers", "gp-nfttsm,nfttsm", "-o", str(d / "online"))
            self.log(f"{name}: offline gp-nfttsm")
            self.gpnft(*cmp, "--controllers", "gp-nfttsm", "-o", str(d / "offline"), "--set", "gp.online=false")
        except RuntimeError as exc:
            res.error = str(exc)
            self.log(f"{name}: failed: {exc}")
            return res
        runs = (("online", "gp-nfttsm"), ("online", "nfttsm"), ("offline", "gp-nfttsm"))
        gp, nf, off = (_metrics(d / sub / c) for sub, c in runs)
        res.joints = list(gp["axes"])
        res.e_gp = [_num(gp["axes"][j]["e_ss"]) for j in res.joints]
        res.iae_gp = [_num(gp["axes"][j]["IAE"]) for j in res.joints]
        res.iae_nfttsm = [_num(nf["axes"][j]["IAE"]) for j in res.joints]
        res.e_offline = [_num(off["axes"][j]["e_ss"]) for j in res.joints]
        res.p50_us, res.p99_us, res.p99_offline_us = _p99(gp, "p50"), _p99(gp), _p99(off)
        self.log(f"{name}: done, max |e(T)| {max(res.e_gp):.3g} rad, floor {'met' if all(res.passes()) else 'missed'}")
        return res


def _metrics(folder: Path) -> dict:
    """metrics.json of one controller's run."""
    return json.loads((folder / "metrics.json").read_text())


def _num(x) -> float:
    """A metrics number (null for a diverged run) as a float."""
    return math.nan if x is None else float(x)


def _p99(metrics: dict, key: str = "p99") -> float:
    """The controller's p99 (or ``key``) time per step (µs), NaN when not timed."""
    us = (metrics.get("timing") or {}).get("controller_us")
    return math.nan if not us else float(us[key])


BREAKAWAY_MARGIN = 1.5  # K_c = K_max = this x the break-away gain: H(q) moves by tens of % along the path


def breakaway_gains(sc: dict) -> dict:
    """``sc`` with law (25)'s K_c and K_max raised, on every joint the stiction check names (gpnft/plants/stiction.py),
    to BREAKAWAY_MARGIN x the gain that breaks the friction loss the nominal lacks; the rest unchanged."""
    from gpnft import api
    from gpnft.plants.stiction import StictionCheck

    scenario = api.scenario_from_dict(sc, "<zoo>")
    plant = api.build_plant(scenario)
    law = scenario.controllers.nfttsm
    check = StictionCheck.of(list(scenario.axes), plant.model, plant.nominal.frictionloss, plant.nominal.model,
                             scenario.simulation.q0, law.K_max)  # fmt: skip
    n = len(scenario.axes)
    k_c = [float(v) for v in np.broadcast_to(law.K_c, (n,))]
    k_max = [float(v) for v in np.broadcast_to(law.K_max, (n,))]
    for i in check.outliers():
        k_c[i] = k_max[i] = float(f"{BREAKAWAY_MARGIN * check.breakaway[i]:.3g}")
    out = json.loads(json.dumps(sc))
    out["controllers"]["nfttsm"].update(K_c=k_c, K_max=k_max)
    return out


def write_scenarios(tree: Path, names: list[str], folder: Path, breakaway: bool = False) -> dict[str, Path]:
    """Each model's scenario derived from ``tree``'s configs/arm7.yaml, written into ``folder``; with ``breakaway``,
    law (25)'s gains raised where friction loss the nominal lacks needs it (:func:`breakaway_gains`)."""
    arm7 = yaml.safe_load((tree / "configs" / "arm7.yaml").read_text())
    folder.mkdir(parents=True, exist_ok=True)
    out = {}
    for name in names:
        path = folder / f"{name}.yaml"
        sc = derive_scenario(arm7, name, ZOO / f"{name}.xml")
        if breakaway:
            sc = breakaway_gains(sc)
        path.write_text(yaml.safe_dump(sc, sort_keys=False))
        out[name] = path
    return out


def run_zoo(tree: Path, names: list[str], work: Path, args, log, config_tree: Path | None = None):
    """Every model with the code in ``tree``, its scenarios derived from ``config_tree``'s arm7.yaml (default:
    ``tree``'s); returns the scenario files and the :class:`ModelResult` list, in ``names``' order."""
    scenarios = write_scenarios(config_tree or tree, names, work / "scenarios", args.breakaway_gains)
    runner = Runner(tree, work / "runs", args.set or [], args.duration, log)
    pool = ThreadPoolExecutor(max_workers=args.jobs)
    try:
        futures = [pool.submit(runner.model, n, scenarios[n]) for n in names]
        results = [f.result() for f in futures]
    except KeyboardInterrupt:
        runner.stop()
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown()
    return scenarios, results


# --------------------------------------------------------------------------------------------- tables


def _g(x: float, fmt: str = ".3g") -> str:
    """A number for a table cell ('-' for NaN)."""
    return "-" if not math.isfinite(x) else format(x, fmt)


def rows(results: list[ModelResult]) -> list[dict]:
    """One row per model and joint (a failed model: one row with its error)."""
    out = []
    for r in results:
        if r.error:
            out.append({"model": r.name, "joint": "-", "error": r.error})
            continue
        for i, (j, ok) in enumerate(zip(r.joints, r.passes(), strict=True)):
            out.append({
                "model": r.name, "joint": j, "e_T_gp": r.e_gp[i], "IAE_gp": r.iae_gp[i], "IAE_u_wGPR": r.iae_nfttsm[i],
                "IAE_ratio": r.iae_gp[i] / r.iae_nfttsm[i] if r.iae_nfttsm[i] else math.nan,
                "e_T_offline": r.e_offline[i], "train_s": r.train_s, "p50_us": r.p50_us, "p99_us": r.p99_us,
                "p99_offline_us": r.p99_offline_us, "floor": "met" if ok else "MISSED",
            })
    return out


def markdown(results: list[ModelResult], title: str) -> str:
    """The zoo table of one code tree."""
    lines = [f"## {title}", "",
             "| model | joint | abs e(T) GP-NFTTSM (rad) | IAE GP / u_wGPR (rad s) | abs e(T) offline GP | train (s) "
             "| p99 online / offline (µs) | floor |", "|---|---|---|---|---|---|---|---|"]
    for r in rows(results):
        if "error" in r:
            lines.append(f"| {r['model']} | - | failed: {r['error']} | | | | | |")
            continue
        lines.append(
            f"| {r['model']} | {r['joint']} | {_g(r['e_T_gp'])} | {_g(r['IAE_gp'], '.4g')} / {_g(r['IAE_u_wGPR'], '.4g')} "
            f"| {_g(r['e_T_offline'])} | {_g(r['train_s'], '.1f')} | {_g(r['p99_us'], '.0f')} / "
            f"{_g(r['p99_offline_us'], '.0f')} | {r['floor']} |")
    ok = [r for r in results if not r.error and all(r.passes())]
    lines += ["", f"floor met on {len(ok)} of {len(results)} models: " + (", ".join(r.name for r in ok) or "none"), ""]
    return "\n".join(lines)


def side_by_side(before: list[ModelResult], after: list[ModelResult]) -> str:
    """Before/after per model and joint, with ratios after / before (|e(T)|, IAE, train time, p99)."""
    lines = ["## before / after (ratio = after / before)", "",
             "| model | joint | abs e(T) before → after (ratio) | IAE GP before → after (ratio) | train s before → after "
             "(ratio) | p99 µs before → after (ratio) | floor before / after |", "|---|---|---|---|---|---|---|"]
    for b, a in zip(before, after, strict=True):
        if b.error or a.error:
            lines.append(f"| {a.name} | - | before: {b.error or 'ok'}; after: {a.error or 'ok'} | | | | |")
            continue
        pb, pa = b.passes(), a.passes()
        for i, j in enumerate(a.joints):
            k = b.joints.index(j) if j in b.joints else None
            if k is None:
                continue
            lines.append(
                f"| {a.name} | {j} | {_ratio(b.e_gp[k], a.e_gp[i])} | {_ratio(b.iae_gp[k], a.iae_gp[i], '.4g')} | "
                f"{_ratio(b.train_s, a.train_s, '.1f')} | {_ratio(b.p99_us, a.p99_us, '.0f')} | "
                f"{'met' if pb[k] else 'MISSED'} / {'met' if pa[i] else 'MISSED'} |")
    return "\n".join(lines) + "\n"


def _ratio(before: float, after: float, fmt: str = ".3g") -> str:
    """'before → after (ratio)' for a table cell."""
    r = after / before if before and math.isfinite(before) and math.isfinite(after) else math.nan
    return f"{_g(before, fmt)} → {_g(after, fmt)} ({_g(r, '.2f')})"


def csv_text(sections: list[tuple[str, list[ModelResult]]]) -> str:
    """All rows of every code tree (column 'code': 'after' or 'before <rev>')."""
    buf = io.StringIO()
    cols = ["code", "model", "joint", "e_T_gp", "IAE_gp", "IAE_u_wGPR", "IAE_ratio", "e_T_offline", "train_s",
            "p50_us", "p99_us", "p99_offline_us", "floor", "error"]
    w = csv.DictWriter(buf, fieldnames=cols, lineterminator="\n")
    w.writeheader()
    for code, results in sections:
        for r in rows(results):
            w.writerow({"code": code, **{k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()}})
    return buf.getvalue()


# --------------------------------------------------------------------------------------------- main


def baseline_tree(rev: str, parent: Path) -> Path:
    """Check out ``rev`` into a temporary git worktree under ``parent`` (detached); returns its path."""
    path = parent / "baseline"
    proc = subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(path), rev],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"error: --baseline: cannot check out {rev!r}: {proc.stderr.strip().splitlines()[-1:]}")
    return path


def remove_tree(path: Path) -> None:
    """Remove a worktree made by :func:`baseline_tree` (and git's record of it)."""
    subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(path)], capture_output=True)
    subprocess.run(["git", "-C", str(ROOT), "worktree", "prune"], capture_output=True)


def parse(argv: list[str] | None) -> argparse.Namespace:
    """Command-line options."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=Path("runs/zoo"), help="output folder (default runs/zoo)")
    p.add_argument("--models", default=None, help=f"comma-separated subset of: {', '.join(zoo_models())}")
    p.add_argument("--duration", type=float, default=None, help="simulation.duration of every run, collect included (s)")
    p.add_argument("--set", action="append", metavar="FIELD=VALUE", help="override for every scenario (repeatable)")
    p.add_argument("--jobs", type=int, default=1, help="models run in parallel (default 1: no load of its own on p99)")
    p.add_argument("--baseline", metavar="REV", default=None, help="also run git revision REV; print both")
    p.add_argument("--same-scenarios", action="store_true",
                   help="with --baseline: run REV on this code's scenarios (default: derived from REV's arm7.yaml)")
    p.add_argument("--breakaway-gains", action="store_true",
                   help="raise law (25)'s K_c and K_max where friction loss the nominal lacks needs it (docs/your-own-robot.md)")
    p.add_argument("--keep-work", action="store_true", help="keep datasets, models and runs in OUT/work")
    args = p.parse_args(argv)
    known = zoo_models()
    args.names = known if not args.models else [m.strip() for m in args.models.split(",") if m.strip()]
    bad = [m for m in args.names if m not in known]
    if bad:
        p.error(f"--models: unknown {', '.join(bad)} (allowed: {', '.join(known)})")
    if args.jobs < 1:
        p.error("--jobs: must be >= 1")
    return args


def main(argv: list[str] | None = None) -> int:
    """Run the zoo (and the baseline), then write OUT/zoo.md, OUT/zoo.csv, OUT/scenarios/."""
    args = parse(argv)
    signal.signal(signal.SIGINT, signal.default_int_handler)  # also when started in the background (SIG_IGN)
    t0 = time.perf_counter()

    def log(text: str) -> None:
        print(f"[{time.perf_counter() - t0:6.0f} s] {text}", flush=True)

    tmp = Path(tempfile.mkdtemp(prefix="gpnft-zoo-"))
    base = None
    try:
        sections = []
        if args.baseline:
            base = baseline_tree(args.baseline, tmp)
            log(f"baseline {args.baseline}: {len(args.names)} models with {base}")
            config = ROOT if args.same_scenarios else base
            _, before = run_zoo(base, args.names, tmp / "before", args, lambda s: log(f"before: {s}"), config)
            sections.append((f"before {args.baseline}", before))
        log(f"{len(args.names)} models with {ROOT}")
        scenarios, after = run_zoo(ROOT, args.names, tmp / "after", args, log)
        sections.insert(0, ("after", after))
        md = [f"# zoo: {len(args.names)} published arm models, collect -> train -> compare", "",
              f"command: `python benchmarks/zoo.py {' '.join(sys.argv[1:] if argv is None else argv)}`; "
              f"wall time {time.perf_counter() - t0:.0f} s; floor: abs e(T) <= {E_T_FLOOR:g} rad every joint and "
              "GP IAE < u_wGPR IAE (<= 2e-4 rad on ur5e_robosuite's last wrist)", "",
              markdown(after, "this code")]
        if args.baseline:
            md += [markdown(before, f"baseline {args.baseline}"), side_by_side(before, after)]
        text = "\n".join(md)
        print(text)
        publish(args.out, text, csv_text(sections), scenarios, tmp if args.keep_work else None)
        print(f"wrote {args.out / 'zoo.md'}, {args.out / 'zoo.csv'}, {args.out / 'scenarios'}/"
              + (f", {args.out / 'work'}/" if args.keep_work else ""))
        return 0
    except KeyboardInterrupt:
        print("interrupted (Ctrl-C): nothing written", file=sys.stderr)
        return 130
    finally:
        if base is not None:
            remove_tree(base)
        shutil.rmtree(tmp, ignore_errors=True)


def publish(out: Path, md: str, csv_body: str, scenarios: dict[str, Path], work: Path | None) -> None:
    """Write the outputs into ``out`` (each file under a .part name, then renamed)."""
    out.mkdir(parents=True, exist_ok=True)
    for name, body in (("zoo.md", md), ("zoo.csv", csv_body)):
        part = out / f"{name}.part"
        part.write_text(body)
        part.replace(out / name)
    sc = out / "scenarios"
    sc.mkdir(exist_ok=True)
    for name, path in scenarios.items():
        shutil.copyfile(path, sc / f"{name}.yaml")
    if work is not None:
        shutil.rmtree(out / "work", ignore_errors=True)
        shutil.copytree(work, out / "work", ignore=shutil.ignore_patterns("baseline"))


if __name__ == "__main__":
    sys.exit(main())
