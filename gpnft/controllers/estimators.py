"""Estimators of the lumped disturbance d = q'' - H0(q)^-1 u that a control law compensates.

Every law of gpnft whose command is u = ±H0(q) v (laws (25) and (41)) sees the plant, per axis, as

    q'' = a + d,   a = H0(q)^-1 u   (the nominal acceleration the law commands),

so one estimate d̂ of d serves either law (docs/theory.md, "law × estimator"). An
:class:`Estimator` is called twice per step, allocation-free:

- :meth:`Estimator.predict_step` before the law: writes d̂_k and its variance (n,) into the
  controller's ``mu``/``var`` buffers;
- :meth:`Estimator.after_step` after it: receives the applied (clipped) u_k and the law's unclipped
  nominal acceleration a_k (= H0^-1 u_k when no actuator saturated), so a model of the loop
  (TDE, the ESO, an online GP) can advance.

Kinds (``gpnft.controllers.registry`` names them): ``none`` (d̂ = 0), ``gp`` (the GP's mean and
variance), ``tde`` and ``oracle`` (d_k-1 from measured / true signals, gpnft/controllers/oracle.py),
``eso`` (a third-order extended state observer, gpnft/controllers/eso.py) and ``gp+eso``, the ESO
on the GP's residual:

    d = μ_GP + r,   z1' = z2 + 3ω e,   z2' = z3 + μ_GP + a + 3ω² e,   z3' = ω³ e,   e = q - z1,
    d̂ = μ_GP + z3.

The GP's mean is fed forward into the observer's model, so z3 estimates only the residual
r = d - μ_GP. The observer error ε = (q - z1, q' - z2, r - z3) obeys the same equations as the plain
ESO's with d replaced by r: ε' = A ε + (0, 0, r'), A with all three poles at -ω. With an exact GP
(r = 0) the observer stays on the state and z3 stays 0; a constant residual is learnt with the
designed bandwidth ω, ε3(t) = r e^(-ωt) (1 + ωt + (ωt)²/2) (explicit Euler: poles at 1 - ω dt,
see tests/test_estimators.py). The reported variance is the GP's: it measures how far the data
are, not the observer's error, and law (41), which has no K_GP term, does not use it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import numpy as np

from .base import StepInput
from .eso import ESO
from .registry import EstimatorKind, register_estimator


class Estimator(Protocol):
    """Estimate of d (n,) per step; see the module docstring for the call order."""

    name: str

    def prepare(self, n: int, dt: float, u_low: np.ndarray, u_high: np.ndarray) -> None:
        """Reset before a run: n axes, control step dt (s), actuator limits (n,)."""

    def predict_step(self, x: StepInput, mean_out: np.ndarray, var_out: np.ndarray) -> None:
        """Write d̂_k and its variance (n,) from what the controller sees at step k."""

    def after_step(self, x: StepInput, u: np.ndarray, a: np.ndarray) -> None:
        """The applied u_k (n,) and the law's unclipped nominal acceleration a_k (n,)."""

    def info(self) -> dict | None:
        """What the recording stores about the estimator (the GP's meta), or None."""

    def series(self, steps: int) -> dict:
        """Extra per-step series for the recording (name -> (labels, array (steps, m)))."""


class NoEstimate:
    name = "none"

    def prepare(self, n, dt, u_low, u_high) -> None:
        self.n = n

    def predict_step(self, x, mean_out, var_out) -> None:
        mean_out[:] = 0.0
        var_out[:] = 0.0

    def after_step(self, x, u, a) -> None:
        return None

    def info(self) -> dict | None:
        return None

    def series(self, steps: int) -> dict:
        return {}


class StepGP(Protocol):
    """A GP model as the loop calls it, each step, through :class:`GPEstimate`.

    Every GP method's model (gpnft/gp/methods.py: exact, sparse, online, or one registered later)
    satisfies it; the full GP-model protocol, with its file format, save and load, is
    ``gpnft.gp.methods.GPModelProtocol``, which extends this one. A class that names it as a base
    inherits the defaults below (it does not learn, no extra series).
    """

    method: str  # its gp.method name
    variance_every: int = 1  # the variance is recomputed every k steps (held in between)
    learns: bool = False  # True: after_step(x, u) receives every step's applied u (the online GP learns from the labels)

    def prepare(self, n: int) -> None:
        """Preallocate the per-step buffers for n axes (and reset any state learnt in a run)."""
        raise NotImplementedError

    def predict_step(self, x: StepInput, mean_out: np.ndarray, var_out: np.ndarray) -> None:
        """Write the mean of d and its variance (n,) at the current step, allocation-free."""
        raise NotImplementedError

    def after_step(self, x: StepInput, u: np.ndarray) -> None:
        """The applied u_k (n,) after the law (called only when ``learns``)."""
        return None

    def law_after_step(self) -> Callable[[StepInput, np.ndarray, np.ndarray], None] | None:
        """After :meth:`prepare`: a direct ``Estimator.after_step(x, u, a)`` (a learner's compiled label step), or
        None (then :meth:`after_step` is called when ``learns``)."""
        return None

    def info(self) -> dict | None:
        """What the recording stores about the model (its metadata and hyperparameters), or None."""
        return None

    def series(self, steps: int) -> dict:
        """Extra per-step series for the recording (name -> (labels, array (steps, m))); {} if none."""
        return {}


class GPEstimate(NoEstimate):
    """A GP model (:class:`StepGP`: exact, sparse, online, ...) as an estimator: its mean and variance of d."""

    name = "gp"

    def __init__(self, model: StepGP):
        self.model = model
        self._learns = model.learns  # the online GP takes each step's label

    def prepare(self, n, dt, u_low, u_high) -> None:
        self.model.prepare(n)
        self.predict_step = self.model.predict_step  # one call less per step
        direct = self.model.law_after_step() if self._learns else None  # the online GP's compiled label step
        if direct is not None:
            self.after_step = direct
        else:
            self.__dict__.pop("after_step", None)

    def predict_step(self, x, mean_out, var_out) -> None:
        self.model.predict_step(x, mean_out, var_out)

    def after_step(self, x, u, a) -> None:
        if self._learns:
            self.model.after_step(x, u)

    def info(self) -> dict | None:
        return self.model.info()

    def series(self, steps: int) -> dict:
        return self.model.series(steps)


def as_estimator(obj: Estimator | StepGP | None) -> Estimator | None:
    """An Estimator as it is; a GP model (:class:`StepGP`) wrapped in :class:`GPEstimate`; None."""
    if obj is None or isinstance(obj, NoEstimate):
        return obj
    return GPEstimate(obj)


class ESOEstimate(NoEstimate):
    """The extended state observer's z3, optionally on the residual of a GP fed forward (``gp``)."""

    def __init__(self, bandwidth: float, gp: GPEstimate | None = None):
        self.bandwidth = bandwidth
        self.gp = gp
        self.name = "gp+eso" if gp is not None else "eso"

    def prepare(self, n, dt, u_low, u_high) -> None:
        self.n = n
        self.eso = ESO(n, self.bandwidth, dt)
        self.u_low = np.asarray(u_low, dtype=float)
        self.u_high = np.asarray(u_high, dtype=float)
        self._sat = np.zeros(n, dtype=bool)
        self._sat2 = np.zeros(n, dtype=bool)
        self._b = np.zeros(n)
        self._mu_gp = np.zeros(n)
        if self.gp is not None:
            self.gp.prepare(n, dt, u_low, u_high)
        self._compiled = _compiled_observer(self.bandwidth, dt, n, self.u_low, self.u_high) if self.gp is None else None

    def predict_step(self, x, mean_out, var_out) -> None:
        if not self.eso.started:
            self.eso.start(x.q, x.qd)
        if self.gp is None:
            np.copyto(mean_out, self.eso.z3)
            var_out[:] = 0.0
            return
        self.gp.predict_step(x, self._mu_gp, var_out)
        np.add(self._mu_gp, self.eso.z3, out=mean_out)

    def after_step(self, x, u, a) -> None:
        # the observer's input b = H0^-1 u_applied: a itself unless an actuator saturated
        b = self._b
        k = self._compiled
        if k is not None:  # compiled (gpnft/kernels/law41.py); only a saturated step solves here
            update, update_b, C = k
            if not update(x.data, C, self.eso.Z, u, a):
                b[:] = np.linalg.solve(x.H0, u)
                update_b(x.data, C, self.eso.Z, b)
            return
        np.less_equal(u, self.u_low, out=self._sat)
        np.greater_equal(u, self.u_high, out=self._sat2)
        self._sat |= self._sat2
        if self._sat.any():
            b[:] = np.linalg.solve(x.H0, u)
        else:
            np.copyto(b, a)
        if self.gp is not None:
            b += self._mu_gp  # the GP's mean fed forward: z3 estimates d - μ_GP
            self.gp.after_step(x, u, a)
        self.eso.update(x.q, b)

    def info(self) -> dict | None:
        return self.gp.info() if self.gp is not None else None

    def series(self, steps: int) -> dict:
        return self.gp.series(steps) if self.gp is not None else {}


def _compiled_observer(bandwidth: float, dt: float, n: int, u_low: np.ndarray, u_high: np.ndarray) -> tuple | None:
    """(eso_update, eso_update_b, C) of gpnft/kernels/law41.py, compiled and run once on scratch arrays,
    or None when kernels are off."""
    from ..kernels import law41

    update, update_b = law41.eso_update.get(), law41.eso_update_b.get()
    if update is None:
        return None
    C = law41.observer_constants(bandwidth, dt, n, u_low, u_high)
    scratch, Z, one = StepInput(n), np.zeros((3, n)), np.zeros(n)
    update(scratch.data, C, Z, one, one)
    update_b(scratch.data, C, Z, one)
    return update, update_b, C


def _eso(scenario, gp) -> ESOEstimate:
    return ESOEstimate(scenario.controllers.eso_ntsm.observer_bandwidth, gp=GPEstimate(gp) if gp is not None else None)


for _kind in (
    EstimatorKind("none", lambda sc, gp: None, False, (), "no estimate: d̂ = 0"),
    EstimatorKind("gp", lambda sc, gp: GPEstimate(gp), True, (),
                  "the GP's mean and variance of d (gp section: exact, sparse or online)"),
    EstimatorKind("eso", _eso, False, ("eso_ntsm",), "third-order ESO, bandwidth controllers.eso_ntsm.observer_bandwidth"),
    EstimatorKind("gp+eso", _eso, True, ("eso_ntsm",), "GP mean plus an ESO on the GP's residual d - μ_GP"),
):  # fmt: skip
    register_estimator(_kind)
