"""Estimators that replay the lumped disturbance of the previous step.

``OneStepLateTruth`` (oracle-nfttsm): d_{k-1} = q''_{k-1} - H0(q_{k-1})^-1 u_{k-1} from the *true*
state, exactly what a perfect GP could predict from the last sample; NFTTSM with it bounds what any
learned compensation can give. ``TimeDelayEstimate`` (tde-nfttsm): the same formula from the
*measured* signals the controller sees (Hsia & Gao 1990; Youcef-Toumi & Ito 1990), the practical
method on a real robot; with the sensor model off the two coincide.
"""

from __future__ import annotations

import mujoco
import numpy as np

from .base import StepInput
from .estimators import NoEstimate
from .registry import EstimatorKind, register_estimator


class TimeDelayEstimate(NoEstimate):
    """d̂_k = q''_{k-1} - H0(q_{k-1})^-1 u_{k-1} from measured signals; 0 at the first step.

    H0 is symmetric positive definite: H0^-1 u is solved through MuJoCo's in-place Cholesky
    routines, so a step allocates nothing. With ``truth`` the signals are the true state's
    (``StepInput.truth``, the simulation's exact q'' and H0): the oracle.
    """

    def __init__(self, truth: bool = False):
        self.truth = truth
        self.name = "oracle" if truth else "tde"

    def prepare(self, n: int, dt: float = 0.0, u_low=None, u_high=None) -> None:
        self._L = np.zeros((n, n))
        self._Hinv_u = np.zeros(n)
        self._first = True

    def _signals(self, x: StepInput) -> StepInput:
        return x.truth if self.truth else x

    def predict_step(self, x: StepInput, mean_out: np.ndarray, var_out: np.ndarray) -> None:
        if self._first:
            mean_out[:] = 0.0
            self._first = False
        else:
            np.subtract(self._signals(x).qdd_last, self._Hinv_u, out=mean_out)
        var_out[:] = 0.0

    def after_step(self, x: StepInput, u: np.ndarray, a: np.ndarray | None = None) -> None:
        self._L[:] = self._signals(x).H0
        mujoco.mju_cholFactor(self._L, 0.0)
        mujoco.mju_cholSolve(self._Hinv_u, self._L, u)


def OneStepLateTruth() -> TimeDelayEstimate:  # noqa: N802 - named as the estimator it builds
    """The oracle: :class:`TimeDelayEstimate` on the true state."""
    return TimeDelayEstimate(truth=True)


register_estimator(
    EstimatorKind("tde", lambda sc, gp: TimeDelayEstimate(truth=False), False, (),
                  "time-delay estimate d̂_k = d_k-1 from the measured signals")
)  # fmt: skip
register_estimator(
    EstimatorKind("oracle", lambda sc, gp: TimeDelayEstimate(truth=True), False, (),
                  "d_k-1 from the true state: the exact-information bound")
)  # fmt: skip
