"""Running the CLI in-process for the hardening tests: no traceback, at most one error line."""

from __future__ import annotations

import signal
import traceback
from pathlib import Path

from typer.testing import CliRunner

from gpnft.cli import app

runner = CliRunner()


def invoke(*args) -> object:
    """``gpnft ARGS`` through typer's CliRunner; fails the test on any exception but SystemExit."""
    res = runner.invoke(app, [str(a) for a in args])
    if res.exception is not None and not isinstance(res.exception, SystemExit):
        raise AssertionError(
            "gpnft " + " ".join(map(str, args)) + " raised:\n" + "".join(traceback.format_exception(res.exception))
        )
    return res


def error_line(res) -> str:
    """The one ``error: ...`` line of a run that exited with code 2 (and nothing like a traceback)."""
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    errors = [ln for ln in lines if ln.startswith("error: ")]
    assert len(errors) == 1 and lines[-1] == errors[0], res.output
    assert "Traceback" not in res.output
    return errors[0]


def files_under(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in Path(root).rglob("*")}


def part_files(root: Path) -> list[Path]:
    """Temporary files of atomic writes left behind (there must never be any)."""
    return sorted(Path(root).rglob("*.part"))


def sigint_default() -> None:
    """``preexec_fn`` of every child a test sends SIGINT: SIGINT at its default in the child, whatever the
    test run inherited. A process started with SIGINT ignored (``nohup``, ``cmd &`` in a script, some CI
    runners) passes SIG_IGN to its children, and Python then installs no KeyboardInterrupt handler: the
    child would never see the Ctrl-C the test sends (docs/testing.md, "Ctrl-C tests")."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
