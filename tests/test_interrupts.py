"""Ctrl-C (SIGINT) to a real ``python -m gpnft`` process once it has started working: exit 130,
one line, no temporary files, every output that had completed kept, no worker left running."""

from __future__ import annotations

import json
import os
import queue
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from _cli import files_under, invoke, part_files, sigint_default

from gpnft.cli import INTERRUPTED

ROOT = Path(__file__).resolve().parent.parent
ARM = ROOT / "configs" / "arm.yaml"
TIMEOUT = 120.0  # s; generous for a loaded machine (never reached when things work)

pytestmark = pytest.mark.skipif(os.name != "posix", reason="SIGINT to a subprocess")


class Gpnft:
    """``python -m gpnft ARGS`` in ``cwd`` with both output streams read line by line."""

    def __init__(self, args: list, cwd: Path, sigint=sigint_default):
        env = {**os.environ, "PYTHONPATH": str(ROOT), "PYTHONUNBUFFERED": "1"}
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "gpnft", *map(str, args)],
            cwd=cwd,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            preexec_fn=sigint,  # SIGINT at its default, not what this test run inherited (tests/_cli.py)
        )
        self.lines: queue.Queue[tuple[str, str]] = queue.Queue()
        self.stdout: list[str] = []
        self.stderr: list[str] = []
        for name, stream, sink in (("out", self.proc.stdout, self.stdout), ("err", self.proc.stderr, self.stderr)):
            threading.Thread(target=self._pump, args=(name, stream, sink), daemon=True).start()

    def _pump(self, name, stream, sink) -> None:
        for line in stream:
            sink.append(line.rstrip("\n"))
            self.lines.put((name, line))

    def wait_for(self, text: str) -> None:
        """Block until a line containing ``text`` appears on either stream."""
        deadline = time.monotonic() + TIMEOUT
        while True:
            try:
                _, line = self.lines.get(timeout=max(0.0, deadline - time.monotonic()))
            except queue.Empty:
                raise AssertionError(f"no line with {text!r}; stderr: {self.stderr}") from None
            if text in line:
                return

    def children(self) -> list[int]:
        try:
            tasks = Path(f"/proc/{self.proc.pid}/task").iterdir()
            return [int(c) for t in tasks for c in (t / "children").read_text().split()]
        except OSError:
            return []

    def interrupt(self) -> int:
        self.proc.send_signal(signal.SIGINT)
        return self.proc.wait(timeout=TIMEOUT)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    stat = Path(f"/proc/{pid}/stat")
    return not (stat.exists() and stat.read_text().split(")")[-1].split()[0] == "Z")


def _interrupted_cleanly(g: Gpnft, rc: int) -> None:
    time.sleep(0.2)  # let the reader threads drain the pipes
    assert rc == 130, (g.stdout, g.stderr)
    assert g.stderr[-1].startswith("interrupted (Ctrl-C): "), g.stderr
    assert sum(line.startswith("interrupted") for line in g.stderr) == 1, g.stderr
    assert not any("Traceback" in line or "Error" in line for line in g.stderr + g.stdout), g.stderr


def test_interrupted_collect_leaves_no_dataset(tmp_path):
    g = Gpnft(["collect", ARM, "-o", "data/d.npz"], tmp_path)
    g.wait_for("round 1 (nfttsm)")  # the progress label: the data-collection run has started
    _interrupted_cleanly(g, g.interrupt())
    assert g.stderr[-1] == INTERRUPTED
    assert not part_files(tmp_path)
    assert not (tmp_path / "data" / "d.npz").exists()


def test_interrupted_compare_keeps_the_completed_controllers(tmp_path):
    g = Gpnft(["compare", ARM, "-o", "cmp"], tmp_path)
    g.wait_for("arm/eso-ntsm")  # nfttsm has finished and written its metrics
    _interrupted_cleanly(g, g.interrupt())
    assert not part_files(tmp_path)
    done = sorted((tmp_path / "cmp").glob("*/metrics.json"))
    assert tmp_path / "cmp" / "nfttsm" / "metrics.json" in done
    for path in done:
        assert json.loads(path.read_text())["status"] == "ok"  # complete files, not fragments
    assert not (tmp_path / "cmp" / "table.md").exists() and not (tmp_path / "cmp" / "compare.rrd").exists()


def test_interrupted_run_writes_nothing(tmp_path):
    g = Gpnft(["run", ARM, "-o", "run", "--duration", 20], tmp_path)
    g.wait_for("arm/nfttsm")
    _interrupted_cleanly(g, g.interrupt())
    assert files_under(tmp_path) == set()


def test_interrupted_train_writes_no_model(tmp_path):
    data = tmp_path / "d.npz"
    res = invoke("collect", ARM, "-o", data, "-n", 200, "--rounds", 1, "--set", "simulation.duration=2", "-q")
    assert res.exit_code == 0, res.output
    g = Gpnft(["train", data, "-o", "m.npz", "--restarts", 20], tmp_path)
    g.wait_for("training 2 GPs on 200 points")
    _interrupted_cleanly(g, g.interrupt())
    assert files_under(tmp_path) == {"d.npz"}


def test_interrupted_sweep_stops_its_workers(tmp_path):
    grid = ["-g", "controllers.nfttsm.alpha=1,2,3,4,5,6"]
    g = Gpnft(["sweep", ARM, *grid, "-o", "sw", "-j", 2, "--set", "simulation.duration=20"], tmp_path)
    g.wait_for("sweep (6 runs)")
    deadline = time.monotonic() + TIMEOUT
    while len(g.children()) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    workers = g.children()
    assert len(workers) >= 2
    _interrupted_cleanly(g, g.interrupt())
    assert files_under(tmp_path) == set()
    deadline = time.monotonic() + 10
    while any(_alive(p) for p in workers) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not any(_alive(p) for p in workers)


def test_interrupted_reproduce_keeps_no_partial_file(tmp_path):
    g = Gpnft(["reproduce", "--quick", "-o", "rep"], tmp_path)
    g.wait_for("== rendezvous: collect")
    _interrupted_cleanly(g, g.interrupt())
    assert not part_files(tmp_path)
    assert not (tmp_path / "rep" / "report.md").exists()


def test_interrupted_front_writes_no_table(tmp_path):
    g = Gpnft(["front", ARM, "-o", "fr", "--controllers", "nfttsm,pid", "-j", 2, "--set", "simulation.duration=20"], tmp_path)
    g.wait_for("front (10 runs)")
    _interrupted_cleanly(g, g.interrupt())
    assert not part_files(tmp_path)
    assert not (tmp_path / "fr" / "front.csv").exists()


def test_started_with_sigint_ignored_it_keeps_running_as_posix_asks(tmp_path):
    """A gpnft started with SIGINT ignored (``nohup``, ``gpnft ... &`` in a script) keeps it ignored, as
    Python and every POSIX tool do: Ctrl-C at the terminal is not meant for a background job. It stops on
    SIGTERM (docs/testing.md, "Ctrl-C tests")."""
    g = Gpnft(["run", ARM, "-o", "run", "--duration", 20], tmp_path, sigint=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))
    g.wait_for("arm/nfttsm")
    g.proc.send_signal(signal.SIGINT)
    try:
        with pytest.raises(subprocess.TimeoutExpired):
            g.proc.wait(timeout=1.5)
    finally:
        g.proc.terminate()
        rc = g.proc.wait(timeout=TIMEOUT)
    assert rc == -signal.SIGTERM
    assert not any(line.startswith("interrupted") for line in g.stderr), g.stderr
