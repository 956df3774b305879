"""The interface every controller fits (NFTTSM, GP-NFTTSM, PID, ESO-NTSM, ANFTSM).

The simulation owns one :class:`StepInput` whose arrays it refreshes in place every step; a
controller reads it and writes the generalised force into a preallocated ``u`` buffer. Nothing
in :meth:`Controller.compute` should allocate: buffers are made in :meth:`Controller.reset`.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np


@dataclass
class StepInput:
    """What a controller may use at step k (all arrays updated in place; units SI).

    q, qd: measured position and velocity, shape (n,). qdd_last: the acceleration measured
    on the previous step (the current one depends on the u being computed), shape (n,).
    qr, qrd, qrdd: reference and its derivatives, shape (n,). H0: nominal mass matrix (n, n).
    bias0: nominal C0 q' + g0, shape (n,). t: time (s).
    truth: the same quantities of the true state when a sensor model is on (itself otherwise);
    only diagnostic bounds (oracle-nfttsm) may read it, never a controller meant for a robot.

    The arrays are views of one block ``data`` = [q, qd, qdd_last, H0, qr, qrd, qrdd, bias0], so
    that groups of them are single arrays too: ``pos_vel`` (2, n) = [q; qd], ``ref`` (3, n) =
    [qr; qrd; qrdd], ``ref_pos_vel`` (2, n) = [qr; qrd], ``sample`` = [q, qd, qdd_last, H0] flat (what
    the loop records of a step). Write into them in place; never rebind them.
    """

    n: int
    t: float = 0.0

    def __post_init__(self) -> None:
        n = self.n
        self.data = np.zeros(7 * n + n * n)
        state = self.data[: 3 * n].reshape(3, n)
        self.q, self.qd, self.qdd_last = state
        self.pos_vel = state[:2]
        self.H0 = self.data[3 * n : 3 * n + n * n].reshape(n, n)
        self.sample = self.data[: 3 * n + n * n]
        self.ref = self.data[3 * n + n * n : 6 * n + n * n].reshape(3, n)
        self.qr, self.qrd, self.qrdd = self.ref
        self.ref_pos_vel = self.ref[:2]
        self.bias0 = self.data[6 * n + n * n :]
        self.truth = self


class Controller(ABC):
    """A tracking controller. Subclasses set ``name`` and implement ``reset``/``compute``.

    After ``compute``, ``self.s`` holds the sliding variable (NaN for controllers without
    one), and ``self.mu``/``self.var`` the disturbance estimate and its variance (NaN when
    the controller has none). ``compute`` reaches them through these attributes at every call
    (the loop replaces them after ``reset`` with views of its record row: :meth:`bind_outputs`).
    """

    name: str = "controller"
    has_surface: bool = True
    has_estimate: bool = False
    estimator = None  # the Estimator of d it uses (gpnft/controllers/estimators.py), if any

    def reset(self, n: int, dt: float, u_low: np.ndarray, u_high: np.ndarray) -> None:
        self.n = n
        self.dt = dt
        self.u_low = np.asarray(u_low, dtype=float).copy()
        self.u_high = np.asarray(u_high, dtype=float).copy()
        self.s = np.full(n, np.nan)
        self.mu = np.full(n, np.nan)
        self.var = np.full(n, np.nan)

    @abstractmethod
    def compute(self, x: StepInput, u: np.ndarray) -> None:
        """Write the generalised force (N or N m, already within the actuator limits) into u."""

    def bind_outputs(self, s: np.ndarray, mu: np.ndarray, var: np.ndarray) -> None:
        """Keep s, mu, var in the given (n,) arrays from now on (their values are copied in)."""
        s[:] = self.s
        mu[:] = self.mu
        var[:] = self.var
        self.s, self.mu, self.var = s, mu, var

    def params(self) -> dict:
        """The controller's parameters, for metrics and recordings."""
        return {}


def clip_by_max_min(u_low: np.ndarray, u_high: np.ndarray) -> bool:
    """Whether maximum then minimum equals np.clip for these limits: always except at a bound of ±0
    (signed zeros), where a law keeps np.clip itself (the compiled laws clip by maximum, then minimum)."""
    return bool(np.all(u_low != 0.0) and np.all(u_high != 0.0))
