"""docs/adding-a-controller.md, built: a controller defined here, registered once, then taken by
name by compare and front like any built-in one."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gpnft.controllers.base import Controller, StepInput
from gpnft.controllers.registry import ControllerSpec, register, unregister


class ComputedTorquePD(Controller):
    """u = H0(q) (q_d'' - kp δ1 - kd δ2) + C0(q, q') q' + g0(q), clipped to the actuator limits."""

    name = "ct-pd"
    has_surface = False

    def __init__(self, cfg):
        self.cfg = cfg

    def reset(self, n, dt, u_low, u_high):
        super().reset(n, dt, u_low, u_high)
        self.kp = np.asarray(self.cfg.kp, float)
        self.kd = np.asarray(self.cfg.kd, float)
        self._v = np.zeros(n)
        self._tmp = np.zeros(n)

    def compute(self, x: StepInput, u: np.ndarray) -> None:
        v, tmp = self._v, self._tmp
        np.subtract(x.q, x.qr, out=tmp)
        np.multiply(self.kp, tmp, out=v)
        np.subtract(x.qd, x.qrd, out=tmp)
        tmp *= self.kd
        v += tmp
        np.subtract(x.qrdd, v, out=v)
        np.dot(x.H0, v, out=u)
        u += x.bias0
        np.clip(u, self.u_low, self.u_high, out=u)


@pytest.fixture
def ct_pd():
    register(
        ControllerSpec(
            "ct-pd",
            "computed-torque PD on the nominal model (reads controllers.pid.kp, kd)",
            factory=lambda scenario, gp: ComputedTorquePD(scenario.controllers.pid),
            sections=("pid",),
            knobs={"gain": ("pid.kp", "pid.kd")},
        )
    )
    yield "ct-pd"
    unregister("ct-pd")


def test_the_new_controller_runs_through_compare(ct_pd, tmp_path):
    """By name through compare: its outputs are written, and its run is the directly built controller's."""
    from gpnft import compare, load_scenario, simulate

    sc = load_scenario("arm", ["simulation.duration=0.5"])
    res = compare(sc, [ct_pd, "pid"], out=tmp_path / "c", record=False)
    assert [r.metrics["controller"] for r in res] == ["ct-pd", "pid"]
    assert (tmp_path / "c" / "ct-pd" / "metrics.json").exists()
    assert "| ct-pd |" in (tmp_path / "c" / "table.md").read_text()
    direct = simulate(sc, ComputedTorquePD(sc.controllers.pid))
    np.testing.assert_array_equal(res[0].rollout.u, direct.u)


def test_the_new_controller_runs_through_front(ct_pd):
    from gpnft import load_scenario
    from gpnft.studies.front import front_markdown, front_tasks, knob_overrides, summarise
    from gpnft.studies.sweep import run_tasks

    cfg = Path(__file__).resolve().parent.parent / "configs" / "arm.yaml"
    sc = load_scenario(cfg)
    assert knob_overrides(sc, ct_pd, None, 2.0) == ["controllers.pid.kp=[800.0, 400.0]", "controllers.pid.kd=[80.0, 40.0]"]
    tasks, points = front_tasks(cfg, sc, [ct_pd], [0.5, 2.0], {}, None, ["simulation.duration=0.5"])
    rows = summarise(points, run_tasks(tasks, jobs=1))  # in this process, where ct-pd is registered
    assert [(r["controller"], r["scale"], r["status"]) for r in rows] == [("ct-pd", 0.5, "ok"), ("ct-pd", 2.0, "ok")]
    assert rows[1]["peak_u"] > rows[0]["peak_u"]  # more gain, more torque on the same initial error
    assert "| ct-pd | gain | 2 |" in front_markdown(sc, rows, "test")
