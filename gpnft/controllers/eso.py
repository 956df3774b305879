"""Third-order linear extended state observer (ESO), one per axis.

Plant per axis: q'' = b + d with b = (H0^-1 u)_j known and d the lumped disturbance. States
z1 ~ q, z2 ~ q', z3 ~ d; observer poles all at -ω (bandwidth-parameterised, Gao 2003):

    e = q - z1;  z1' = z2 + 3ω e;  z2' = z3 + b + 3ω² e;  z3' = ω³ e

integrated with explicit Euler at the control step (stable for ω dt well below 1).
"""

from __future__ import annotations

import numpy as np


class ESO:
    def __init__(self, n: int, bandwidth: float, dt: float):
        self.w = bandwidth
        self.dt = dt
        self.Z = np.zeros((3, n))  # [z1; z2; z3] (the compiled update's array: gpnft/kernels/law41.py)
        self.z1, self.z2, self.z3 = self.Z
        self._e = np.zeros(n)
        self._tmp = np.zeros(n)
        self.started = False

    def start(self, q: np.ndarray, qd: np.ndarray) -> None:
        self.z1[:] = q
        self.z2[:] = qd
        self.z3[:] = 0.0
        self.started = True

    def update(self, q: np.ndarray, b: np.ndarray) -> None:
        """Advance one step with the measured q (n,) and the known input term b (n,)."""
        w, dt, e, tmp = self.w, self.dt, self._e, self._tmp
        np.subtract(q, self.z1, out=e)
        # z1 += dt (z2 + 3ω e)
        np.multiply(e, 3.0 * w, out=tmp)
        tmp += self.z2
        tmp *= dt
        # z2 += dt (z3 + b + 3ω² e), z3 += dt ω³ e (all from the old states)
        self.z1 += tmp
        np.multiply(e, 3.0 * w * w, out=tmp)
        tmp += self.z3
        tmp += b
        tmp *= dt
        self.z2 += tmp
        np.multiply(e, dt * w**3, out=tmp)
        self.z3 += tmp
