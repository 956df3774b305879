"""The arrays one closed-loop run fills, preallocated before its loop.

Per control step k the loop copies three blocks (one numpy copy each): the true state's
``StepInput.sample`` (q, q', q'' of the step, H0(q): 3n + n² values) into ``x[k]``, the controller's
outputs (u, s, mu, var: 4n values, the controller writes them into views of ``row``) into ``c[k]``
and, with a sensor model, the measured ``StepInput.sample`` into ``m[k]``. The Rollout's (steps, n)
arrays are cut from those blocks after the loop (contiguous copies: gpnft.sim.loop.rollout).
"""

from __future__ import annotations

import numpy as np

from ..config import Scenario
from ..controllers.base import Controller
from ..plants.base import Plant
from ..plants.kinds import task_solution


def reference_arrays(scenario: Scenario, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q_d, q_d', q_d'' on the time grid t, each (len(t), n)."""
    if scenario.task_reference is not None:  # q_d from IK on the true kinematics (cached per grid)
        jp = task_solution(scenario, t).joints
        return jp.q, jp.qd, jp.qdd
    fs = scenario.reference_formulas()
    return tuple(np.stack([f.derivative(t, o) for f in fs], axis=1) for o in range(3))


def disturbance_array(scenario: Scenario, t: np.ndarray) -> np.ndarray:
    """u_d(t) on the time grid t, (len(t), n) (N m or N)."""
    return np.stack([f(t) for f in scenario.disturbance_formulas()], axis=1)


class Buffers:
    """Everything one run of ``steps`` control steps writes, allocated before its loop."""

    def __init__(self, scenario: Scenario, plant: Plant, steps: int, record_scene: bool, timed: bool):
        sim, n = scenario.simulation, plant.n
        self.scenario, self.n, self.dt = scenario, n, sim.dt
        self.t = np.arange(steps) * sim.dt
        self.qr, self.qrd, self.qrdd = reference_arrays(scenario, self.t)
        self.ref = np.stack([self.qr, self.qrd, self.qrdd], axis=1)  # (steps, 3, n): StepInput.ref per step
        self.ud = disturbance_array(scenario, self.t)
        width = 3 * n + n * n
        self.x = np.zeros((steps, width))  # true q, q', q'' (of the step), H0(q)
        self.c = np.zeros((steps, 4 * n))  # u, s, mu, var
        self.m = np.zeros((steps, width)) if scenario.sensors.enabled else None  # measured q, q', q''_{k-1}, H0
        self.controller_ns = np.zeros(steps, dtype=np.int64) if timed else None
        self.row = np.zeros(4 * n)
        self.record_scene = record_scene
        self.scene_stride = max(1, int(round(1.0 / (sim.scene_hz * sim.dt))))
        n_scene = (steps + self.scene_stride - 1) // self.scene_stride if record_scene else 0
        self.xpos = np.zeros((n_scene, plant.model.nbody, 3))
        self.xquat = np.zeros((n_scene, plant.model.nbody, 4))

    def bind(self, controller: Controller) -> tuple[np.ndarray, np.ndarray]:
        """Make the controller's s, mu, var views of ``row`` (values kept); return (u view, row)."""
        n = self.n
        controller.bind_outputs(self.row[n : 2 * n], self.row[2 * n : 3 * n], self.row[3 * n :])
        return self.row[:n], self.row

    def scene_row(self, j: int, d) -> None:
        self.xpos[j] = d.xpos
        self.xquat[j] = d.xquat
