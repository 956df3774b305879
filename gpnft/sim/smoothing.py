"""Zero-phase smoothing of Algorithm 1's measured labels (training is offline, so the filter may look ahead).

With a sensor model the label of step k is d_k = q''_k - H0(q_k)^-1 u_k from measured signals. The
causal chain's q''_k (a low-passed difference of a low-passed difference of encoder counts) is both
noisy and late. Offline, the whole record is known, so the label is rebuilt from the measured
positions with a filter that has no phase lag:

    a_k   = (q_m,k+1 - 2 q_m,k + q_m,k-1) / dt²             (central second difference, k = 1..m-2)
    raw_k = a_k - H0(q_m,k)^-1 u_k
    d̃    = L[raw]                                            (L zero-phase, applied along time per axis)

L is linear and time-invariant, so L[a] - L[H0^-1 u] = L[raw]: filtering the acceleration and the
input term by the same L keeps them consistent; the control's high-frequency content, present in
both q'' and H0^-1 u, cancels in the label before L instead of leaving one of the two unfiltered.
The true d is smooth in state and time except for (H^-1 - H0^-1) u at the control's own chatter
frequencies, which encoder counts cannot resolve; L drops that part with the noise. With MuJoCo's
semi-implicit Euler step, the central second difference of the exact positions is exactly q''_k
(q_k+1 - q_k = dt q'_k+1 and q'_k+1 - q'_k = dt q''_k), so without sensor errors raw = d exactly.

L is a Savitzky-Golay fit (scipy.signal.savgol_filter) of degree ``polyorder`` over a centred window
of ``window_s`` seconds, evaluated at the window's centre: zero phase, and exact on polynomials of
that degree; at the record's two ends the fit of the first / last window is used (``mode="interp"``).
"""

from __future__ import annotations

import numpy as np


def central_second_difference(q: np.ndarray, dt: float) -> np.ndarray:
    """(q_k+1 - 2 q_k + q_k-1) / dt² for k = 1..m-2: (m - 2, n) from q (m, n)."""
    return (q[2:] - 2.0 * q[1:-1] + q[:-2]) / (dt * dt)


def window_points(window_s: float, dt: float, polyorder: int) -> int:
    """The odd number of samples of a window_s window (at least polyorder + 2)."""
    return max(polyorder + 2 | 1, int(round(window_s / dt)) | 1)


def zero_phase(x: np.ndarray, dt: float, window_s: float, polyorder: int) -> np.ndarray:
    """x (m, n) smoothed along axis 0 by a centred Savitzky-Golay fit (no phase lag)."""
    from scipy.signal import savgol_filter

    w = window_points(window_s, dt, polyorder)
    if w > len(x):
        return x.copy()  # shorter than one window: nothing to fit
    return savgol_filter(x, w, polyorder, axis=0, mode="interp")


def smoothed_labels(q: np.ndarray, H0: np.ndarray, u: np.ndarray, dt: float, window_s: float, polyorder: int) -> np.ndarray:
    """d̃_k for k = 1..m-2 from measured positions q (m, n), nominal mass matrices H0 (m, n, n), torques u (m, n)."""
    a = central_second_difference(q, dt)
    hinv_u = np.linalg.solve(H0[1:-1], u[1:-1][..., None])[..., 0]
    return zero_phase(a - hinv_u, dt, window_s, polyorder)
