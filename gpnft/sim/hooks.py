"""Per-step hooks the plant and the sensor model give the closed loop, built once per run.

``external_forces`` writes the plant's forces beyond the scenario's u_d(t) (which the loop
applies itself): the Clohessy-Wiltshire terms on the chaser, the payload's mass and inertia.
``sensor_hook`` gives the controller's :class:`StepInput`, the true state's (the same object
without a sensor model) and, with one, the call that fills the measured state from the true one.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..config import Scenario
from ..config.formula import Formula
from ..controllers.base import StepInput
from ..errors import ConfigError
from ..plants.base import Plant
from ..plants.sensors import Sensors


def external_forces(plant: Plant, t: np.ndarray, source: str) -> Callable[[int], None] | None:
    """``forces(k)`` writing step k's external forces into MuJoCo's buffers (None if there are none).

    CW: xfrc_applied of the chaser = -(Cm e' + Gm e) (N); payload: body mass m_L(t_k) (kg) and its
    inertia m_L(t_k) times the unit sphere inertia (kg m²).
    """
    d, m = plant.data, plant.model
    qpos, qvel = d.qpos, d.qvel
    cw, pb = plant.cw, plant.payload_body
    if cw is None and pb < 0:
        return None
    if pb >= 0:
        ML = Formula(plant.payload_formula)(t)
        if np.any(ML <= 0):
            raise ConfigError(source, "plant.payload_mass", "must stay > 0 kg during the run")
        body_mass, body_inertia, unit_inertia = m.body_mass, m.body_inertia[pb], plant.payload_unit_inertia
    if cw is not None:
        xfrc = d.xfrc_applied[plant.chaser_body, :3]
        f_tmp = np.zeros(3)
        Cm_neg, Gm_neg = -cw.Cm, -cw.Gm

    def forces(k: int) -> None:
        if cw is not None:
            np.dot(Cm_neg, qvel, out=xfrc)
            np.dot(Gm_neg, qpos, out=f_tmp)
            np.add(xfrc, f_tmp, out=xfrc)
        if pb >= 0:
            body_mass[pb] = ML[k]
            body_inertia[:] = unit_inertia * ML[k]

    return forces


def sensor_hook(
    scenario: Scenario, plant: Plant, nominal: Callable[..., None]
) -> tuple[StepInput, StepInput, Callable[[], None] | None]:
    """(x, xs, sense): the controller's input x, the true state's xs, and ``sense()`` (None without sensors).

    ``sense()`` evaluates the nominal model at the true state (for d_true) and writes the measured
    q, q', q''_{k-1} of this step into x (the loop has copied the true q, q' into xs).
    """
    n = plant.n
    x = StepInput(n)
    if not scenario.sensors.enabled:
        return x, x, None
    d = plant.data
    xs = x.truth = StepInput(n)
    sens = Sensors.for_plant(scenario.sensors, plant.model, n, scenario.simulation.dt)
    sens.reset(d.qpos, d.qvel)
    measure, qpos, qvel = sens.measure, d.qpos, d.qvel

    def sense() -> None:
        nominal(xs.q, xs.qd, xs.H0, xs.bias0)
        measure(qpos, qvel, x.q, x.qd, x.qdd_last)

    return x, xs, sense
