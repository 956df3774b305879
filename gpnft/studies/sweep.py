"""Parameter studies: one controller over a Cartesian grid of config overrides, on the study engine."""

from __future__ import annotations

import csv
import io
import itertools
from pathlib import Path

import yaml

from ..errors import ConfigError
from ..sim.bound import verdict
from ..sim.metrics import METRIC_COLUMNS


def parse_grid(specs: list[str], source: str) -> list[tuple[str, list]]:
    """``field.path=v1,v2,...`` -> [(field.path, [v1, v2, ...])]; read as the YAML list [v1, v2, ...],
    so a value may itself be a list: ``plant.actuator_limit=[40,15],[60,20]``."""
    grid = []
    for spec in specs:
        if "=" not in spec:
            raise ConfigError(source, spec, "a grid axis must look like field.path=v1,v2,...")
        key, values = spec.split("=", 1)
        try:
            vals = yaml.safe_load(f"[{values}]")
        except yaml.YAMLError:
            raise ConfigError(source, key, f"cannot read the values {values!r}") from None
        if not vals:
            raise ConfigError(source, key, "a grid axis needs at least one value")
        grid.append((key.strip(), vals))
    return grid


def sweep_point(config_text: str, overrides: list[str], controller: str, model: bytes | None) -> dict:
    """One grid point (a pure task): the scenario with ``overrides``, one run of ``controller``.

    ``model`` is the GP model file's bytes, so a worker needs no shared file system.
    """
    import tempfile

    from ..errors import GpnftError
    from ..sim.runner import make_controller, run_controller
    from .scenario_text import ConfigText

    try:
        sc = ConfigText(config_text).load(overrides)
        with tempfile.TemporaryDirectory(prefix="gpnft-sweep-") as tmp:
            path = None
            if model is not None:
                path = Path(tmp) / "model.npz"
                path.write_bytes(model)
            res = run_controller(sc, make_controller(controller, sc, path))
        return {"metrics": res.metrics, "error": None}
    except GpnftError as exc:
        return {"metrics": None, "error": str(exc)}


def run_sweep(
    config: Path,
    controller: str,
    grid: list[tuple[str, list]],
    model: Path | None,
    base_overrides: list[str],
    jobs: int,
    progress=None,
    scheduler: str | None = None,
    log=print,
) -> list[dict]:
    """Every grid point, in grid order, run on the engine (gpnft/studies/engine.py): serially with
    ``jobs`` = 1, on a local Dask cluster of ``jobs`` processes, or on ``scheduler``."""
    from ..plants.scenario import load_scenario
    from ..sim.runner import make_controller

    keys = [k for k, _ in grid]
    points = [list(zip(keys, combo, strict=True)) for combo in itertools.product(*(v for _, v in grid))]
    tasks = [
        (str(config), controller, str(model) if model else None, [*base_overrides, *(f"{k}={_yaml(v)}" for k, v in p)])
        for p in points
    ]
    make_controller(controller, load_scenario(config, base_overrides), model)  # a wrong name or model fails before any run
    return run_tasks(tasks, jobs, progress, scheduler=scheduler, log=log)


def run_tasks(tasks: list[tuple], jobs: int, progress=None, scheduler: str | None = None, log=print) -> list[dict]:
    """Run (config, controller, model, overrides) tasks on the engine, results in task order.

    Each result is {"point", "metrics", "error"}; the one entry point every study (sweep, front,
    noise study) goes through: serially with ``jobs`` = 1, on a local Dask cluster of ``jobs``
    processes, or on ``scheduler`` (gpnft/studies/engine.py). A task carries the config as text and the
    model file's bytes, so a worker needs no shared file system.
    """
    from .engine import Engine, TaskFailure
    from .scenario_text import ConfigText

    texts: dict[str, str] = {}
    blobs: dict[str, bytes] = {}
    work = {}
    for i, (config, controller, model, overrides) in enumerate(tasks):
        if config not in texts:
            texts[config] = ConfigText.from_file(config).text
        if model is not None and model not in blobs:
            blobs[model] = Path(model).read_bytes()
        work[i] = (texts[config], list(overrides), controller, blobs.get(model))
    results: list[dict | None] = [None] * len(tasks)
    with Engine(jobs=max(1, min(jobs, len(tasks))), scheduler=scheduler, log=log) as engine:
        for done, (i, r) in enumerate(engine.map_unordered(sweep_point, work), start=1):
            if isinstance(r, TaskFailure):
                r = {"metrics": None, "error": r.reason}
            results[i] = {"point": dict(o.split("=", 1) for o in tasks[i][3]), **r}
            if progress:
                progress(done)
    return results


def _yaml(v) -> str:
    return yaml.safe_dump(v, default_flow_style=True).strip().removesuffix("...").strip()


def sweep_csv(results: list[dict], keys: list[str]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([*keys, "axis", *METRIC_COLUMNS, "e_ss_norm", "T_max", "Tp_le_T_max", "status"])
    for r in results:
        vals = [r["point"].get(k, "") for k in keys]
        if r["metrics"] is None:
            w.writerow([*vals, "", *([""] * len(METRIC_COLUMNS)), "", "", "", r["error"]])
            continue
        m = r["metrics"]
        bound = m.get("bound")
        bcells = [f"{bound['T_max']:.6g}", verdict(bound["within"])] if bound else ["", ""]
        for axis, a in m["axes"].items():
            cells = ["" if a[c] is None else f"{a[c]:.6g}" for c in METRIC_COLUMNS]
            w.writerow([*vals, axis, *cells, f"{m['e_ss_norm']:.6g}", *bcells, m["status"]])
    return buf.getvalue()
