"""The ``gpnft`` command line: collect, train, run, compare, reproduce."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import typer

from .errors import GpnftError

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="GP-compensated fixed-time terminal sliding-mode control (Li, Chen & Sun 2025) in MuJoCo.",
)


@app.callback()
def _root() -> None:
    """GP-compensated fixed-time terminal sliding-mode control (Li, Chen & Sun 2025) in MuJoCo."""


def _fail(message: str) -> None:
    typer.secho(f"error: {message}", err=True, fg="red")
    raise typer.Exit(code=2)


def _load(config: Path, overrides: list[str], duration: float | None = None, dt: float | None = None):
    from .config import load_scenario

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


def _run_one(sc, name, model, plant, quiet):
    from .runner import make_controller, run_controller

    ctrl = make_controller(name, sc, model)
    steps = int(round(sc.simulation.duration / sc.simulation.dt))
    bar = _Progress(steps, f"{sc.name}/{name}", quiet)
    try:
        return run_controller(sc, ctrl, plant=plant, progress=bar)
    finally:
        bar.close()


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
    config: Path = typer.Argument(..., help="Scenario YAML, e.g. configs/arm.yaml"),
    controller: str = typer.Option("nfttsm", "--controller", "-c", help="gp-nfttsm, nfttsm, eso-ntsm, anftsm, pid"),
    out: Path = typer.Option(Path("runs/latest"), "--out", "-o", help="Output folder"),
    model: Path | None = typer.Option(None, "--model", "-m", help="GP model (.npz) for gp-nfttsm"),
    duration: float | None = typer.Option(None, help="Override simulation.duration (s)"),
    dt: float | None = typer.Option(None, help="Override simulation.dt (s)"),
    set_: list[str] = typer.Option([], "--set", help="Override any field: section.field=value (YAML value)"),
    record: bool = typer.Option(True, "--record/--no-record", help="Write run.rrd"),
    open_: bool = typer.Option(False, "--open", help="Open the recording in the Rerun viewer"),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bar"),
) -> None:
    """Run one controller on a scenario: prints metrics, writes metrics.json and run.rrd."""
    from .metrics import format_table, markdown_table
    from .plant import Plant
    from .runner import write_json

    try:
        sc = _load(config, set_, duration, dt)
        plant = Plant(sc)
        res = _run_one(sc, controller, model, plant, quiet)
        typer.echo(format_table(res.metrics))
        write_json(out / "metrics.json", res.metrics)
        if record:
            from .recording import write_recording

            gp_info = getattr(res.rollout, "extras", {}).get("gp")
            rrd = write_recording(out / "run.rrd", [res.rollout], plant.model, markdown_table([res.metrics]), gp_info)
            typer.echo(f"wrote {out / 'metrics.json'} and {rrd}")
            if open_:
                open_viewer(rrd)
        else:
            typer.echo(f"wrote {out / 'metrics.json'}")
        if not res.rollout.ok:
            _fail(f"the run {res.rollout.status}; metrics cover the steps before that")
    except GpnftError as exc:
        _fail(str(exc))


def main() -> None:
    app()


if __name__ == "__main__":
    main()
