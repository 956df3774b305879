"""A diagnostic compensator: the true lumped disturbance, one step late.

d_{k-1} = q''_{k-1} - H0(q_{k-1})^-1 u_{k-1} is exactly what a perfect GP could predict from the
last measurement; NFTTSM with it ("oracle-nfttsm") bounds what any learned compensation can give.
"""

from __future__ import annotations

import numpy as np

from .base import StepInput


class OneStepLateTruth:
    def prepare(self, n: int) -> None:
        self._H = np.eye(n)
        self._u = np.zeros(n)
        self._first = True

    def predict_step(self, x: StepInput, mean_out: np.ndarray, var_out: np.ndarray) -> None:
        if self._first:
            mean_out[:] = 0.0
            self._first = False
        else:
            mean_out[:] = x.qdd_last - np.linalg.solve(self._H, self._u)  # diagnostic only: allocates
        var_out[:] = 0.0

    def after_step(self, x: StepInput, u: np.ndarray) -> None:
        self._H[:] = x.H0
        self._u[:] = u
