"""PID on the tracking error, with conditional integration (no wind-up under saturation)."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from ..config.checks import check as _check
from ..config.checks import nonneg
from ..config.sections import controller_section
from ..kernels import pid as pid_kernel
from .base import Controller, StepInput, clip_by_max_min
from .registry import Law, register_law


@controller_section("pid", required=True)
@dataclass(frozen=True)
class PIDConfig:
    kp: list[float] = field(metadata=_check(nonneg))
    ki: list[float] = field(metadata=_check(nonneg))
    kd: list[float] = field(metadata=_check(nonneg))


class PID(Controller):
    """u = -(Kp δ1 + Ki ∫δ1 dt + Kd δ2), clipped to the actuator limits.

    The integral is frozen on an axis while its command is saturated in the direction the
    integral would push further (conditional integration).
    """

    name = "pid"
    has_surface = False

    def __init__(self, cfg: PIDConfig):
        self.cfg = cfg

    def reset(self, n, dt, u_low, u_high):
        super().reset(n, dt, u_low, u_high)
        self.kp = np.asarray(self.cfg.kp, float)
        self.ki = np.asarray(self.cfg.ki, float)
        self.kd = np.asarray(self.cfg.kd, float)
        self.integral = np.zeros(n)
        self._e = np.zeros(n)
        self._ed = np.zeros(n)
        self._tmp = np.zeros(n)
        self._raw = np.zeros(n)
        self._free = np.zeros(n, dtype=bool)
        self._unwind = np.zeros(n, dtype=bool)
        self._compiled = _compiled(self.kp, self.ki, self.kd, self.u_low, self.u_high, dt)

    def compute(self, x: StepInput, u: np.ndarray) -> None:
        """One compiled call (gpnft/kernels/pid.py), or where numba is absent :meth:`compute_numpy`."""
        k = self._compiled
        if k is None:
            self.compute_numpy(x, u)
            return
        k[0](x.data, k[1], self.integral, u, self.dt)

    def compute_numpy(self, x: StepInput, u: np.ndarray) -> None:
        e, ed, tmp, raw = self._e, self._ed, self._tmp, self._raw
        np.subtract(x.q, x.qr, out=e)
        np.subtract(x.qd, x.qrd, out=ed)
        np.multiply(self.kp, e, out=raw)
        np.multiply(self.kd, ed, out=tmp)
        raw += tmp
        np.multiply(self.ki, self.integral, out=tmp)
        raw += tmp
        np.negative(raw, out=u)
        np.clip(u, self.u_low, self.u_high, out=u)
        # integrate only where the command is not clipped, or where integrating unwinds it
        np.equal(u, -raw, out=self._free)
        np.multiply(e, raw, out=tmp)
        np.less(tmp, 0.0, out=self._unwind)
        self._free |= self._unwind
        np.multiply(e, self.dt, out=tmp)
        tmp *= self._free
        self.integral += tmp

    def params(self) -> dict:
        return {"law": "PID", **asdict(self.cfg)}


def _compiled(kp, ki, kd, u_low, u_high, dt) -> tuple | None:
    """(kernel, G), compiled and run once on scratch arrays, or None when kernels are off or the
    limits include a signed zero (where np.clip and maximum-then-minimum differ: the NumPy path runs)."""
    k = pid_kernel.pid.get()
    if k is None or not clip_by_max_min(u_low, u_high):
        return None
    n = len(kp)
    G = pid_kernel.gains(np.broadcast_to(kp, (n,)), np.broadcast_to(ki, (n,)), np.broadcast_to(kd, (n,)), u_low, u_high)
    k(StepInput(n).data, G, np.zeros(n), np.zeros(n), dt)
    return k, G


register_law(
    Law("pid", "", "pid", lambda cfg, est, name: PID(cfg), {"gain": ("kp", "ki", "kd")}, ("none",),
        "PID on the tracking error, conditional integration")
)  # fmt: skip
