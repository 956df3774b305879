"""Controller latency: the statistics, the budget flag, and what the loop times."""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from gpnft.controllers import NFTTSM
from gpnft.controllers.base import Controller
from gpnft.plants.base import Plant
from gpnft.sim.loop import TIMING_SERIES, simulate
from gpnft.sim.metrics import compute_metrics, format_table, markdown_table
from gpnft.sim.timing import budget_line, controller_timing


def test_statistics_of_a_known_array():
    ns = np.arange(1, 1001, dtype=np.int64) * 1000  # 1, 2, ..., 1000 µs, shuffled
    np.random.default_rng(0).shuffle(ns)
    tm = controller_timing(ns, dt=1e-3, budget=0.1)
    # linear interpolation between order statistics: p = x[(N-1) q]; N = 1000
    assert tm["controller_us"]["p50"] == 500.5
    assert np.isclose(tm["controller_us"]["p99"], 990.01, rtol=0, atol=1e-9)
    assert tm["controller_us"]["max"] == 1000.0
    us = ns / 1e3
    assert tm["controller_us"]["p50"] == np.percentile(us, 50) and tm["controller_us"]["p99"] == np.percentile(us, 99)
    assert np.isclose(tm["controller_p99_of_dt"], 990.01e-6 / 1e-3)
    assert tm["over_budget"] is True


def test_the_flag_is_one_line_and_only_over_the_budget():
    ns = np.full(100, 50_000, dtype=np.int64)  # 50 µs every step
    metrics = {"scenario": "arm", "controller": "x"}
    within = {**metrics, "timing": controller_timing(ns, dt=1e-3, budget=0.1)}  # 5 % of dt
    over = {**metrics, "timing": controller_timing(ns, dt=1e-4, budget=0.1)}  # 50 % of dt
    assert budget_line(within) is None and budget_line(metrics) is None
    line = budget_line(over)
    assert "\n" not in line and "50.0 % of dt" in line and "10 %" in line and "simulation.controller_budget" in line
    assert controller_timing(ns, dt=1e-4, budget=0.6)["over_budget"] is False


class _Busy(Controller):
    """Spins for ``us`` microseconds in compute (a known controller cost)."""

    name = "busy"
    has_surface = False

    def __init__(self, us: float):
        self.us = us

    def compute(self, x, u):
        end = time.perf_counter_ns() + int(self.us * 1e3)
        while time.perf_counter_ns() < end:
            pass
        u[:] = 0.0


def test_a_run_times_its_controller_apart_from_the_rest_of_the_step(arm):
    ro = simulate(arm, NFTTSM(arm.controllers.nfttsm), duration=0.2, record_scene=False)
    ns = ro.controller_ns
    assert ns.dtype == np.int64 and ns.shape == (ro.steps,) and np.all(ns > 0)
    assert ns.sum() < ro.wall_s * 1e9  # mj_step, the nominal model and the record are outside it
    m = compute_metrics(ro)
    us = m["timing"]["controller_us"]
    assert 0 < us["p50"] <= us["p99"] <= us["max"]
    labels, values = ro.extras["series"][TIMING_SERIES]
    assert labels == ["controller_us"] and np.array_equal(values[:, 0], ns / 1e3)
    assert "controller (estimator + law) per step" in format_table(m) and "controller µs p50 / p99" in markdown_table([m])
    untimed = simulate(arm, NFTTSM(arm.controllers.nfttsm), duration=0.2, record_scene=False, time_controller=False)
    assert untimed.controller_ns is None and "timing" not in compute_metrics(untimed)
    assert TIMING_SERIES not in untimed.extras.get("series", {})


def test_a_slow_controller_is_measured_and_flagged_against_the_configured_budget(arm):
    sc = dataclasses.replace(arm, simulation=dataclasses.replace(arm.simulation, duration=0.03))
    plant = Plant(sc)
    m = compute_metrics(simulate(sc, _Busy(300.0), plant=plant, record_scene=False))
    assert m["timing"]["controller_us"]["p50"] >= 300.0  # a spin of 300 µs per step, dt = 1 ms
    assert m["timing"]["over_budget"] and "over the budget of 10 %" in budget_line(m)
    relaxed = dataclasses.replace(sc, simulation=dataclasses.replace(sc.simulation, controller_budget=50.0))
    m = compute_metrics(simulate(relaxed, _Busy(300.0), plant=plant, record_scene=False))
    assert not m["timing"]["over_budget"] and budget_line(m) is None


def test_the_cli_runs_blas_on_one_thread():
    """Every command limits each loaded BLAS (NumPy's and SciPy's, the one numba's kernels call) to one
    thread before it starts, so no woken thread pool spins beside the control loop."""
    code = (
        "import json, sys\n"
        "from threadpoolctl import threadpool_info\n"
        "import gpnft.cli.core as core\n"
        "core._root(version=False)\n"
        "after = [(d['filepath'], d['num_threads']) for d in threadpool_info() if d['user_api'] == 'blas']\n"
        "print(json.dumps({'after': after}))\n"
    )
    after = _json_of_a_fresh_process(code)["after"]
    assert len(after) >= 1
    assert all(threads == 1 for _, threads in after), after


def test_gpnft_train_gives_the_pool_back_for_its_factorisation():
    """Inside blas_pool (gpnft train's final solve) BLAS has its threads again; after it, one."""
    code = (
        "import json\n"
        "import numpy, scipy.linalg\n"
        "from threadpoolctl import threadpool_info\n"
        "from gpnft.sim.blas import blas_pool, one_blas_thread\n"
        "def threads(): return sorted({d['num_threads'] for d in threadpool_info() if d['user_api'] == 'blas'})\n"
        "with blas_pool(): untouched = threads()\n"
        "one_blas_thread(); one_blas_thread()\n"
        "limited = threads()\n"
        "with blas_pool(): inside = threads()\n"
        "print(json.dumps([untouched, limited, inside, threads()]))\n"
    )
    untouched, limited, inside, after = _json_of_a_fresh_process(code)
    assert untouched == inside == [2] and limited == after == [1]


def _json_of_a_fresh_process(code: str):
    """What ``code`` prints as JSON in a new interpreter with this checkout and a 2-thread OpenBLAS."""
    import json
    import os
    import subprocess
    import sys
    from pathlib import Path

    env = {**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[1]), "OPENBLAS_NUM_THREADS": "2"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout)
