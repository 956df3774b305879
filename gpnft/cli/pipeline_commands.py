"""`gpnft` commands: the pipeline — run one controller, collect data (Algorithm 1), train the GP, compare controllers."""

from __future__ import annotations

from pathlib import Path

import typer

from ..errors import GpnftError
from ..sim.blas import blas_pool
from .core import (
    _CONNECT_HELP,
    _MODEL_HELP,
    _SPAWN_HELP,
    CONFIG_HELP,
    _announce,
    _check_int,
    _fail,
    _live_target,
    _load,
    _Progress,
    _run_one,
    app,
    open_viewer,
)

CONTROLLER_HELP = "A controller name: a registered one (gpnft describe CONFIG lists them) or a controllers.combinations entry"


def complete_controller(incomplete: str) -> list[str]:
    """Shell completion: the controller names registered when completion runs (never a copy taken at import)."""
    from ..controllers.registry import names

    return [n for n in names() if n.startswith(incomplete)]


@app.command()
def run(
    config: Path = typer.Argument(..., help=CONFIG_HELP),
    controller: str = typer.Option(
        "nfttsm", "--controller", "-c", help=CONTROLLER_HELP, autocompletion=complete_controller
    ),
    out: Path = typer.Option(Path("runs/latest"), "--out", "-o", help="Output folder"),
    model: Path | None = typer.Option(None, "--model", "-m", help=_MODEL_HELP),
    duration: float | None = typer.Option(None, help="Override simulation.duration (s)"),
    dt: float | None = typer.Option(None, help="Override simulation.dt (s)"),
    set_: list[str] = typer.Option([], "--set", help="Override any field: section.field=value (YAML value)"),
    record: bool = typer.Option(True, "--record/--no-record", help="Write run.rrd"),
    open_: bool = typer.Option(False, "--open", help="Open the recording in the Rerun viewer"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bar"),
    connect: str | None = typer.Option(None, "--connect", metavar="URL|PORT", help=_CONNECT_HELP),
    spawn: bool = typer.Option(False, "--spawn", help=_SPAWN_HELP),
) -> None:
    """Run one controller on a scenario: prints metrics, writes metrics.json and run.rrd."""
    from .. import api
    from ..files import check_output_dir, write_json
    from ..sim.metrics import format_table, markdown_table

    try:
        sc = _load(config, set_, duration, dt)
        _announce(sc)
        check_output_dir(out)
        plant = api.build_plant(sc)
        live = _live_target(connect, spawn)
        res = _run_one(sc, controller, model, plant, quiet, live, out / "run.rrd" if record else None)
        typer.echo(format_table(res.metrics))
        write_json(out / "metrics.json", res.metrics)
        if record:
            from ..recording import write_recording

            rrd = out / "run.rrd"
            if live is None:
                gp_info = getattr(res.rollout, "extras", {}).get("gp")
                write_recording(rrd, [res.rollout], plant.model, markdown_table([res.metrics]), gp_info)
            typer.echo(f"wrote {out / 'metrics.json'} and {rrd}")
            if open_:
                open_viewer(rrd)
        else:
            typer.echo(f"wrote {out / 'metrics.json'}")
        if not res.rollout.ok:
            _fail(f"the run {res.rollout.status}; metrics cover the steps before that")
    except GpnftError as exc:
        _fail(str(exc))


@app.command()
def collect(
    config: Path = typer.Argument(..., help=CONFIG_HELP),
    out: Path = typer.Option(..., "--out", "-o", help="Dataset file (.npz)"),
    samples: int | None = typer.Option(None, "--samples", "-n", help="N points (default: collect.samples, 1005)"),
    strategy: str | None = typer.Option(None, "--strategy", help="rollout or uniform (default: collect.strategy)"),
    seed: int | None = typer.Option(None, "--seed", help="Random seed (default: collect.seed)"),
    rounds: int | None = typer.Option(None, "--rounds", help="Rollout rounds (default: collect.rounds)"),
    model: Path | None = typer.Option(None, "--model", "-m", help="Collect under GP-NFTTSM with this model"),
    warm_start: Path | None = typer.Option(
        None, "--warm-start", help="GP model (gpnft train) whose hyperparameters the trainings start from"
    ),
    set_: list[str] = typer.Option([], "--set", help="Override any field: section.field=value"),
    quiet: bool = typer.Option(False, "--quiet", "-q"),
) -> None:
    """Algorithm 1: make GP training data d = q'' - H0^-1 u from MuJoCo."""
    import time

    from .. import api
    from ..config import MAX_SAMPLES, MAX_SEED
    from ..files import check_output_file

    try:
        sc = _load(config, set_)
        _announce(sc)
        strategy = strategy or sc.collect.strategy
        if strategy not in ("rollout", "uniform"):
            _fail(f"--strategy: got '{strategy}', allowed: rollout, uniform")
        _check_int("--samples", samples, 2, MAX_SAMPLES)
        _check_int("--seed", seed, 0, MAX_SEED)
        _check_int("--rounds", rounds, 1, 20)
        check_output_file(out)
        t0 = time.perf_counter()
        bars: list[_Progress] = []

        def factory(total, label):
            for b in bars:
                b.close()
            bars.append(_Progress(total, label, quiet))
            return bars[-1]

        try:
            options = {"model": model, "rounds": rounds, "warm_start": warm_start}
            ds = api.collect(sc, samples, strategy, seed, log=typer.echo, progress_factory=factory, **options)
        finally:
            for b in bars:
                b.close()
        api.save_dataset(ds, out)
        typer.echo(
            f"wrote {out}: {len(ds.X)} samples, inputs {ds.meta['feature_names']}, "
            f"strategy {ds.meta['strategy']}, {time.perf_counter() - t0:.1f} s"
        )
    except GpnftError as exc:
        _fail(str(exc))


@app.command()
def train(
    data: Path = typer.Argument(..., help="Dataset from gpnft collect (.npz)"),
    out: Path = typer.Option(..., "--out", "-o", help="Model file (.npz)"),
    restarts: int | None = typer.Option(None, "--restarts", help="Optimizer restarts (default: gp.restarts)"),
    max_points: int | None = typer.Option(None, "--max-points", help="Subsample to N points (default: gp.max_points)"),
    ard: bool | None = typer.Option(None, "--ard/--isotropic", help="One length-scale per input, or one"),
    holdout: float | None = typer.Option(None, "--holdout", help="Held-out fraction for the error report"),
    fit_points: int | None = typer.Option(
        None, "--fit-points", help="Optimise hyperparameters on this many points, then condition on all (0 = all; default 300)"
    ),
    seed: int = typer.Option(0, "--seed"),
) -> None:
    """Fit one GP per output (ConstantKernel x RBF + WhiteKernel) by maximum marginal likelihood."""
    import time

    from .. import api
    from ..config import MAX_GP_POINTS, MAX_SEED
    from ..files import check_output_file

    try:
        _check_int("--restarts", restarts, 0, 100)
        _check_int("--max-points", max_points, 2, MAX_GP_POINTS)
        _check_int("--seed", seed, 0, MAX_SEED)
        if holdout is not None and not 0 <= holdout < 0.9:
            _fail(f"--holdout: must be in [0, 0.9), got {holdout}")
        ds = api.load_dataset(data)
        check_output_file(out)
        _check_int("--fit-points", fit_points, 0, MAX_GP_POINTS)
        opts = api.train_options(ds, ard, restarts, max_points, holdout, fit_points, seed)
        t0 = time.perf_counter()
        n_pts = min(len(ds.X), opts["max_points"])
        typer.echo(
            f"training {len(ds.meta['axes'])} GPs on {n_pts} points, {ds.X.shape[1]} inputs "
            f"({'anisotropic' if opts['ard'] else 'isotropic'}), holdout {opts['holdout']:.0%}"
        )
        with blas_pool():  # the final model's factorisation on every core (no loop follows in this command)
            model = api.train(ds, ard, restarts, max_points, holdout, seed, typer.echo, fit_points)
        api.save_model(model, out)
        typer.echo(f"wrote {out} in {time.perf_counter() - t0:.1f} s")
    except GpnftError as exc:
        _fail(str(exc))


@app.command()
def compare(
    config: Path = typer.Argument(..., help=CONFIG_HELP),
    out: Path = typer.Option(..., "--out", "-o", help="Output folder"),
    controllers: str | None = typer.Option(None, "--controllers", help="Comma-separated names (default: all that apply)"),
    model: Path | None = typer.Option(None, "--model", "-m", help=_MODEL_HELP),
    duration: float | None = typer.Option(None, help="Override simulation.duration (s)"),
    set_: list[str] = typer.Option([], "--set", help="Override any field: section.field=value"),
    record: bool = typer.Option(True, "--record/--no-record", help="Write compare.rrd"),
    open_: bool = typer.Option(False, "--open", help="Open compare.rrd in the Rerun viewer"),
    quiet: bool = typer.Option(False, "--quiet", "-q"),
    connect: str | None = typer.Option(None, "--connect", metavar="URL|PORT", help=_CONNECT_HELP),
    spawn: bool = typer.Option(False, "--spawn", help=_SPAWN_HELP),
) -> None:
    """Run several controllers on one scenario: table.md, table.csv, per-controller metrics, compare.rrd."""
    from ..files import check_output_dir
    from ..sim.metrics import markdown_table
    from ..sim.timing import budget_line
    from ..studies.compare import compare as run_compare
    from ..studies.compare import default_controllers

    try:
        sc = _load(config, set_, duration)
        _announce(sc)
        check_output_dir(out)
        if controllers:
            names = [c.strip() for c in controllers.split(",") if c.strip()]
        else:
            names, skipped = default_controllers(sc, model is not None)
            for note in skipped:
                typer.echo(note)
        progress = lambda total, label: _Progress(total, label, quiet)  # noqa: E731
        results = run_compare(sc, names, out, model, record, progress, _live_target(connect, spawn))
        typer.echo(markdown_table([r.metrics for r in results]))
        for note in filter(None, (budget_line(r.metrics) for r in results)):
            typer.echo(note)
        typer.echo(f"wrote {out / 'table.md'}, {out / 'table.csv'}" + (f", {out / 'compare.rrd'}" if record else ""))
        if record and open_:
            open_viewer(out / "compare.rrd")
        failed = [r.metrics["controller"] for r in results if not r.rollout.ok]
        if failed:
            _fail(f"these runs did not finish: {', '.join(failed)} (see their metrics.json status)")
    except GpnftError as exc:
        _fail(str(exc))
