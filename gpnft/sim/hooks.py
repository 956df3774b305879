"""Per-step hooks the plant and the sensor model give the closed loop, built once per run.

``external_forces`` writes the plant's forces beyond the scenario's u_d(t) (which the loop
applies itself), as the plant's kind declares them (e.g. a payload's mass and inertia).
``sensor_hook`` gives the controller's :class:`StepInput`, the true state's (the same object
without a sensor model) and, with one, the call that fills the measured state from the true one.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ..config import Scenario
from ..controllers.base import StepInput
from ..plants.base import Plant
from ..plants.kinds import PLANT_KINDS
from ..plants.sensors import Sensors


def external_forces(plant: Plant, t: np.ndarray, source: str) -> Callable[[int], None] | None:
    """``forces(k)`` writing step k's external forces into MuJoCo's buffers (None if there are none):
    the plant kind's ``external_forces`` hook (gpnft/plants/kinds.py), built once per run on the time grid t."""
    hook = PLANT_KINDS[plant.kind].external_forces
    return None if hook is None else hook(plant, t, source)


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
