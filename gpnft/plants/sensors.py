"""What a real controller measures: encoder quantisation, noise, delay, filtered differences.

The simulation hands the true state to :meth:`Sensors.measure` once per control step, before the
controller runs; it writes the measured q, q' and the last acceleration estimate q''_{k-1} in
place. Signal chain per axis j (SI units, dt the control step):

1. delay: the sample read at step k is the true (q, q') of step max(k - delay_steps, 0);
2. position: q_m = Q(q + w_q), w_q ~ N(0, position_noise²), Q(x) = res * round(x / res) with
   res = 2π / counts_per_rev (hinge joints, rad) or 1 / counts_per_metre (slide joints, m),
   no rounding when the count is 0 — a mid-tread quantiser, error within ±res/2;
3. velocity: ``direct`` v_raw = q' + w_v, w_v ~ N(0, velocity_noise²); ``difference``
   v_raw = (q_m,k - q_m,k-1) / dt; then v = LP(v_raw, velocity_cutoff_hz);
4. acceleration: a_k = LP((v_k - v_k-1) / dt, acceleration_cutoff_hz), the estimate of q''_{k-1}.

LP is the first-order low-pass τ y' + y = x discretised by backward Euler,
y_k = y_k-1 + a (x_k - y_k-1), a = dt / (τ + dt), τ = 1 / (2π f_c); f_c = 0 passes x through.
At k = 0 the filters start at the first sample, the velocity estimate at the measured q'(0)
(for ``difference``: the true q'(0), the controller starts from a known state) and the
acceleration at 0. The noise is drawn from ``numpy.random.default_rng(seed)``; nothing in
:meth:`Sensors.measure` allocates.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from ..config import SensorsConfig


def lowpass_gain(cutoff_hz: float, dt: float) -> float:
    """a of y_k = y_k-1 + a (x_k - y_k-1) for a first-order low-pass at cutoff_hz (1 = no filter)."""
    if cutoff_hz <= 0.0:
        return 1.0
    tau = 1.0 / (2.0 * math.pi * cutoff_hz)
    return dt / (tau + dt)


def resolutions(cfg: SensorsConfig, joint_types: np.ndarray) -> np.ndarray:
    """Position resolution per axis (rad or m; 0 = not quantised) from the joints' MuJoCo types."""
    res = np.zeros(len(joint_types))
    for j, jt in enumerate(joint_types):
        if jt == mujoco.mjtJoint.mjJNT_HINGE and cfg.counts_per_rev > 0:
            res[j] = 2.0 * math.pi / cfg.counts_per_rev
        elif jt == mujoco.mjtJoint.mjJNT_SLIDE and cfg.counts_per_metre > 0:
            res[j] = 1.0 / cfg.counts_per_metre
    return res


def joint_types(model: mujoco.MjModel, n: int) -> np.ndarray:
    """The MuJoCo joint type of each of the first n degrees of freedom."""
    return np.asarray(model.jnt_type[model.dof_jntid[:n]])


class Sensors:
    """The measurement model of one run (call :meth:`reset` before each run)."""

    def __init__(self, cfg: SensorsConfig, n: int, dt: float, resolution: np.ndarray):
        self.cfg = cfg
        self.n = n
        self.dt = dt
        self.res = np.asarray(resolution, dtype=float).copy()
        self.quantised = bool(np.any(self.res > 0))
        self._res_safe = np.where(self.res > 0, self.res, 1.0)
        self._res_mask = self.res > 0
        self.sigma_q = np.asarray(cfg.position_noise, dtype=float)
        self.sigma_v = np.asarray(cfg.velocity_noise, dtype=float)
        self.noisy_q = bool(np.any(self.sigma_q > 0))
        self.noisy_v = cfg.velocity == "direct" and bool(np.any(self.sigma_v > 0))
        self.difference = cfg.velocity == "difference"
        self.a_v = lowpass_gain(cfg.velocity_cutoff_hz, dt)
        self.a_a = lowpass_gain(cfg.acceleration_cutoff_hz, dt)
        self.delay = cfg.delay_steps
        D = self.delay + 1
        self._ring_q = np.zeros((D, n))
        self._ring_qd = np.zeros((D, n))
        self._w = np.zeros(n)
        self._tmp = np.zeros(n)
        self._qm_prev = np.zeros(n)
        self._v = np.zeros(n)
        self._v_prev = np.zeros(n)
        self._a = np.zeros(n)
        self._k = 0
        self.rng = np.random.default_rng(cfg.seed)

    @classmethod
    def for_plant(cls, cfg: SensorsConfig, model: mujoco.MjModel, n: int, dt: float) -> Sensors:
        return cls(cfg, n, dt, resolutions(cfg, joint_types(model, n)))

    def reset(self, q0: np.ndarray, qd0: np.ndarray) -> None:
        """Fill the delay line with the initial state and reseed the noise."""
        self._ring_q[:] = q0
        self._ring_qd[:] = qd0
        self._k = 0
        self.rng = np.random.default_rng(self.cfg.seed)

    def quantise(self, x: np.ndarray, out: np.ndarray) -> None:
        """out = res * round(x / res) on quantised axes, x elsewhere (in place safe)."""
        np.divide(x, self._res_safe, out=self._tmp)
        np.rint(self._tmp, out=self._tmp)
        self._tmp *= self._res_safe
        np.copyto(out, x)
        np.copyto(out, self._tmp, where=self._res_mask)

    def measure(self, q: np.ndarray, qd: np.ndarray, q_out: np.ndarray, qd_out: np.ndarray, qdd_out: np.ndarray) -> None:
        """Measured q, q' and the estimate of q''_{k-1} at this step from the true q, q' (all (n,))."""
        D = self.delay + 1
        k = self._k
        slot = k % D
        self._ring_q[slot] = q
        self._ring_qd[slot] = qd
        old = (k + 1) % D  # the sample of step k - delay (the initial state while k < delay)
        dq, dqd = self._ring_q[old], self._ring_qd[old]
        # position
        if self.noisy_q:
            self.rng.standard_normal(out=self._w)
            self._w *= self.sigma_q
            self._w += dq
            self.quantise(self._w, q_out)
        elif self.quantised:
            self.quantise(dq, q_out)
        else:
            q_out[:] = dq
        # velocity (raw), then the low-pass
        v, vp = self._v, self._v_prev
        vp[:] = v
        if k == 0:
            v[:] = dqd
            if self.noisy_v:
                self.rng.standard_normal(out=self._w)
                self._w *= self.sigma_v
                v += self._w
        else:
            if self.difference:
                np.subtract(q_out, self._qm_prev, out=self._tmp)
                self._tmp *= 1.0 / self.dt
            else:
                self._tmp[:] = dqd
                if self.noisy_v:
                    self.rng.standard_normal(out=self._w)
                    self._w *= self.sigma_v
                    self._tmp += self._w
            self._tmp -= v
            self._tmp *= self.a_v
            v += self._tmp
        self._qm_prev[:] = q_out
        qd_out[:] = v
        # acceleration: low-passed backward difference of the measured velocity
        a = self._a
        if k == 0:
            a[:] = 0.0
        else:
            np.subtract(v, vp, out=self._tmp)
            self._tmp *= 1.0 / self.dt
            if k == 1:
                a[:] = self._tmp
            else:
                self._tmp -= a
                self._tmp *= self.a_a
                a += self._tmp
        qdd_out[:] = a
        self._k = k + 1
