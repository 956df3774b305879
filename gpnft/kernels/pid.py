"""PID (gpnft/controllers/pid.py) in one compiled call, bit for bit its NumPy path.

Per axis, in the NumPy path's order: e = q - q_d, e' = q' - q_d', raw = (Kp e + Kd e') + Ki ∫e,
u = clip(-raw) (NumPy's maximum, then minimum: the caller checks that this is np.clip for its limits),
and ∫e += (e dt) · [u = -raw or e raw < 0] (conditional integration). No pow, no libm call: the
two paths are the same IEEE operations (tests/test_kernels.py compares them bit for bit).
"""

from __future__ import annotations

import numpy as np

from .jit import kernel
from .law25 import _maximum, _minimum, tracking_errors

# rows of the gains array G (5, n)
KP, KI, KD, ULOW, UHIGH = range(5)


def gains(kp: np.ndarray, ki: np.ndarray, kd: np.ndarray, u_low: np.ndarray, u_high: np.ndarray) -> np.ndarray:
    """G (5, n) for :func:`pid`."""
    return np.ascontiguousarray(np.stack([kp, ki, kd, u_low, u_high]).astype(float))


@kernel
def pid(data, G, integral, u, dt):
    """u (n,) from the StepInput block ``data``; the integral (n,) advances in place."""
    n = u.shape[0]
    for i in range(n):
        e, ed = tracking_errors(data, n, i)
        raw = G[KP, i] * e + G[KD, i] * ed
        raw = raw + G[KI, i] * integral[i]
        ui = _minimum(_maximum(-raw, G[ULOW, i]), G[UHIGH, i])
        u[i] = ui
        free = ui == -raw or e * raw < 0.0
        integral[i] += (e * dt) * (1.0 if free else 0.0)
