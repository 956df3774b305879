"""The ``gpnft`` command line: collect, train, run, compare, reproduce."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import typer
import typer.core

from .errors import GpnftError, Interrupted, one_line

INTERRUPTED = "interrupted (Ctrl-C): outputs that had completed are kept, nothing partial was written"


def _mro_class(cls: type, name: str) -> type:
    return next((c for c in cls.__mro__ if c.__name__ == name), type(name, (Exception,), {}))


# click's exception classes, whether typer vendors click (>= 0.20) or uses it
_UsageError = _mro_class(typer.BadParameter, "UsageError")
_ClickException = _mro_class(typer.BadParameter, "ClickException")
_NoArgsIsHelpError = getattr(sys.modules[_UsageError.__module__], "NoArgsIsHelpError", type("_Never", (Exception,), {}))


class _OneLineErrors(typer.core.TyperGroup):
    """Every way out of the CLI ends in at most one line: ``error: ...`` (exit 2) for bad flags,
    files or values, ``interrupted ...`` (exit 130) for Ctrl-C; never a traceback for those."""

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        try:
            code = super().main(args=args, prog_name=prog_name, complete_var=complete_var, standalone_mode=False, **extra)
            code = code if isinstance(code, int) else 0
            if code == 130 and not _interrupt_reported[0]:  # typer turns KeyboardInterrupt into Exit(130)
                typer.echo(INTERRUPTED, err=True)
        except _NoArgsIsHelpError as exc:
            exc.show()
            code = exc.exit_code
        except _UsageError as exc:
            where = exc.ctx.command_path if exc.ctx is not None else "gpnft"
            msg = " ".join(exc.format_message().split())
            typer.echo(f"error: {msg} (see '{where} --help')", err=True)
            code = exc.exit_code
        except _ClickException as exc:
            typer.echo(f"error: {' '.join(exc.format_message().split())}", err=True)
            code = exc.exit_code
        except (typer.Abort, KeyboardInterrupt):
            typer.echo(INTERRUPTED, err=True)
            code = 130
        except GpnftError as exc:
            typer.echo(f"error: {one_line(str(exc))}", err=True)
            code = 2
        except OSError as exc:  # a file system failure no command anticipated (disk full, ...)
            where = f"{exc.filename}: " if exc.filename else ""
            typer.echo(f"error: {where}{exc.strerror or exc}", err=True)
            code = 2
        except MemoryError:
            typer.echo("error: out of memory; use a shorter run, fewer samples or fewer GP points", err=True)
            code = 2
        _interrupt_reported[:] = [False]
        if standalone_mode:
            sys.exit(code)
        return code


_interrupt_reported = [False]  # set by _interrupted(): the command printed its own line


def _interrupted(note: str) -> None:
    """End a command on Ctrl-C with one line saying what was kept (instead of the generic one)."""
    typer.echo(f"interrupted (Ctrl-C): {note}", err=True)
    _interrupt_reported[:] = [True]
    raise typer.Exit(code=130)


app = typer.Typer(
    cls=_OneLineErrors,
    add_completion=False,
    pretty_exceptions_enable=False,
    no_args_is_help=True,
    help="GP-compensated fixed-time terminal sliding-mode control (Li, Chen & Sun 2025) in MuJoCo.",
)


def _version(value: bool) -> None:
    if value:
        from .versions import versions

        v = versions()
        typer.echo(f"gpnft {v['gpnft']} (" + ", ".join(f"{k} {x}" for k, x in v.items() if k != "gpnft") + ")")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True, help="Print the versions and exit"),
) -> None:
    """GP-compensated fixed-time terminal sliding-mode control (Li, Chen & Sun 2025) in MuJoCo."""


CONFIG_HELP = "Scenario YAML file, or a shipped scenario's name (gpnft scenarios), e.g. arm"


def _fail(message: str) -> None:
    typer.secho(f"error: {one_line(message)}", err=True, fg="red")
    raise typer.Exit(code=2)


def _load(config: Path, overrides: list[str], duration: float | None = None, dt: float | None = None):
    from .plants.scenario import load_scenario

    ov = list(overrides)
    if duration is not None:
        ov.append(f"simulation.duration={duration}")
    if dt is not None:
        ov.append(f"simulation.dt={dt}")
    return load_scenario(config, ov)


class _Progress:
    """A typer progress bar fed with step counts."""

    def __init__(self, total: int, label: str, quiet: bool):
        self.quiet = quiet
        self.bar = None if quiet else typer.progressbar(length=total, label=label, file=sys.stderr)
        self.done = 0
        if self.bar is not None:
            self.bar.__enter__()

    def __call__(self, k: int) -> None:
        if self.bar is not None and k > self.done:
            self.bar.update(k - self.done)
            self.done = k

    def close(self) -> None:
        if self.bar is not None:
            self.bar.__exit__(None, None, None)
            self.bar = None


def _check_int(flag: str, value: int | None, lo: int, hi: int) -> None:
    """One line naming the flag unless ``value`` (when given) is in [lo, hi]."""
    if value is not None and not lo <= value <= hi:
        _fail(f"{flag}: must be in [{lo}, {hi}], got {value}")


def _run_one(sc, name, model, plant, quiet, live=None, rrd=None):
    from . import api

    ctrl = api.make_controller(name, sc, model)
    steps = sc.steps
    if live is None:
        bar = _Progress(steps, f"{sc.name}/{name}", quiet)
        try:
            return api.run(sc, ctrl, plant=plant, progress=bar)
        finally:
            bar.close()
    from .sim.metrics import markdown_table

    with live.open(rrd, sc, plant.model, [ctrl]) as stream:  # streams while simulating, writes rrd too
        bar = _Progress(steps, f"{sc.name}/{name}", quiet)
        try:
            res = api.run(sc, ctrl, plant=plant, progress=bar, on_chunk=stream.on_chunk(0))
        finally:
            bar.close()
        stream.finish([res.rollout], markdown_table([res.metrics]), res.rollout.extras.get("gp"))
    return res


_CONNECT_HELP = "Stream to a running Rerun viewer while simulating: its gRPC URL, or a local port (9876 = default viewer)"
_SPAWN_HELP = "Start a Rerun viewer and stream to it while simulating"


def _live_target(connect: str | None, spawn: bool):
    if connect is None and not spawn:
        return None
    from .recording import LiveTarget

    if connect is not None and connect.isdigit():
        connect = f"rerun+http://127.0.0.1:{connect}/proxy"
    return LiveTarget(url=connect, spawn=spawn)


def open_viewer(path: Path) -> None:
    """Start the Rerun viewer on a recording, or say how where none is installed."""
    exe = shutil.which("rerun")
    if exe is None:
        typer.echo(f"no Rerun viewer found on PATH; open it elsewhere with: rerun {path}")
        return
    try:
        subprocess.Popen([exe, str(path)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        typer.echo(f"opening {path} in the Rerun viewer")
    except OSError as exc:
        typer.echo(f"could not start the Rerun viewer ({exc.strerror}); run: rerun {path}")


@app.command()
def run(
    config: Path = typer.Argument(..., help=CONFIG_HELP),
    controller: str = typer.Option(
        "nfttsm", "--controller", "-c", help="gp-nfttsm, nfttsm, eso-ntsm, anftsm, pid, oracle-nfttsm, tde-nfttsm"
    ),
    out: Path = typer.Option(Path("runs/latest"), "--out", "-o", help="Output folder"),
    model: Path | None = typer.Option(None, "--model", "-m", help="GP model (.npz) for gp-nfttsm"),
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
    from . import api
    from .files import check_output_dir, write_json
    from .sim.metrics import format_table, markdown_table

    try:
        sc = _load(config, set_, duration, dt)
        check_output_dir(out)
        plant = api.build_plant(sc)
        live = _live_target(connect, spawn)
        res = _run_one(sc, controller, model, plant, quiet, live, out / "run.rrd" if record else None)
        typer.echo(format_table(res.metrics))
        write_json(out / "metrics.json", res.metrics)
        if record:
            from .recording import write_recording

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
    set_: list[str] = typer.Option([], "--set", help="Override any field: section.field=value"),
    quiet: bool = typer.Option(False, "--quiet", "-q"),
) -> None:
    """Algorithm 1: make GP training data d = q'' - H0^-1 u from MuJoCo."""
    import time

    from . import api
    from .config import MAX_SAMPLES, MAX_SEED
    from .files import check_output_file

    try:
        sc = _load(config, set_)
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
            ds = api.collect(sc, samples, strategy, seed, model=model, rounds=rounds, log=typer.echo, progress_factory=factory)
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

    from . import api
    from .config import MAX_GP_POINTS, MAX_SEED
    from .files import check_output_file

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
    model: Path | None = typer.Option(None, "--model", "-m", help="GP model for gp-nfttsm"),
    duration: float | None = typer.Option(None, help="Override simulation.duration (s)"),
    set_: list[str] = typer.Option([], "--set", help="Override any field: section.field=value"),
    record: bool = typer.Option(True, "--record/--no-record", help="Write compare.rrd"),
    open_: bool = typer.Option(False, "--open", help="Open compare.rrd in the Rerun viewer"),
    quiet: bool = typer.Option(False, "--quiet", "-q"),
    connect: str | None = typer.Option(None, "--connect", metavar="URL|PORT", help=_CONNECT_HELP),
    spawn: bool = typer.Option(False, "--spawn", help=_SPAWN_HELP),
) -> None:
    """Run several controllers on one scenario: table.md, table.csv, per-controller metrics, compare.rrd."""
    from .files import check_output_dir
    from .sim.metrics import markdown_table
    from .sim.timing import budget_line
    from .studies.compare import compare as run_compare
    from .studies.compare import default_controllers

    try:
        sc = _load(config, set_, duration)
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


@app.command()
def reproduce(
    out: Path = typer.Option(Path("runs/reproduce"), "--out", "-o", help="Output folder"),
    ablation: bool = typer.Option(True, "--ablation/--no-ablation", help="Also train on the paper's inputs [q'', q', q]"),
    robustness: bool = typer.Option(True, "--robustness/--no-robustness", help="Also run the robustness scenarios"),
    quick: bool = typer.Option(False, "--quick", help="Smoke test: 1/10 of each horizon, <= 100 training points, one round"),
    arm7: bool = typer.Option(True, "--arm7/--no-arm7", help="Also run the 7-DoF MJCF arm (scenario arm7)"),
    quiet: bool = typer.Option(False, "--quiet", "-q"),
) -> None:
    """From nothing: collect -> train -> compare for both benchmarks; writes OUT/report.md."""
    from .files import check_output_dir
    from .studies.reproduce import reproduce as run_reproduce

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
        )
    except GpnftError as exc:
        _fail(str(exc))


@app.command()
def sweep(
    config: Path = typer.Argument(..., help=CONFIG_HELP),
    grid: list[str] = typer.Option(..., "--grid", "-g", help="field.path=v1,v2,... (repeat for a Cartesian grid)"),
    out: Path = typer.Option(..., "--out", "-o", help="Output folder (sweep.csv)"),
    controller: str = typer.Option("nfttsm", "--controller", "-c"),
    model: Path | None = typer.Option(None, "--model", "-m", help="GP model for gp-nfttsm"),
    set_: list[str] = typer.Option([], "--set", help="Fixed overrides for every run"),
    jobs: int = typer.Option(2, "--jobs", "-j", help="Local worker processes (1: in this process)"),
    scheduler: str | None = typer.Option(None, "--scheduler", help="Address of a running Dask scheduler, e.g. tcp://host:8786"),
    quiet: bool = typer.Option(False, "--quiet", "-q"),
) -> None:
    """Parameter study: run one controller over a grid of config values; writes OUT/sweep.csv."""
    import time

    from .files import check_output_dir, write_text
    from .plants.scenario import load_scenario
    from .studies.sweep import parse_grid, run_sweep, sweep_csv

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
    from .files import check_output_dir
    from .studies.montecarlo import montecarlo as run_montecarlo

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
    model: Path | None = typer.Option(None, "--model", "-m", help="GP model for gp-nfttsm"),
    set_: list[str] = typer.Option([], "--set", help="Fixed overrides for every run"),
    jobs: int = typer.Option(2, "--jobs", "-j", help="Parallel processes"),
    quiet: bool = typer.Option(False, "--quiet", "-q"),
) -> None:
    """Effort-matched fronts: IAE against peak |u| and ∫u² dt as each controller's gain knob is scaled."""
    import shlex
    import time

    from .files import check_output_dir, write_json, write_text
    from .sim.runner import make_controller
    from .studies.front import front_csv, front_markdown, front_tasks, parse_knobs, parse_scales, plot_front, summarise
    from .studies.sweep import run_tasks

    try:
        _check_int("--jobs", jobs, 1, 256)
        sc = _load(config, set_)
        check_output_dir(out)
        names = [c.strip() for c in controllers.split(",") if c.strip()]
        for name in names:  # fail before any run: unknown names, a missing model or section
            make_controller(name, sc, model)
        tasks, points = front_tasks(config, sc, names, parse_scales(scales), parse_knobs(knob), model, list(set_))
        for t in tasks:
            _load(config, t[3])  # every scaled value validates before a worker starts
        t0 = time.perf_counter()
        bar = _Progress(len(tasks), f"front ({len(tasks)} runs)", quiet)
        try:
            results = run_tasks(tasks, jobs, progress=bar)
        finally:
            bar.close()
        rows = summarise(points, results)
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


@app.command()
def describe(
    config: Path = typer.Argument(..., help=CONFIG_HELP),
    set_: list[str] = typer.Option([], "--set", help="Override any field: section.field=value"),
) -> None:
    """Print the truth beside the nominal model: per body mass, COM, inertia; per joint damping, friction, limits."""
    from .plants.describe import describe as describe_scenario

    try:
        typer.echo(describe_scenario(_load(config, set_)))
    except GpnftError as exc:
        _fail(str(exc))


@app.command()
def bound(
    config: Path = typer.Argument(..., help="Scenario YAML"),
    set_: list[str] = typer.Option([], "--set", help="Override any field, e.g. controllers.nfttsm.theta=0.6"),
    target: float | None = typer.Option(None, "--target", help="Also list the (θ, ψ) that give this T_max (s)"),
) -> None:
    """The fixed-time bound T1, T2, T_max of law (25) (SPEC section 5) for the config's parameters."""
    from .sim.bound import equal_theta_psi, fixed_time_bound, psi_for

    try:
        sc = _load(config, set_)
        c = sc.controllers.nfttsm
        b = fixed_time_bound(c, sc.n)
        typer.echo(f"{sc.name}: n = {sc.n}, θ = {b['theta']:g}, ψ = {b['psi']:g} (controllers.nfttsm.theta/psi)")
        typer.echo(f"tau1 = {b['tau1']:.6g}, tau2 = {b['tau2']:.6g}")
        typer.echo(f"T1 = {b['T1']:.6g} s (reaching), T2 = {b['T2']:.6g} s (sliding), T_max = {b['T_max']:.6g} s")
        typer.echo("assumes a bounded compensation residual |d - mu| (Lemma 1) and no actuator saturation")
        if target is not None:
            eq = equal_theta_psi(c, sc.n, target)
            typer.echo(f"T_max = {target:g} s: θ = ψ = {eq:.6g}" if eq else f"T_max = {target:g} s: no θ = ψ in (0, 1)")
            for th in (0.5, 0.6, 0.7, 0.8, 0.9):
                ps = psi_for(c, sc.n, target, th)
                typer.echo(f"  θ = {th:g}: ψ = {ps:.6g}" if ps else f"  θ = {th:g}: no ψ in (0, 1)")
    except GpnftError as exc:
        _fail(str(exc))


@app.command()
def scenarios() -> None:
    """List the shipped scenarios (usable by name wherever a CONFIG is asked) with their descriptions."""
    from .config.loading import describe_shipped
    from .config.scenarios import scenarios_dir

    try:
        rows = describe_shipped()
        width = max((len(n) for n, _ in rows), default=0)
        for name, text in rows:
            typer.echo(f"{name:<{width}}  {text}")
        typer.echo(f"({len(rows)} scenarios in {scenarios_dir()}; `gpnft init NAME` copies one here to edit)")
    except GpnftError as exc:
        _fail(str(exc))


@app.command()
def init(
    name: str = typer.Argument(..., help="A shipped scenario (gpnft scenarios)"),
    folder: Path = typer.Argument(Path("."), help="Folder to write NAME.yaml into"),
    force: bool = typer.Option(False, "--force", "-f", help="Overwrite an existing NAME.yaml"),
) -> None:
    """Write an editable copy of a shipped scenario, with its comments, as FOLDER/NAME.yaml."""
    from .plants.scenario import init_scenario

    try:
        path = init_scenario(name, folder, force)
        typer.echo(f"wrote {path}; edit it, then: gpnft run {path}")
    except GpnftError as exc:
        _fail(str(exc))


@app.command()
def schema(
    out: Path | None = typer.Option(None, "--out", "-o", help="Write the schema to this file (default: standard output)"),
) -> None:
    """JSON Schema of scenario files, for YAML-aware editors (see docs/packaging.md)."""
    import json

    from .config.schema import scenario_schema
    from .files import check_output_file, write_text

    text = json.dumps(scenario_schema(), indent=2) + "\n"
    if out is None:
        typer.echo(text, nl=False)
        return
    try:
        if not out.name:
            _fail(f"--out: expected a file name, got '{out}'")
        write_text(check_output_file(out), text)
    except GpnftError as exc:
        _fail(str(exc))
    except OSError as exc:
        _fail(f"{out}: cannot write: {exc.strerror}")
    typer.echo(f"wrote {out}")


def main() -> None:
    try:
        app()
    except KeyboardInterrupt:  # before the app started (imports) or after it returned
        typer.echo(INTERRUPTED, err=True)
        sys.exit(130)


if __name__ == "__main__":
    main()
