"""Controlled joints and held joints: the DoFs the controller drives, and the rest welded at q0.

A published arm model often has more joints than the controller should drive (a gripper's finger
slides, coupled by a tendon and an equality constraint). Every joint that is not controlled is
**held**: deleted from the :class:`mujoco.MjSpec`, its body's pose relative to its parent set to
where the joint put it at its held value, so the body is rigidly attached there and its mass and
inertia stay in the dynamics. What only concerns held joints goes with them: actuators on them (or
on a fixed tendon of held joints only), such tendons, joint/tendon equality constraints between held
joints, sensors of removed elements, and their entries in keyframes. Contact exclusions name
bodies, which all stay, so they are kept as written.

Free joints (a floating base, a loose object) are refused: a fixed base is the supported case.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from ..errors import ModelError
from .servos import label

_HINGE = int(mujoco.mjtJoint.mjJNT_HINGE)
_SLIDE = int(mujoco.mjtJoint.mjJNT_SLIDE)
_BALL = int(mujoco.mjtJoint.mjJNT_BALL)
_FREE = int(mujoco.mjtJoint.mjJNT_FREE)
_J = mujoco.mjtObj.mjOBJ_JOINT
_JOINT_TRN = (int(mujoco.mjtTrn.mjTRN_JOINT), int(mujoco.mjtTrn.mjTRN_JOINTINPARENT))


@dataclass(frozen=True)
class Held:
    """What :func:`hold_joints` did: the controlled joints (DoF order) and what it removed."""

    controlled: list[str]
    held: dict[str, list[float]]  # joint -> the qpos it is held at (1 value; 4 for a ball)
    removed: list[str] = field(default_factory=list)  # e.g. "actuator 'actuator8'", "tendon 'split'"

    def lines(self) -> list[str]:
        """Lines for ``gpnft describe``: which joints are held where, and what went with them."""
        if not self.held:
            return []
        held = ", ".join(f"'{k}' at {_fmt(v)}" for k, v in self.held.items())
        out = [f"held joints (rigid at q0): {held}"]
        if self.removed:
            out.append(f"removed with them: {', '.join(self.removed)}")
        return out


def _fmt(v: list[float]) -> str:
    return f"{v[0]:.4g}" if len(v) == 1 else "[" + ", ".join(f"{x:.4g}" for x in v) + "]"


def actuated_joints(m: mujoco.MjModel) -> list[str]:
    """The default controlled joints: named hinge/slide joints driven directly by an actuator, DoF order."""
    driven = {int(m.actuator_trnid[a, 0]) for a in range(m.nu) if int(m.actuator_trntype[a]) in _JOINT_TRN}
    out = []
    for j in range(m.njnt):
        name = mujoco.mj_id2name(m, _J, j)
        if j in driven and int(m.jnt_type[j]) in (_HINGE, _SLIDE) and name:
            out.append(name)
    return out


def select_joints(m: mujoco.MjModel, path: str | Path, joints: list[str] | None, field_name: str = "plant.joints") -> list[str]:
    """The controlled joints in DoF order: ``joints`` checked against the model, or :func:`actuated_joints`."""
    for j in range(m.njnt):
        if int(m.jnt_type[j]) == _FREE:
            raise ModelError(
                path, f"joint {label(m, _J, j)}", "free joints (a floating base or a loose body) are not supported; fix the base"
            )
    if joints is None:
        chosen = actuated_joints(m)
        if not chosen:
            raise ModelError(path, "<actuator>", "no hinge or slide joint is driven by an actuator (nothing to control)")
        return chosen
    hinge_slide = [
        mujoco.mj_id2name(m, _J, j)
        for j in range(m.njnt)
        if int(m.jnt_type[j]) in (_HINGE, _SLIDE) and mujoco.mj_id2name(m, _J, j)
    ]
    for name in joints:
        if name not in hinge_slide:
            raise ModelError(path, field_name, f"no hinge or slide joint {name!r} (allowed: {', '.join(hinge_slide)})")
    if len(set(joints)) != len(joints):
        raise ModelError(path, field_name, "lists a joint twice")
    return [n for n in hinge_slide if n in joints]


def _axis_quat(axis: np.ndarray, angle: float) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_axisAngle2Quat(q, axis, angle)
    return q


def _rot(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    out = np.zeros(3)
    mujoco.mju_rotVecQuat(out, v, q)
    return out


def _mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.zeros(4)
    mujoco.mju_mulQuat(out, a, b)
    return out


def _held_pose(m: mujoco.MjModel, b: int, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Body b's pose relative to its parent with its (held) joints at qpos: MuJoCo's joint composition."""
    p, Q = np.zeros(3), np.array([1.0, 0.0, 0.0, 0.0])  # the joints' displacement, in the body's frame
    for j in range(int(m.body_jntadr[b]), int(m.body_jntadr[b]) + int(m.body_jntnum[b])):
        t, adr = int(m.jnt_type[j]), int(m.jnt_qposadr[j])
        anchor = p + _rot(Q, m.jnt_pos[j])
        if t == _SLIDE:
            p = p + _rot(Q, m.jnt_axis[j]) * (qpos[adr] - m.qpos0[adr])
            continue
        if t == _HINGE:
            dq = _axis_quat(m.jnt_axis[j].copy(), float(qpos[adr] - m.qpos0[adr]))
        else:  # ball
            dq = qpos[adr : adr + 4] / np.linalg.norm(qpos[adr : adr + 4])
        Q = _mul(Q, dq)
        p = anchor - _rot(Q, m.jnt_pos[j])
    pos = m.body_pos[b] + _rot(m.body_quat[b], p)
    return pos, _mul(m.body_quat[b], Q)


def hold_joints(spec: mujoco.MjSpec, m: mujoco.MjModel, path: str | Path, controlled: list[str], qpos: np.ndarray) -> Held:
    """Delete every joint of ``spec`` (compiled as ``m``) not in ``controlled``, held at ``qpos`` (m.nq,).

    ``controlled`` comes from :func:`select_joints`. Keyframes keep their controlled entries.
    """
    qpos = np.asarray(qpos, dtype=float)
    keep = {mujoco.mj_name2id(m, _J, n) for n in controlled}
    held_ids = [j for j in range(m.njnt) if j not in keep]
    if not held_ids:
        return Held(list(controlled), {})
    for j in held_ids:
        if int(m.jnt_type[j]) not in (_HINGE, _SLIDE, _BALL):
            raise ModelError(path, f"joint {label(m, _J, j)}", "only hinge, slide and ball joints can be held")
    held_set = set(held_ids)
    bodies = sorted({int(m.jnt_bodyid[j]) for j in held_ids})
    for b in bodies:
        ids = list(range(int(m.body_jntadr[b]), int(m.body_jntadr[b]) + int(m.body_jntnum[b])))
        first_kept = next((k for k, j in enumerate(ids) if j not in held_set), len(ids))
        if any(j in held_set for j in ids[first_kept:]):
            raise ModelError(
                path,
                f"joint {label(m, _J, ids[first_kept])}",
                "a held joint follows this controlled joint on the same body; control it too or hold this one",
            )
        if spec.bodies[b].frame is not None:
            raise ModelError(
                path,
                f"body {label(m, mujoco.mjtObj.mjOBJ_BODY, b)}",
                "holding a joint of a body inside a <frame> is not supported",
            )

    # what only concerns held joints
    tendons = set()
    for t in range(m.ntendon):
        adr, num = int(m.tendon_adr[t]), int(m.tendon_num[t])
        types, objs = m.wrap_type[adr : adr + num], m.wrap_objid[adr : adr + num]
        if np.all(types == int(mujoco.mjtWrap.mjWRAP_JOINT)) and all(int(o) in held_set for o in objs):
            tendons.add(t)
    actuators = set()
    for a in range(m.nu):
        trn, target = int(m.actuator_trntype[a]), int(m.actuator_trnid[a, 0])
        if (trn in _JOINT_TRN and target in held_set) or (trn == int(mujoco.mjtTrn.mjTRN_TENDON) and target in tendons):
            actuators.add(a)
    equalities = set()
    for e in range(m.neq):
        et, o1, o2 = int(m.eq_type[e]), int(m.eq_obj1id[e]), int(m.eq_obj2id[e])
        if et == int(mujoco.mjtEq.mjEQ_JOINT) and o1 in held_set and (o2 < 0 or o2 in held_set):
            equalities.add(e)
        if et == int(mujoco.mjtEq.mjEQ_TENDON) and o1 in tendons and (o2 < 0 or o2 in tendons):
            equalities.add(e)
    sensors = set()
    gone = {
        int(mujoco.mjtObj.mjOBJ_JOINT): held_set,
        int(mujoco.mjtObj.mjOBJ_TENDON): tendons,
        int(mujoco.mjtObj.mjOBJ_ACTUATOR): actuators,
    }
    for s in range(m.nsensor):
        if int(m.sensor_objid[s]) in gone.get(int(m.sensor_objtype[s]), ()):
            sensors.add(s)

    removed = [f"actuator {label(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a)}" for a in sorted(actuators)]
    removed += [f"tendon {label(m, mujoco.mjtObj.mjOBJ_TENDON, t)}" for t in sorted(tendons)]
    removed += [f"equality {label(m, mujoco.mjtObj.mjOBJ_EQUALITY, e)}" for e in sorted(equalities)]
    removed += [f"sensor {label(m, mujoco.mjtObj.mjOBJ_SENSOR, s)}" for s in sorted(sensors)]

    keys = _trimmed_keys(spec, m, held_ids, actuators)
    for key in list(spec.keys):  # re-added below: MjSpec checks keyframe sizes on every deletion
        spec.delete(key)
    for b in bodies:
        pos, quat = _held_pose(m, b, qpos)
        body = spec.bodies[b]
        body.alt.type = mujoco.mjtOrientation.mjORIENTATION_QUAT
        body.pos, body.quat = pos.tolist(), quat.tolist()
    for kind, ids in (
        (spec.sensors, sensors),
        (spec.equalities, equalities),
        (spec.actuators, actuators),
        (spec.tendons, tendons),
    ):
        for el in [el for i, el in enumerate(list(kind)) if i in ids]:
            spec.delete(el)
    for b in bodies:
        for js in [js for js in spec.bodies[b].joints if mujoco.mj_name2id(m, _J, js.name) in held_set or not js.name]:
            spec.delete(js)
    for name, values in keys:
        key = spec.add_key(name=name)
        for attr, v in values.items():
            setattr(key, attr, v)
    held = {}
    for j in held_ids:
        adr, width = int(m.jnt_qposadr[j]), 4 if int(m.jnt_type[j]) == _BALL else 1
        held[mujoco.mj_id2name(m, _J, j) or f"#{j}"] = qpos[adr : adr + width].tolist()
    return Held([mujoco.mj_id2name(m, _J, j) for j in range(m.njnt) if j in keep], held, removed)


def _trimmed_keys(spec: mujoco.MjSpec, m: mujoco.MjModel, held_ids: list[int], actuators: set[int]) -> list[tuple[str, dict]]:
    """The keyframes with the entries of what stays (qpos, qvel of controlled joints; ctrl, act of kept actuators)."""
    qpos_keep, qvel_keep = np.ones(m.nq, dtype=bool), np.ones(m.nv, dtype=bool)
    for j in held_ids:
        w = 4 if int(m.jnt_type[j]) == _BALL else 1
        qpos_keep[int(m.jnt_qposadr[j]) : int(m.jnt_qposadr[j]) + w] = False
        qvel_keep[int(m.jnt_dofadr[j]) : int(m.jnt_dofadr[j]) + (3 if w == 4 else 1)] = False
    ctrl_keep = np.array([a not in actuators for a in range(m.nu)], dtype=bool)
    act_keep = np.ones(m.na, dtype=bool)
    for a in actuators:
        adr, num = int(m.actuator_actadr[a]), int(m.actuator_actnum[a])
        if num:
            act_keep[adr : adr + num] = False
    out = []
    for key in spec.keys:
        values: dict = {"time": float(key.time)}
        for attr, keep in (("qpos", qpos_keep), ("qvel", qvel_keep), ("ctrl", ctrl_keep), ("act", act_keep)):
            v = np.asarray(getattr(key, attr), dtype=float)
            values[attr] = (v[keep] if v.size == keep.size else v).tolist()
        for attr in ("mpos", "mquat"):
            values[attr] = np.asarray(getattr(key, attr), dtype=float).tolist()
        out.append((key.name, values))
    return out
