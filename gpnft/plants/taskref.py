"""A scenario's task-space reference (``reference: {frame, position, orientation, posture}``) as
joint references: the formulas sampled, the frame looked up, IK on the true kinematics
(:mod:`.cartesian`), cached per scenario and time grid so that a load and the runs after it solve
it once."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from ..config import Scenario, TaskReference
from ..config.convert import build
from ..config.formula import Formula
from ..config.rules import check_task_reference
from ..errors import ConfigError
from .cartesian import (
    Frame,
    IKError,
    JointPath,
    TaskPath,
    forward_positions,
    initial_solve,
    joint_reference,
    orientation_errors,
    quaternion_path,
)
from .published import prepared_spec


@dataclass(frozen=True)
class TaskSolution:
    """q_d, q_d', q_d'' on the grid t (K,) and the target there: position (K, 3) m, quaternion (K, 4) or None."""

    frame: str
    t: np.ndarray
    joints: JointPath
    position: np.ndarray
    quat: np.ndarray | None
    model: mujoco.MjModel  # the kinematics the IK ran on
    site_or_body: Frame

    def actual(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
        """Position error (K,) m, orientation error (K,) rad (None for a position-only task) and the
        frame's positions (K, 3) along a joint trajectory q (K, n) on the grid, by forward kinematics."""
        pos, quat = forward_positions(self.model, self.site_or_body, q)
        e_p = np.linalg.norm(pos - self.position[: len(q)], axis=1)
        e_o = None if self.quat is None else orientation_errors(self.quat[: len(q)], quat)
        return e_p, e_o, pos


_CACHE: dict[tuple, TaskSolution] = {}
_CACHE_SIZE = 8


def _model(info) -> mujoco.MjModel:
    """The model's kinematics as prepared (held joints welded); ``info`` is a :class:`~.mjcf.ModelInfo`."""
    spec, _ = prepared_spec(info.path, info.options)
    return spec.compile()


def _posture(task: TaskReference, info, source: str) -> np.ndarray:
    if isinstance(task.posture, str):
        if task.posture in info.keys:
            return np.array(info.keys[task.posture])
        if task.posture == "home":
            return np.array(info.q_home)  # no keyframe 'home': qpos0
        allowed = ", ".join(info.keys) or "none"
        why = f"no keyframe {task.posture!r} (keyframes: {allowed}; or one value per joint)"
        raise ConfigError(source, "reference.posture", why)
    q = np.array(task.posture, dtype=float)
    if q.size != len(info.joints):
        why = f"expected {len(info.joints)} values (one per controlled joint), got {q.size}"
        raise ConfigError(source, "reference.posture", why)
    return q


def _target(m: mujoco.MjModel, frame: Frame, task: TaskReference, start: np.ndarray):
    """target(t) -> TaskPath from the formulas; 'hold' keeps the frame's orientation at ``start``."""
    pos = [Formula(s) for s in task.position]
    quat_f = [Formula(s) for s in task.orientation] if isinstance(task.orientation, list) else None
    hold = None
    if task.orientation == "hold":
        d = mujoco.MjData(m)
        d.qpos[:] = start
        mujoco.mj_kinematics(m, d)
        hold = frame.pose(d)[1]

    def target(t: np.ndarray) -> TaskPath:
        p = [np.stack([f.derivative(t, o) for f in pos], axis=1) for o in range(3)]
        if quat_f is not None:
            q = [np.stack([f.derivative(t, o) for f in quat_f], axis=1) for o in range(3)]
            return TaskPath(t, *p, *quaternion_path(*q))
        if hold is not None:
            z = np.zeros((len(t), 3))
            return TaskPath(t, *p, np.tile(hold, (len(t), 1)), z, z)
        return TaskPath(t, *p)

    return target


def _frame(m: mujoco.MjModel, task: TaskReference, source: str) -> Frame:
    try:
        return Frame.find(m, task.frame)
    except IKError as exc:
        raise ConfigError(source, "reference.frame", str(exc)) from None


def task_start(raw: dict, info, source: str) -> list[float]:
    """q0 by IK at t = 0 (from the posture) for a raw ``reference`` mapping, for the loader."""
    task = build(TaskReference, raw, source, "reference")
    check_task_reference(task, "mjcf", source)
    m = _model(info)
    frame = _frame(m, task, source)
    posture = _posture(task, info, source)
    target = _target(m, frame, task, posture)
    try:
        return initial_solve(m, frame, target(np.zeros(1)), posture, posture).tolist()
    except IKError as exc:
        raise ConfigError(source, "reference", str(exc)) from None


def solve_task(sc: Scenario, info, t: np.ndarray | None = None) -> TaskSolution:
    """The scenario's task reference as joint references on ``t`` (default: the run's grid), cached."""
    task = sc.task_reference
    if t is None:
        t = np.arange(sc.steps) * sc.simulation.dt
    key = (str(info.path), info.options, repr(task), tuple(sc.simulation.q0), len(t), float(t[1] - t[0]) if len(t) > 1 else 0.0)
    hit = _CACHE.get(key)
    if hit is not None:
        return hit
    m = _model(info)
    frame = _frame(m, task, sc.source)
    posture = _posture(task, info, sc.source)
    q0 = np.array(sc.simulation.q0, dtype=float)
    target = _target(m, frame, task, q0)
    try:
        jp = joint_reference(m, frame, target, t, q0, posture)
    except IKError as exc:
        raise ConfigError(sc.source, "reference", str(exc)) from None
    fine = target(t)
    out = TaskSolution(task.frame, t, jp, fine.p, fine.quat, m, frame)
    if len(_CACHE) >= _CACHE_SIZE:
        _CACHE.pop(next(iter(_CACHE)))
    _CACHE[key] = out
    return out
