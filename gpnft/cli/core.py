"""The ``gpnft`` command line: collect, train, run, compare, reproduce."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import typer
import typer.core

from ..errors import GpnftError, one_line

_MODEL_HELP = "GP model (.npz) for the controllers with a GP estimator (gp-nfttsm, gp-eso-ntsm, ...)"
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


def _ignore_further_interrupts() -> None:
    """After Ctrl-C was reported: a second SIGINT during the interpreter's clean-up (a Dask cluster closing,
    worker processes reaped) must not turn exit 130 into death by signal (seen as exit -2 in 1 of ~10
    interrupted `gpnft front -j 2` runs). SIGTERM still ends the process."""
    import signal
    import threading

    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)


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
        from ..versions import versions

        v = versions()
        typer.echo(f"gpnft {v['gpnft']} (" + ", ".join(f"{k} {x}" for k, x in v.items() if k != "gpnft") + ")")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(False, "--version", callback=_version, is_eager=True, help="Print the versions and exit"),
) -> None:
    """GP-compensated fixed-time terminal sliding-mode control (Li, Chen & Sun 2025) in MuJoCo."""
    from ..sim.blas import one_blas_thread

    one_blas_thread()  # before every command: gpnft's products are small or already one per thread


CONFIG_HELP = "Scenario YAML file, or a shipped scenario's name (gpnft scenarios), e.g. arm"


def _fail(message: str) -> None:
    typer.secho(f"error: {one_line(message)}", err=True, fg="red")
    raise typer.Exit(code=2)


def _load(config: Path, overrides: list[str], duration: float | None = None, dt: float | None = None):
    from ..plants.scenario import load_scenario

    ov = list(overrides)
    if duration is not None:
        ov.append(f"simulation.duration={duration}")
    if dt is not None:
        ov.append(f"simulation.dt={dt}")
    return load_scenario(config, ov)


def _announce(sc) -> None:
    """Once at the start of a run: what the plant kind did to its model (e.g. servos converted, joints held)."""
    from ..plants.kinds import preparation

    for line in preparation(sc):
        typer.echo(line, err=True)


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
    from .. import api

    ctrl = api.make_controller(name, sc, model)
    steps = sc.steps
    if live is None:
        bar = _Progress(steps, f"{sc.name}/{name}", quiet)
        try:
            return api.run(sc, ctrl, plant=plant, progress=bar)
        finally:
            bar.close()
    from ..sim.metrics import markdown_table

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
    from ..recording import LiveTarget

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


def main() -> None:
    try:
        app()
    except SystemExit as exc:
        if exc.code == 130:
            _ignore_further_interrupts()
        raise
    except KeyboardInterrupt:  # before the app started (imports) or after it returned
        typer.echo(INTERRUPTED, err=True)
        _ignore_further_interrupts()
        sys.exit(130)
