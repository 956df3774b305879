"""`gpnft` commands: Studies: the paper's tables, grids, Monte Carlo, effort-matched fronts."""

from __future__ import annotations

import sys
from pathlib import Path

import typer

from ..errors import GpnftError, Interrupted
from .core import _MODEL_HELP, CONFIG_HELP, _check_int, _fail, _interrupted, _load, _Progress, app


@app.command()
def reproduce(
    out: Path = typer.Option(Path("runs/reproduce"), "--out", "-o", help="Output folder"),
    ablation: bool = typer.Option(True, "--ablation/--no-ablation", help="Also train on the paper's inputs [q'', q', q]"),
    robustness: bool = typer.Option(True, "--robustness/--no-robustness", help="Also run the robustness scenarios"),
    quick: bool = typer.Option(False, "--quick", help="Smoke test: 1/10 of each horizon, <= 100 training points, one round"),
    arm7: bool = typer.Option(True, "--arm7/--no-arm7", help="Also run the 7-DoF MJCF arm (scenario arm7)"),
    readings: bool = typer.Option(
        True, "--readings/--no-readings", help="Also run the readings of (41), (42) and the rendezvous scan"
    ),
    quiet: bool = typer.Option(False, "--quiet", "-q"),
) -> None:
    """From nothing: collect -> train -> compare for both benchmarks; writes OUT/report.md."""
    from ..files import check_output_dir
    from ..studies.reproduce import reproduce as run_reproduce

    try:
        check_output_dir(out)
        run_reproduce(
            out,
            log=typer.echo,
            progress_factory=lambda total, label: _Progress(total, label, quiet),
            ablation=ablation,
            robustness=robustness,
            quick=quick,
            arm7=arm7,
            readings=readings,
        )
    except GpnftError as exc:
        _fail(str(exc))


@app.command()
def sweep(
    config: Path = typer.Argument(..., help=CONFIG_HELP),
    grid: list[str] = typer.Option(..., "--grid", "-g", help="field.path=v1,v2,... (repeat for a Cartesian grid)"),
    out: Path = typer.Option(..., "--out", "-o", help="Output folder (sweep.csv)"),
    controller: str = typer.Option("nfttsm", "--controller", "-c"),
    model: Path | None = typer.Option(None, "--model", "-m", help=_MODEL_HELP),
    set_: list[str] = typer.Option([], "--set", help="Fixed overrides for every run"),
    jobs: int = typer.Option(2, "--jobs", "-j", help="Local worker processes (1: in this process)"),
    scheduler: str | None = typer.Option(None, "--scheduler", help="Address of a running Dask scheduler, e.g. tcp://host:8786"),
    quiet: bool = typer.Option(False, "--quiet", "-q"),
) -> None:
    """Parameter study: run one controller over a grid of config values; writes OUT/sweep.csv."""
    import time

    from ..files import check_output_dir, write_text
    from ..plants.scenario import load_scenario
    from ..studies.sweep import parse_grid, run_sweep, sweep_csv

    try:
        _check_int("--jobs", jobs, 1, 256)
        load_scenario(config, set_)  # validate the base once, before starting workers
        axes = parse_grid(grid, str(config))
        for key, values in axes:  # validate every value once, so no worker fails on a typo
            for v in values:
                load_scenario(config, [*set_, f"{key}={v}"])
        total = 1
        for _, v in axes:
            total *= len(v)
        check_output_dir(out)
        t0 = time.perf_counter()
        bar = _Progress(total, f"sweep ({total} runs)", quiet)
        try:
            results = run_sweep(config, controller, axes, model, set_, jobs, progress=bar, scheduler=scheduler, log=typer.echo)
        finally:
            bar.close()
        write_text(out / "sweep.csv", sweep_csv(results, [k for k, _ in axes]))
        failed = [r for r in results if r["metrics"] is None or r["metrics"]["status"] != "ok"]
        typer.echo(f"wrote {out / 'sweep.csv'}: {total} runs in {time.perf_counter() - t0:.1f} s, {len(failed)} not ok")
    except KeyboardInterrupt:
        _interrupted("no sweep.csv written, nothing partial left")
    except GpnftError as exc:
        _fail(str(exc))


@app.command()
def montecarlo(
    config: Path = typer.Argument(..., help="Scenario YAML with a montecarlo: section (what each sample draws)"),
    samples: int = typer.Option(..., "--samples", "-n", help="Number of samples (seeds SEED .. SEED+N-1)"),
    out: Path = typer.Option(..., "--out", "-o", help="Output folder: results.csv, summary.md, summary.png"),
    controllers: str | None = typer.Option(None, "--controllers", help="Comma-separated (default: montecarlo.controllers)"),
    seed: int = typer.Option(0, "--seed", help="First sample's seed"),
    jobs: int = typer.Option(2, "--jobs", "-j", help="Local worker processes (1: in this process)"),
    scheduler: str | None = typer.Option(None, "--scheduler", help="Address of a running Dask scheduler, e.g. tcp://host:8786"),
    resume: bool = typer.Option(False, "--resume", help="Keep the samples already in OUT/results.csv, run the rest"),
    set_: list[str] = typer.Option([], "--set", help="Override any field (also montecarlo.draw.<field>=...)"),
    quiet: bool = typer.Option(False, "--quiet", "-q"),
) -> None:
    """Monte Carlo over model mismatch: per sample draw, collect, train, run every controller; OUT/summary.md."""
    from ..files import check_output_dir
    from ..studies.montecarlo import montecarlo as run_montecarlo

    names = [c.strip() for c in controllers.split(",") if c.strip()] if controllers else None
    try:
        _check_int("--jobs", jobs, 1, 256)
        check_output_dir(out)
        run_montecarlo(config, samples, out, names, seed, jobs, scheduler, resume, set_, log=typer.echo, quiet=quiet)
    except Interrupted as exc:
        _interrupted(str(exc))
    except GpnftError as exc:
        _fail(str(exc))


@app.command()
def front(
    config: Path = typer.Argument(..., help="Scenario YAML"),
    out: Path = typer.Option(..., "--out", "-o", help="Output folder (front.csv, front.md, front.png)"),
    controllers: str = typer.Option("nfttsm,tde-nfttsm,eso-ntsm,anftsm,pid", "--controllers", help="Comma-separated names"),
    scales: str = typer.Option("0.25,0.5,1,2,4", "--scales", help="Multipliers of each controller's knob"),
    knob: list[str] = typer.Option([], "--knob", help="controller=knob, e.g. eso-ntsm=sigma (gpnft/studies/front.py)"),
    model: Path | None = typer.Option(None, "--model", "-m", help=_MODEL_HELP),
    set_: list[str] = typer.Option([], "--set", help="Fixed overrides for every run"),
    jobs: int = typer.Option(2, "--jobs", "-j", help="Parallel processes"),
    max_chatter: float | None = typer.Option(
        None, "--max-chatter", help="Disqualify runs whose high-frequency torque RMS exceeds this (N m or N) on any axis"
    ),
    quiet: bool = typer.Option(False, "--quiet", "-q"),
) -> None:
    """Effort-matched fronts: IAE against peak |u| and ∫u² dt as each controller's gain knob is scaled."""
    import shlex
    import time

    from ..files import check_output_dir, write_json, write_text
    from ..sim.runner import make_controller
    from ..studies.front import front_csv, front_markdown, front_tasks, parse_knobs, parse_scales, plot_front, summarise
    from ..studies.sweep import run_tasks

    try:
        _check_int("--jobs", jobs, 1, 256)
        if max_chatter is not None and not 0 < max_chatter < float("inf"):
            raise GpnftError(f"--max-chatter: expected a positive number (N m or N), got {max_chatter:g}")
        sc = _load(config, set_)
        check_output_dir(out)
        names = [c.strip() for c in controllers.split(",") if c.strip()]
        for name in names:  # fail before any run: unknown names, a missing model or section
            make_controller(name, sc, model)
        tasks, points = front_tasks(config, sc, names, parse_scales(scales), parse_knobs(knob, sc), model, list(set_))
        for t in tasks:
            _load(config, t[3])  # every scaled value validates before a worker starts
        t0 = time.perf_counter()
        bar = _Progress(len(tasks), f"front ({len(tasks)} runs)", quiet)
        try:
            results = run_tasks(tasks, jobs, progress=bar)
        finally:
            bar.close()
        rows = summarise(points, results, max_chatter)
        command = "gpnft front " + " ".join(shlex.quote(a) for a in sys.argv[2:])
        write_text(out / "front.csv", front_csv(rows, list(sc.axes)))
        write_text(out / "front.md", front_markdown(sc, rows, command))
        write_json(out / "front.json", {"scenario": sc.name, "rows": rows})
        png = plot_front(rows, f"{sc.name}: IAE against control effort", out / "front.png")
        bad = [r for r in rows if r["status"] != "ok"]
        typer.echo(
            f"wrote {out / 'front.csv'}, {out / 'front.md'}, {out / 'front.json'}"
            + (f", {png}" if png else " (no picture: pip install 'gpnft[plots]' for matplotlib)")
            + f": {len(rows)} runs in {time.perf_counter() - t0:.1f} s, {len(bad)} not ok"
        )
    except GpnftError as exc:
        _fail(str(exc))
