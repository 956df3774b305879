"""Cartesian references: a task-space path of a site or body turned into q_d, q_d', q_d'' by inverse kinematics.

The kinematics are known (only the dynamics are uncertain), so the IK runs on the **true** model.
It is closed-loop inverse kinematics at the acceleration level (Siciliano, "A closed-loop inverse
kinematic scheme for on-line joint-based robot control", Robotica 8, 1990; Sciavicco & Siciliano,
*Modelling and Control of Robot Manipulators*, ch. 3.7), integrated with classical Runge-Kutta on the
simulation grid::

    q'' = J# (a - J' q') + (I - J# J) (Kn (q_post - q) - Dn q' + limits(q))
    a   = x_d'' + Kd (x_d' - J q') + Kp (x_d - x)

with J the frame's MuJoCo Jacobian (position rows, plus rotation rows unless only a position is
asked for), J' q' from ``mj_jacDot``, J# = J^T (J J^T + lambda^2 I)^-1 a damped pseudo-inverse, and a
null-space posture task with a push away from the joints' range ends. q, q' are the ODE's state and q''
its right-hand side, so the three arrays are consistent by construction (up to the integrator's
O(dt^4)); the feedback terms keep the task residual at the integration error. A path that leaves the
reachable set, crosses a singularity or drives a joint out of its range is refused, naming the first
bad time and the residual.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from ..errors import GpnftError

POSITION_TOL = 1e-5  # m: a larger position residual anywhere on the path is refused
ORIENTATION_TOL = 1e-4  # rad: the same for the orientation residual
DAMPING = 1e-6  # lambda of the damped pseudo-inverse (m, rad)
TASK_OMEGA = 10.0  # rad/s: bandwidth of the task-error feedback (Kp = omega^2, Kd = 2 omega)
POSTURE_OMEGA = 5.0  # rad/s: bandwidth of the null-space posture task
LIMIT_MARGIN = 0.05  # fraction of a joint's range at each end where the null space pushes back
LIMIT_GAIN = 400.0  # 1/s^2: stiffness of that push
NEWTON_STEPS = 200  # iterations of the position-level solve for q_d(0)


class IKError(GpnftError):
    """A Cartesian path the arm cannot follow (the message names the first bad time and why)."""


@dataclass(frozen=True)
class Frame:
    """A site or a body of the model whose position (and orientation) is the task."""

    name: str
    kind: str  # "site" or "body"
    id: int

    @classmethod
    def find(cls, m: mujoco.MjModel, name: str) -> Frame:
        """Look ``name`` up as a site, else as a body; :class:`IKError` lists what exists."""
        i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, name)
        if i >= 0:
            return cls(name, "site", i)
        i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)
        if i > 0:
            return cls(name, "body", i)
        sites = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_SITE, k) for k in range(m.nsite)]
        bodies = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, k) for k in range(1, m.nbody)]
        allowed = ", ".join(n for n in [*sites, *bodies] if n)
        raise IKError(f"no site or body {name!r} (allowed: {allowed})")

    def pose(self, d: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """World position (3,) m and orientation quaternion (4,) after kinematics."""
        quat = np.zeros(4)
        if self.kind == "site":
            mujoco.mju_mat2Quat(quat, d.site_xmat[self.id])
            return d.site_xpos[self.id].copy(), quat
        return d.xpos[self.id].copy(), d.xquat[self.id].copy()


@dataclass(frozen=True)
class TaskPath:
    """The target sampled every half step (RK4 evaluates it midway): t = t0 + (h/2) * [0, 1, ..., 2K - 2].

    Position (2K - 1, 3) m and its derivatives; :func:`solve` returns q_d on t[::2] (K points).
    ``quat`` (K, 4) unit quaternions, ``w``/``wd`` (K, 3) angular velocity and acceleration in the
    world frame (rad/s, rad/s^2); all None for a position-only task.
    """

    t: np.ndarray
    p: np.ndarray
    pd: np.ndarray
    pdd: np.ndarray
    quat: np.ndarray | None = None
    w: np.ndarray | None = None
    wd: np.ndarray | None = None


@dataclass(frozen=True)
class JointPath:
    """q_d, q_d', q_d'' (K, n) and the task residuals along the path (K,), m and rad."""

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    position_residual: np.ndarray
    orientation_residual: np.ndarray


def quaternion_path(q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unit quaternions (K, 4) and world angular velocity/acceleration (K, 3) from a quaternion path.

    ``q`` need not be normalised (it is, with its derivatives); w = 2 vec(u' u*), w' = 2 vec(u'' u*).
    """
    n = np.linalg.norm(q, axis=1, keepdims=True)
    u = q / n
    dn = np.sum(u * qd, axis=1, keepdims=True)
    ud = (qd - u * dn) / n
    ddn = np.sum(ud * qd + u * qdd, axis=1, keepdims=True)
    udd = (qdd - ud * dn - u * ddn) / n - ud * dn / n
    conj = u * np.array([1.0, -1.0, -1.0, -1.0])
    return u, 2.0 * _qmul(ud, conj)[:, 1:], 2.0 * _qmul(udd, conj)[:, 1:]


def _qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise Hamilton product of (K, 4) quaternion arrays."""
    w1, x1, y1, z1 = a.T
    w2, x2, y2, z2 = b.T
    return np.stack(
        [w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
         w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2],
        axis=1,
    )  # fmt: skip


class _Kinematics:
    """The frame's pose, Jacobian and J' q' at (q, q'), preallocated (one MjData)."""

    def __init__(self, m: mujoco.MjModel, frame: Frame, orientation: bool):
        self.m, self.d, self.frame = m, mujoco.MjData(m), frame
        self.rows = 6 if orientation else 3
        self.jac = np.zeros((6, m.nv))
        self.jdot = np.zeros((6, m.nv))
        self.body = frame.id if frame.kind == "body" else int(m.site_bodyid[frame.id])

    def at(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        m, d = self.m, self.d
        d.qpos[:] = q
        d.qvel[:] = v
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_comVel(m, d)
        x, quat = self.frame.pose(d)
        jp, jr = self.jac[:3], self.jac[3:]
        kp, kr = self.jdot[:3], self.jdot[3:]
        mujoco.mj_jac(m, d, jp, jr, x, self.body)
        mujoco.mj_jacDot(m, d, kp, kr, x, self.body)
        r = self.rows
        return x, quat, self.jac[:r], self.jdot[:r] @ v


def _orientation_error(target: np.ndarray, quat: np.ndarray) -> np.ndarray:
    """Rotation vector (3,) rad, world frame, taking ``quat`` to ``target``."""
    inv, err, vel = np.zeros(4), np.zeros(4), np.zeros(3)
    mujoco.mju_negQuat(inv, quat)
    mujoco.mju_mulQuat(err, target, inv)
    if err[0] < 0:
        err = -err
    mujoco.mju_quat2Vel(vel, err, 1.0)
    return vel


_LAMBDA2 = {r: DAMPING**2 * np.eye(r) for r in (3, 6)}


def _dls(J: np.ndarray) -> np.ndarray:
    """Damped pseudo-inverse J^T (J J^T + lambda^2 I)^-1, (n, rows)."""
    return np.linalg.solve(J @ J.T + _LAMBDA2[len(J)], J).T


class _Ode:
    """Right-hand side of the acceleration-level CLIK ODE (module docstring); ``last_error`` is the task
    error (position, then rotation vector) at the state of the latest call."""

    def __init__(self, m: mujoco.MjModel, kin: _Kinematics, posture: np.ndarray):
        self.kin, self.posture = kin, posture
        self.eye = np.eye(m.nv)
        limited = m.jnt_limited.astype(bool)
        dof_jnt = m.dof_jntid
        self.lo = np.where(limited[dof_jnt], m.jnt_range[dof_jnt, 0], -np.inf)
        self.hi = np.where(limited[dof_jnt], m.jnt_range[dof_jnt, 1], np.inf)
        span = np.where(np.isfinite(self.hi - self.lo), self.hi - self.lo, 0.0)
        self.soft_lo, self.soft_hi = self.lo + LIMIT_MARGIN * span, self.hi - LIMIT_MARGIN * span
        self.kp, self.kd = TASK_OMEGA**2, 2.0 * TASK_OMEGA
        self.kpn, self.kdn = POSTURE_OMEGA**2, 2.0 * POSTURE_OMEGA

    def error(self, x, quat, k: int, path: TaskPath) -> np.ndarray:
        e = path.p[k] - x
        if path.quat is None:
            return e
        return np.concatenate([e, _orientation_error(path.quat[k], quat)])

    def __call__(self, q: np.ndarray, v: np.ndarray, target: tuple) -> np.ndarray:
        xd, xdd, pos, quat_d = target
        x, quat, J, jdv = self.kin.at(q, v)
        e = pos - x
        if quat_d is not None:
            e = np.concatenate([e, _orientation_error(quat_d, quat)])
        self.last_error = e
        a = xdd + self.kd * (xd - J @ v) + self.kp * e
        Jp = _dls(J)
        null = self.kpn * (self.posture - q) - self.kdn * v
        null += LIMIT_GAIN * (np.maximum(self.soft_lo - q, 0.0) - np.maximum(q - self.soft_hi, 0.0))
        return Jp @ (a - jdv) + (self.eye - Jp @ J) @ null


def _targets(path: TaskPath, k: int) -> tuple:
    """Target (x', x'', position, quaternion) at sample k of the half-step grid."""
    if path.quat is None:
        return path.pd[k], path.pdd[k], path.p[k], None
    return np.concatenate([path.pd[k], path.w[k]]), np.concatenate([path.pdd[k], path.wd[k]]), path.p[k], path.quat[k]


def initial_solve(m: mujoco.MjModel, frame: Frame, path: TaskPath, guess: np.ndarray, posture: np.ndarray) -> np.ndarray:
    """q with the frame on the path at t[0] (Newton steps with the damped pseudo-inverse, null space
    toward the posture); :class:`IKError` with the residual if it does not converge."""
    kin = _Kinematics(m, frame, path.quat is not None)
    ode = _Ode(m, kin, posture)
    q = np.array(guess, dtype=float)
    zero = np.zeros(m.nv)
    for _ in range(NEWTON_STEPS):
        x, quat, J, _ = kin.at(q, zero)
        e = ode.error(x, quat, 0, path)
        if np.linalg.norm(e[:3]) < 1e-12 and np.linalg.norm(e[3:]) < 1e-12:
            break
        Jp = _dls(J)
        q = q + Jp @ e + 0.1 * (ode.eye - Jp @ J) @ (posture - q)
        q = np.clip(q, ode.lo, ode.hi)
    x, quat, J, _ = kin.at(q, zero)
    e = ode.error(x, quat, 0, path)
    _check(path, 0, e)
    return q


def _check(path: TaskPath, k: int, e: np.ndarray) -> None:
    rp = float(np.linalg.norm(e[:3]))
    ro = float(np.linalg.norm(e[3:])) if e.size > 3 else 0.0
    if not (rp <= POSITION_TOL and ro <= ORIENTATION_TOL):
        what = (
            f"position residual {rp * 1e3:.3g} mm"
            if not rp <= POSITION_TOL
            else f"orientation residual {math.degrees(ro):.3g} deg"
        )
        raise IKError(
            f"the path is unreachable or singular: {what} at t = {path.t[k]:g} s "
            f"(tolerance {POSITION_TOL * 1e3:g} mm, {math.degrees(ORIENTATION_TOL):.3g} deg)"
        )


def solve(m: mujoco.MjModel, frame: Frame, path: TaskPath, q0: np.ndarray, posture: np.ndarray) -> JointPath:
    """Joint references along ``path`` from q_d(0) = ``q0`` (already on the path, :func:`initial_solve`).

    q_d'(0) is the minimum-norm joint velocity of the task velocity. Raises :class:`IKError` at the first
    grid point where a residual exceeds :data:`POSITION_TOL`/:data:`ORIENTATION_TOL`, a joint leaves its
    range, or the solution stops being finite.
    """
    kin = _Kinematics(m, frame, path.quat is not None)
    f = _Ode(m, kin, np.asarray(posture, dtype=float))
    K, n = (len(path.t) + 1) // 2, m.nv
    Q, V, A = np.zeros((K, n)), np.zeros((K, n)), np.zeros((K, n))
    res_p, res_o = np.zeros(K), np.zeros(K)
    q = np.array(q0, dtype=float)
    _, _, J, _ = kin.at(q, np.zeros(n))
    v = _dls(J) @ _targets(path, 0)[0]
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, int(m.dof_jntid[i])) for i in range(n)]
    for k in range(K):
        a = f(q, v, _targets(path, 2 * k))
        e = f.last_error
        res_p[k] = np.linalg.norm(e[:3])
        res_o[k] = np.linalg.norm(e[3:]) if e.size > 3 else 0.0
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(a))):
            raise IKError(f"the path is singular: the joint solution stops being finite at t = {path.t[2 * k]:g} s")
        _check(path, 2 * k, e)
        out = np.flatnonzero((q < f.lo) | (q > f.hi))
        if out.size:
            i = int(out[0])
            raise IKError(
                f"the path drives joint '{names[i]}' to {q[i]:.4g}, outside its range [{f.lo[i]:.4g}, {f.hi[i]:.4g}], "
                f"at t = {path.t[2 * k]:g} s"
            )
        Q[k], V[k], A[k] = q, v, a
        if k + 1 == K:
            break
        h = path.t[2 * k + 2] - path.t[2 * k]
        tm, t1 = _targets(path, 2 * k + 1), _targets(path, 2 * k + 2)
        k1v, k1a = v, a
        k2v = v + 0.5 * h * k1a
        k2a = f(q + 0.5 * h * k1v, k2v, tm)
        k3v = v + 0.5 * h * k2a
        k3a = f(q + 0.5 * h * k2v, k3v, tm)
        k4v = v + h * k3a
        k4a = f(q + h * k3v, k4v, t1)
        q = q + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
        v = v + h / 6.0 * (k1a + 2 * k2a + 2 * k3a + k4a)
    return JointPath(Q, V, A, res_p, res_o)


def forward_positions(m: mujoco.MjModel, frame: Frame, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The frame's world positions (K, 3) m and quaternions (K, 4) along a joint trajectory q (K, nq)."""
    d = mujoco.MjData(m)
    K = len(q)
    pos, quat = np.zeros((K, 3)), np.zeros((K, 4))
    for k in range(K):
        d.qpos[:] = q[k]
        mujoco.mj_kinematics(m, d)
        pos[k], quat[k] = frame.pose(d)
    return pos, quat


def orientation_errors(target: np.ndarray, quat: np.ndarray) -> np.ndarray:
    """Angle (K,) rad between target and actual quaternions (K, 4) each."""
    dots = np.abs(np.sum(target * quat, axis=1)) / (np.linalg.norm(target, axis=1) * np.linalg.norm(quat, axis=1))
    return 2.0 * np.arccos(np.clip(dots, 0.0, 1.0))


# quintic Hermite basis on s in [0, 1]: rows = (q0, H v0, H^2 a0, q1, H v1, H^2 a1), columns = s^0 .. s^5
_QUINTIC = np.array(
    [
        [1, 0, 0, -10, 15, -6],
        [0, 1, 0, -6, 8, -3],
        [0, 0, 0.5, -1.5, 1.5, -0.5],
        [0, 0, 0, 10, -15, 6],
        [0, 0, 0, -4, 7, -3],
        [0, 0, 0, 0.5, -1, 0.5],
    ]
)


def quintic_resample(t_nodes: np.ndarray, q: np.ndarray, v: np.ndarray, a: np.ndarray, t: np.ndarray):
    """q, q', q'' on ``t`` from nodes (K, n) of q, q', q'': the piecewise quintic that matches all three at
    every node. Its q' and q'' are its exact derivatives, so the three stay consistent."""
    H = t_nodes[1] - t_nodes[0]
    j = np.clip(((t - t_nodes[0]) / H).astype(int), 0, len(t_nodes) - 2)
    s = ((t - t_nodes[j]) / H)[:, None]
    pw = np.concatenate([np.ones_like(s), s, s**2, s**3, s**4, s**5], axis=1)  # (K, 6)
    dpw = np.concatenate([np.zeros_like(s), np.ones_like(s), 2 * s, 3 * s**2, 4 * s**3, 5 * s**4], axis=1)
    ddpw = np.concatenate([np.zeros_like(s), np.zeros_like(s), 2 * np.ones_like(s), 6 * s, 12 * s**2, 20 * s**3], axis=1)
    terms = np.stack([q[j], H * v[j], H * H * a[j], q[j + 1], H * v[j + 1], H * H * a[j + 1]], axis=1)  # (K, 6, n)
    out = []
    for p, scale in ((pw, 1.0), (dpw, 1.0 / H), (ddpw, 1.0 / (H * H))):
        basis = p @ _QUINTIC.T  # (K, 6): each basis polynomial at s
        out.append(np.einsum("kb,kbn->kn", basis, terms) * scale)
    return tuple(out)


IK_STEP = 0.005  # s: the CLIK ODE's step (RK4); q_d is resampled onto the simulation grid by quintic Hermite


def joint_reference(
    m: mujoco.MjModel,
    frame: Frame,
    target: Callable[[np.ndarray], TaskPath],
    t: np.ndarray,
    guess: np.ndarray,
    posture: np.ndarray,
    step: float = IK_STEP,
) -> JointPath:
    """q_d, q_d', q_d'' on the uniform grid ``t`` (K,) s for the task path ``target(times)``.

    q_d(0) is solved from ``guess`` (:func:`initial_solve`), the CLIK ODE integrated every ``step``
    (a multiple of the grid's spacing) and resampled onto ``t``; the task residual and the joint
    ranges are then checked at every point of ``t`` by forward kinematics (:class:`IKError` names
    the first bad time).
    """
    dt = float(t[1] - t[0]) if len(t) > 1 else step
    r = max(1, int(round(step / dt)))
    H = r * dt
    nodes = int(math.ceil((len(t) - 1) / r)) + 1
    t_half = t[0] + 0.5 * H * np.arange(2 * nodes - 1)
    coarse = target(t_half)
    q0 = initial_solve(m, frame, coarse, guess, posture)
    jp = solve(m, frame, coarse, q0, posture)
    q, qd, qdd = quintic_resample(t_half[::2], jp.q, jp.qd, jp.qdd, t)
    fine = target(t)
    pos, quat = forward_positions(m, frame, q)
    res_p = np.linalg.norm(pos - fine.p, axis=1)
    res_o = orientation_errors(fine.quat, quat) if fine.quat is not None else np.zeros(len(t))
    ode = _Ode(m, _Kinematics(m, frame, False), posture)
    lo, hi = ode.lo, ode.hi
    bad = np.flatnonzero(~((res_p <= POSITION_TOL) & (res_o <= ORIENTATION_TOL)))
    if bad.size:
        k = int(bad[0])
        _check(fine, k, np.concatenate([pos[k] - fine.p[k], [res_o[k], 0.0, 0.0]]))
    out = np.argwhere((q < lo) | (q > hi))
    if out.size:
        k, i = (int(x) for x in out[0])
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, int(m.dof_jntid[i]))
        raise IKError(
            f"the path drives joint '{name}' to {q[k, i]:.4g}, outside its range [{lo[i]:.4g}, {hi[i]:.4g}], at t = {t[k]:g} s"
        )
    return JointPath(q, qd, qdd, res_p, res_o)
