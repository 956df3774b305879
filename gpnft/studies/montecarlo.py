"""Monte Carlo studies over model mismatch: draw, collect -> train -> run every controller, per sample.

Sample ``s`` (its seed) draws every ``montecarlo.draw`` entry from ``numpy.random.default_rng(s)``,
turning them into ``field=value`` overrides; on that scenario it collects GP data (Algorithm 1)
and trains the GP exactly as ``gpnft collect`` and ``gpnft train`` would (when a GP controller is
asked for), then runs every controller as ``gpnft run`` would. The task is a pure function of
(config text, overrides, seed, controllers), so it gives the same numbers in this process, on a
local cluster or on a remote one (gpnft/studies/engine.py).

Results go to ``OUT/results.csv`` as samples complete, one row per sample, controller and axis,
each sample's rows in a single append, so an interrupted study keeps only whole samples and
``--resume`` skips them. A sample that fails (a bad draw, a failed data collection, an
exception) is recorded with its stage and reason, and the study goes on.
"""

from __future__ import annotations

import csv
import importlib.util
import io
import json
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

from ..config import Scenario
from ..config.distributions import draw_overrides, flatten
from ..errors import ConfigError, GpnftError, Interrupted, describe_exception
from ..files import write_json, write_text
from .montecarlo_plan import METRICS, PILOT, RESULTS, STUDY, Study, needs_model, plan
from .scenario_text import ConfigText

# ----------------------------------------------------------------------------- the task


def _silent(*_args, **_kwargs) -> None:
    return None


def _train_as_cli(ds):
    """``gpnft train DATA`` with its defaults: every option the dataset carries (gp_defaults), seed 0."""
    from ..gp.exact import train_gp

    warm = ds.meta.get("gp_warm_start")  # the collection's last intermediate GP (or the pilot): as gpnft train
    return train_gp(ds.X, ds.Y, ds.meta, seed=0, log=_silent, warm_start=warm, **ds.meta.get("gp_defaults", {}))


def pilot_model(config_text: str, overrides: list[str], controllers: list[str]):
    """``montecarlo.warm_start: pilot``: a GP trained (cold) on round 1 of the undrawn scenario, whose
    hyperparameters every sample's first training starts from; None when no controller needs a GP or
    the study asks for cold starts."""
    from ..sim.collect import collect, train_intermediate

    sc = ConfigText(config_text).load(overrides)
    if sc.montecarlo.warm_start != "pilot" or not any(needs_model(c, sc) for c in controllers):
        return None
    ds = collect(sc, sc.collect.samples, sc.collect.strategy, sc.collect.seed, rounds=1, log=_silent)
    return train_intermediate(sc, ds, 0, _silent)


def _run(sc: Scenario, name: str, model) -> dict:
    from ..sim.runner import make_controller, run_controller

    t0 = time.perf_counter()
    try:
        res = run_controller(sc, make_controller(name, sc, model))
    except Exception as exc:  # any failure of one run is that run's result
        reason = describe_exception(exc)
        return {"controller": name, "status": "failed", "reason": reason, "axes": {}, "run_s": time.perf_counter() - t0}
    ok = res.rollout.ok
    return {
        "controller": name,
        "status": "ok" if ok else "diverged",
        "reason": "" if ok else res.rollout.status,
        "axes": res.metrics["axes"],
        "run_s": time.perf_counter() - t0,
    }


def run_sample(
    config_text: str, overrides: list[str], seed: int, controllers: list[str], warm_start: list[dict] | None = None
) -> dict:
    """One sample's whole pipeline; never raises for a problem of the sample itself. ``warm_start``: where
    its first GP training starts (:func:`pilot_model`'s hyperparameters), else the cold start.

    Returns ``{"seed", "draws": [field=value...], "error": "stage: reason" | None,
    "collect_s", "train_s", "sample_s", "runs": [{"controller", "status", "reason", "axes", "run_s"}]}``.
    """
    from ..sim.collect import collect

    t0 = time.perf_counter()
    out: dict = {"seed": seed, "draws": [], "error": None, "collect_s": None, "train_s": None, "runs": []}
    ct = ConfigText(config_text)
    stage = "draw"
    try:
        base = ct.load(overrides)
        out["draws"] = draw_overrides(base, flatten(base.montecarlo.draw), seed)
        stage = "config"
        sc = ct.load([*overrides, *out["draws"]])
        model = None
        if any(needs_model(c, sc) for c in controllers):
            stage = "collect"
            t1 = time.perf_counter()
            ds = collect(sc, sc.collect.samples, sc.collect.strategy, sc.collect.seed, log=_silent, warm_start=warm_start)
            out["collect_s"] = time.perf_counter() - t1
            stage = "train"
            t1 = time.perf_counter()
            model = _train_as_cli(ds)  # in memory: what gpnft run -m would load from its file, bit for bit
            out["train_s"] = time.perf_counter() - t1
        stage = "run"
        out["runs"] = [_run(sc, name, model) for name in controllers]
    except Exception as exc:  # a bad draw, a failed collection or training: the sample's result
        out["error"] = f"{stage}: {describe_exception(exc)}"
    out["sample_s"] = time.perf_counter() - t0
    return out


# ----------------------------------------------------------------------------- rows and files


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v)
    return str(v)


def sample_rows(result: dict, controllers: list[str], axes: list[str], targets: list[str]) -> list[dict]:
    """One row per controller and axis; a failed sample gives rows with status 'failed'."""
    draws = dict(d.split("=", 1) for d in result["draws"])
    common = {
        "seed": result["seed"],
        "collect_s": result["collect_s"],
        "train_s": result["train_s"],
        "sample_s": result["sample_s"],
        **{f"set:{t}": draws.get(t) for t in targets},
    }
    runs = {r["controller"]: r for r in result["runs"]}
    rows = []
    for name in controllers:
        r = runs.get(name) or {"status": "failed", "reason": result["error"] or "not run", "axes": {}, "run_s": None}
        for axis in axes:
            a = r["axes"].get(axis, {})
            rows.append(
                {
                    **common,
                    "controller": name,
                    "axis": axis,
                    "status": r["status"],
                    "reason": r["reason"],
                    **{m: a.get(m) for m in METRICS},
                    "run_s": r["run_s"],
                }
            )
    return rows


def _csv_text(rows: list[dict], columns: list[str], header: bool) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    if header:
        w.writerow(columns)
    for r in rows:
        w.writerow([_cell(r.get(c)) for c in columns])
    return buf.getvalue()


def _append(path: Path, text: str) -> None:
    """Append in one write call, so an interrupt never leaves half a sample in the file."""
    data = text.encode()
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        while data:
            data = data[os.write(fd, data) :]
    finally:
        os.close(fd)


def _parse(value: str, column: str):
    if column in ("controller", "axis", "status", "reason") or column.startswith("set:"):
        return value
    if value == "":
        return None
    return int(value) if column == "seed" else float(value)


def read_rows(path: Path, columns: list[str], per_sample: int) -> list[dict]:
    """The complete samples of a results file (all ``per_sample`` rows present), parsed."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        return []
    if not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    reader = csv.reader(io.StringIO(text))
    head = next(reader, None)
    if head != columns:
        raise GpnftError(f"{path}: its columns are not this study's (different draws or version); use another --out or remove it")
    rows = [dict(zip(columns, (_parse(v, c) for v, c in zip(line, columns, strict=True)), strict=True)) for line in reader]
    count: dict[int, int] = {}
    for r in rows:
        count[r["seed"]] = count.get(r["seed"], 0) + 1
    return [r for r in rows if count[r["seed"]] == per_sample]


# ----------------------------------------------------------------------------- the study


class _Progress:
    """``montecarlo: 37/100 samples, 2 failed, 12.1 s/sample`` on stderr (redrawn in place on a terminal)."""

    def __init__(self, total: int, done: int, quiet: bool):
        self.total, self.done, self.failed, self.quiet = total, done, 0, quiet
        self.t0 = time.perf_counter()
        self.fresh = 0
        self.tty = sys.stderr.isatty()
        self._last = -1.0
        self.show()

    def add(self, failed: bool) -> None:
        self.done += 1
        self.fresh += 1
        self.failed += int(failed)
        self.show()

    def show(self) -> None:
        if self.quiet:
            return
        elapsed = time.perf_counter() - self.t0
        rate = f", {elapsed / self.fresh:.1f} s/sample" if self.fresh else ""
        line = f"montecarlo: {self.done}/{self.total} samples, {self.failed} failed{rate}"
        if self.tty:
            sys.stderr.write("\r" + line + "\033[K")
        elif self.done == self.total or elapsed - self._last >= 10.0 or self.fresh <= 1:
            sys.stderr.write(line + "\n")
            self._last = elapsed
        sys.stderr.flush()

    def close(self) -> None:
        if not self.quiet and self.tty:
            sys.stderr.write("\n")
            sys.stderr.flush()


def run_study(
    study: Study,
    jobs: int = 1,
    scheduler: str | None = None,
    resume: bool = False,
    log: Callable[[str], None] = print,
    quiet: bool = False,
) -> tuple[list[dict], str, int]:
    """Run the samples not yet in ``OUT/results.csv``; returns every row of the study's seeds,
    where this call ran samples and how many.

    On KeyboardInterrupt the engine is shut down and the finished samples stay in the file.
    """
    from .engine import Engine, TaskFailure

    out = study.out
    results = out / RESULTS
    if results.exists() and not resume:
        raise GpnftError(f"{results} exists: pass --resume to continue that study, or choose another --out")
    if resume and (out / STUDY).exists():
        before = json.loads((out / STUDY).read_text(encoding="utf-8"))
        mine = study.identity()
        diff = [k for k in mine if before.get(k) != mine[k]]
        if diff:
            raise GpnftError(f"{out / STUDY}: made by another study (its {diff[0]} differs); use another --out")
    rows = read_rows(results, study.columns, study.per_sample) if resume else []

    pilot = None

    def start_files() -> None:  # only once the engine is up: a refused --scheduler writes nothing
        out.mkdir(parents=True, exist_ok=True)
        write_json(out / STUDY, study.identity())
        if pilot is not None:
            from ..gp.exact import save_gp

            save_gp(pilot, out / PILOT)  # for the rerun commands (gpnft collect --warm-start)
        write_text(results, _csv_text(rows, study.columns, header=True))  # whole samples only

    done = {r["seed"] for r in rows}
    todo = [s for s in study.seeds if s not in done]
    wanted = set(study.seeds)
    log(f"{len(study.seeds)} samples: {len(study.seeds) - len(todo)} already in {results}, {len(todo)} to run")
    if not todo:
        start_files()
        return [r for r in rows if r["seed"] in wanted], "", 0
    t0 = time.perf_counter()
    try:
        pilot = pilot_model(study.text.text, study.overrides, study.controllers)
    except Exception as exc:  # the samples report their own failures; without a pilot they start cold
        log(f"pilot GP failed ({describe_exception(exc)}): every sample trains from the cold start")
        pilot = None
    warm = None
    if pilot is not None:
        from ..gp.exact import warm_start_of

        warm = warm_start_of(pilot)
        log(f"pilot GP (every sample's training starts from it) in {time.perf_counter() - t0:.1f} s: {out / PILOT}")
    tasks = {s: (study.text.text, study.overrides, s, study.controllers, warm) for s in todo}
    bar = None
    try:
        with Engine(jobs=min(jobs, len(todo)), scheduler=scheduler, log=log) as engine:
            start_files()
            where = engine.description
            log(f"running {where}")
            bar = _Progress(len(study.seeds), len(study.seeds) - len(todo), quiet)
            for seed, res in engine.map_unordered(run_sample, tasks):
                if isinstance(res, TaskFailure):
                    res = {"seed": seed, "draws": [], "error": f"engine: {res.reason}", "runs": []}
                    res.update(collect_s=None, train_s=None, sample_s=None)
                new = sample_rows(res, study.controllers, study.scenario.axes, study.targets)
                _append(results, _csv_text(new, study.columns, header=False))
                rows.extend(new)
                bar.add(failed=res["error"] is not None)
    except KeyboardInterrupt:
        if bar is not None:
            bar.close()
            bar = None
        kept = len({r["seed"] for r in rows})
        raise Interrupted(f"{kept} finished samples kept in {results}; continue with --resume") from None
    finally:
        if bar is not None:
            bar.close()
    return [r for r in rows if r["seed"] in wanted], where, len(todo)


def write_parquet(rows: list[dict], columns: list[str], path: Path) -> Path:
    """The rows as a Parquet table (pyarrow), written atomically."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from ..files import atomic_path

    table = pa.Table.from_pydict({c: [r.get(c) for r in rows] for c in columns})
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp)
    return path


def montecarlo(
    config: Path,
    samples: int,
    out: Path,
    controllers: list[str] | None = None,
    seed: int = 0,
    jobs: int = 2,
    scheduler: str | None = None,
    resume: bool = False,
    overrides: list[str] | tuple[str, ...] = (),
    log: Callable[[str], None] = print,
    quiet: bool = False,
) -> Study:
    """``gpnft montecarlo``: plan, run what is missing, then write summary.md (and the picture)."""
    from .montecarlo_report import write_summary

    study = plan(config, list(overrides), controllers, samples, seed, out)
    if study.scenario.montecarlo.format == "parquet" and importlib.util.find_spec("pyarrow") is None:
        raise ConfigError(study.scenario.source, "montecarlo.format", "'parquet' needs pyarrow: pip install gpnft[parquet]")
    t0 = time.perf_counter()
    rows, where, ran = run_study(study, jobs=jobs, scheduler=scheduler, resume=resume, log=log, quiet=quiet)
    wall = time.perf_counter() - t0
    if ran:
        note = f"This invocation ran {ran} samples {where} in {wall:.0f} s of wall time ({wall / ran:.1f} s per sample)."
    else:
        note = "Every sample was already in results.csv; this invocation ran none."
    md = write_summary(study, rows, note)
    written = [out / RESULTS]
    if study.scenario.montecarlo.format == "parquet":
        written.append(write_parquet(rows, study.columns, out / "results.parquet"))
    written.append(md)
    if (out / "summary.png").exists():
        written.append(out / "summary.png")
    status: dict[int, set[str]] = {}
    for r in rows:
        status.setdefault(r["seed"], set()).add(r["status"])
    failed = sum(1 for v in status.values() if v == {"failed"})
    log(f"{len(status)} samples ({failed} failed) in {wall:.1f} s; wrote {', '.join(map(str, written))}")
    return study
