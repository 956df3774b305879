from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def arm_path() -> Path:
    return ROOT / "configs" / "arm.yaml"


@pytest.fixture
def rdv_path() -> Path:
    return ROOT / "configs" / "rendezvous.yaml"


@pytest.fixture
def arm(arm_path):
    from gpnft.plants.scenario import load_scenario

    return load_scenario(arm_path)


@pytest.fixture
def rdv(rdv_path):
    from gpnft.plants.scenario import load_scenario

    return load_scenario(rdv_path)


@pytest.fixture(scope="session")
def dask_scheduler(tmp_path_factory):
    """A real Dask scheduler and two single-threaded workers on localhost, as subprocesses
    (`dask scheduler`, `dask worker`); yields the scheduler's address."""
    import os
    import shutil
    import socket
    import subprocess
    import sys

    from distributed import Client

    exe = Path(sys.executable).parent / "dask"
    dask = str(exe) if exe.exists() else shutil.which("dask")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    paths = [str(ROOT), str(ROOT / "tests"), os.environ.get("PYTHONPATH", "")]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in paths if p)}
    logs = tmp_path_factory.mktemp("dask")
    procs = []
    try:
        for name, args in (
            (
                "scheduler",
                ["scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard", "--dashboard-address", ":0"],
            ),
            (
                "worker",
                ["worker", address, "--nworkers", "2", "--nthreads", "1", "--no-dashboard", "--local-directory", str(logs)],
            ),
        ):
            with open(logs / f"{name}.log", "wb") as log:
                procs.append(subprocess.Popen([dask, *args], env=env, cwd=logs, stdout=log, stderr=subprocess.STDOUT))
        with Client(address, timeout="60s") as client:
            client.wait_for_workers(2, timeout=120)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()
