"""The study engine on real Dask: a local cluster and a `dask scheduler` / `dask worker` pair."""

import math
import os

import dask
import pytest
from typer.testing import CliRunner

from gpnft.cli import app
from gpnft.errors import GpnftError
from gpnft.studies.engine import Engine, TaskFailure

runner = CliRunner()


def _exit_or_factorial(k: int) -> int:
    if k < 0:
        os._exit(1)  # the worker process dies mid-task
    return math.factorial(k)


def test_every_engine_returns_every_result_and_a_dying_task_takes_only_itself(dask_scheduler):
    tasks = {k: (k,) for k in range(9)}
    want = {k: math.factorial(k) for k in tasks}
    for engine in (Engine(jobs=1), Engine(scheduler=dask_scheduler)):
        with engine:
            assert dict(engine.map_unordered(_exit_or_factorial, tasks)) == want
        assert engine.client is None and engine.cluster is None
    # fail a task the first time its worker dies (default: after 3 deaths), so the test is quick
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}), Engine(jobs=2) as engine:
        got = dict(engine.map_unordered(_exit_or_factorial, {"dies": (-1,), **tasks}))
    assert engine.client is None and engine.cluster is None
    dead = got.pop("dies")
    assert isinstance(dead, TaskFailure) and dead.reason.startswith("KilledWorker: ")
    assert got == want


def test_an_unreachable_scheduler_is_one_error():
    with pytest.raises(GpnftError, match=r"^--scheduler tcp://127\.0\.0\.1:9: cannot connect \("):
        with Engine(scheduler="tcp://127.0.0.1:9", connect_timeout="1s"):
            pass


def test_sweep_gives_the_same_csv_serially_and_on_a_scheduler(tmp_path, arm_path, dask_scheduler):
    base = ["sweep", str(arm_path), "-g", "controllers.nfttsm.alpha=1,3", "-g", "controllers.nfttsm.K_c=2,5"]
    base += ["--set", "simulation.duration=0.3", "-q"]
    outs = []
    for i, where in enumerate((["-j", "1"], ["--scheduler", dask_scheduler])):
        res = runner.invoke(app, [*base, *where, "--out", str(tmp_path / str(i))])
        assert res.exit_code == 0, res.output
        outs.append((tmp_path / str(i) / "sweep.csv").read_text())
    assert len(outs[0].splitlines()) == 1 + 4 * 2
    assert outs[0] == outs[1]
