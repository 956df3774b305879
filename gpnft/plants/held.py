"""Controlled joints and held joints: the DoFs the controller drives, and the rest welded at q0.

A published arm model often has more joints than the controller should drive (a gripper's finger
slides, coupled by a tendon and an equality constraint). Every joint that is not controlled is
**held**: deleted from the :class:`mujoco.MjSpec`, its body's pose relative to its parent set to
where the joint put it at its held value, so the body is rigidly attached there and its mass and
inertia stay in the dynamics. What only concerns held parts goes with them: actuators on held joints
(or on a tendon that goes), fixed tendons of held joints only, spatial tendons whose path holding
makes rigid, joint/tendon equalities between held joints or removed tendons, ``connect``/``weld``
equalities between two bodies that holding makes rigid relative to the same controlled link (or the
world) - the four-bar linkage of a gripper - sensors of removed elements, and their keyframe
entries. A linkage those constraints close is closed at the held values first (the held joints that
``plant.hold`` does not set move to where the constraints hold). A constraint or tendon that couples
a controlled joint is refused, naming it.

A scene (a file that includes the robot and adds a floor, a table, loose objects, mocap targets):
trees of bodies outside the arm's (the trees holding a controlled joint) are left out if they have
joints (a loose object, with what names it: constraints, sensors, contact pairs and exclusions) and
kept as static geometry if they have none (a table, a mocap body: nothing drives it); a weld of a
mocap body to the arm is removed. Each change is one line of :meth:`Held.lines`.

A free joint at the root of the arm (a floating or mobile base) is refused unless ``plant.base:
fixed``, which holds it like any other joint: the base is welded to the world at its keyframe pose.
"""

from __future__ import annotations

import copy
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
_WIDTH = {_HINGE: (1, 1), _SLIDE: (1, 1), _BALL: (4, 3), _FREE: (7, 6)}  # qpos, qvel entries per joint
_JOINT_TRN = (int(mujoco.mjtTrn.mjTRN_JOINT), int(mujoco.mjtTrn.mjTRN_JOINTINPARENT))


@dataclass(frozen=True)
class Held:
    """What :func:`hold_joints` did: the controlled joints (DoF order) and what it removed."""

    controlled: list[str]
    held: dict[str, list[float]]  # joint -> the qpos it is held at (1 value; 4 for a ball)
    removed: list[str] = field(default_factory=list)  # e.g. "actuator 'actuator8'", "tendon 'split'"
    notes: list[str] = field(default_factory=list)  # one line each: a constraint closing a held linkage, a scene's body

    def lines(self) -> list[str]:
        """Lines for ``gpnft describe``: which joints are held where, and what went with them."""
        out = []
        if self.held:
            held = ", ".join(f"'{k}' at {_fmt(v)}" for k, v in self.held.items())
            out.append(f"held joints (rigid at q0): {held}")
        if self.removed:
            out.append(f"removed with them: {', '.join(self.removed)}")
        return out + self.notes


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


def select_joints(
    m: mujoco.MjModel, path: str | Path, joints: list[str] | None, field_name: str = "plant.joints", base: str = "refuse"
) -> list[str]:
    """The controlled joints in DoF order: ``joints`` checked against the model, or :func:`actuated_joints`.

    A free joint at the root of the arm (the tree of a controlled joint) is refused unless ``base`` is
    "fixed" (:func:`hold_joints` then welds it at its held pose); one elsewhere in the arm is refused;
    one in a tree without controlled joints (a loose object of a scene) is left to :func:`hold_joints`.
    """
    hinge_slide = [
        mujoco.mj_id2name(m, _J, j)
        for j in range(m.njnt)
        if int(m.jnt_type[j]) in (_HINGE, _SLIDE) and mujoco.mj_id2name(m, _J, j)
    ]
    if joints is None:
        chosen = actuated_joints(m)
    else:
        for name in joints:
            if name not in hinge_slide:
                raise ModelError(path, field_name, f"no hinge or slide joint {name!r} (allowed: {', '.join(hinge_slide)})")
        if len(set(joints)) != len(joints):
            raise ModelError(path, field_name, "lists a joint twice")
        chosen = [n for n in hinge_slide if n in joints]
    arm = _arm_roots(m, {mujoco.mj_name2id(m, _J, n) for n in chosen})
    for j in range(m.njnt):
        if int(m.jnt_type[j]) != _FREE:
            continue
        b = int(m.jnt_bodyid[j])
        if chosen and _root(m, b) not in arm:
            continue  # a loose object: left out with its tree
        if not chosen or int(m.body_parentid[b]) != 0 or base != "fixed":
            raise ModelError(path, f"joint {label(m, _J, j)}", FREE_BASE)
    if not chosen:
        raise ModelError(path, "<actuator>", "no hinge or slide joint is driven by an actuator (nothing to control)")
    return chosen


FREE_BASE = (
    "free joints (a floating base or a loose body) are not supported; "
    "plant.base: fixed welds a free root body to the world at its keyframe pose"
)


def _root(m: mujoco.MjModel, b: int) -> int:
    """The child of the world whose tree holds body b (0 for the world itself)."""
    while b and int(m.body_parentid[b]) != 0:
        b = int(m.body_parentid[b])
    return b


def _arm_roots(m: mujoco.MjModel, controlled_ids: set[int]) -> set[int]:
    return {_root(m, int(m.jnt_bodyid[j])) for j in controlled_ids}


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
    j0 = int(m.body_jntadr[b])
    if int(m.body_jntnum[b]) and int(m.jnt_type[j0]) == _FREE:  # a free joint's qpos is the body's pose in the world
        adr = int(m.jnt_qposadr[j0])
        return qpos[adr : adr + 3].copy(), qpos[adr + 3 : adr + 7] / np.linalg.norm(qpos[adr + 3 : adr + 7])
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


_B = mujoco.mjtObj.mjOBJ_BODY
_EQ = mujoco.mjtObj.mjOBJ_EQUALITY
_TEN = mujoco.mjtObj.mjOBJ_TENDON
_EQ_KIND = {
    int(mujoco.mjtEq.mjEQ_CONNECT): "connect",
    int(mujoco.mjtEq.mjEQ_WELD): "weld",
    int(mujoco.mjtEq.mjEQ_JOINT): "joint",
    int(mujoco.mjtEq.mjEQ_TENDON): "tendon",
}
_WRAP_JOINT = int(mujoco.mjtWrap.mjWRAP_JOINT)
_WRAP_SITE = (int(mujoco.mjtWrap.mjWRAP_SITE), int(mujoco.mjtWrap.mjWRAP_PULLEY))
_WRAP_GEOM = (int(mujoco.mjtWrap.mjWRAP_SPHERE), int(mujoco.mjtWrap.mjWRAP_CYLINDER))


class _Tree:
    """The bodies as holding leaves them: each body's rigid root (the nearest body, itself or an
    ancestor, with a controlled joint; 0 = rigid with the world) and the arm's trees vs the rest."""

    def __init__(self, m: mujoco.MjModel, keep: set[int]):
        self.m, self.keep = m, keep
        self.arm = _arm_roots(m, keep)
        self.rigid = [0] * m.nbody
        for b in range(1, m.nbody):  # parents come first
            own = range(int(m.body_jntadr[b]), int(m.body_jntadr[b]) + int(m.body_jntnum[b]))
            self.rigid[b] = b if any(j in keep for j in own) else self.rigid[int(m.body_parentid[b])]
        self.dropped = {b for b in range(1, m.nbody) if _root(m, b) not in self.arm and self._moves(_root(m, b))}
        self.mocap = {b for b in range(1, m.nbody) if int(m.body_mocapid[b]) >= 0}

    def _moves(self, root: int) -> bool:
        """A tree outside the arm with a joint (a loose object, another mechanism): left out."""
        m = self.m
        return any(_root(m, int(m.jnt_bodyid[j])) == root for j in range(m.njnt))

    def controlled_between(self, bodies: list[int]) -> list[int]:
        """The controlled joints that move the given bodies relative to one another (DoF order)."""
        m = self.m
        chains = []
        for b in bodies:
            chain = [b]
            while chain[-1]:
                chain.append(int(m.body_parentid[chain[-1]]))
            chains.append(chain)
        common = set(chains[0]).intersection(*chains[1:])
        out = set()
        for chain in chains:
            for b in chain:
                if b in common:
                    break
                out |= {j for j in range(int(m.body_jntadr[b]), int(m.body_jntadr[b]) + int(m.body_jntnum[b])) if j in self.keep}
        return sorted(out)


def _eq_bodies(m: mujoco.MjModel, e: int) -> list[int]:
    """The bodies a connect or weld constraint ties (world = 0 when body2 is left out)."""
    out = []
    for o in (int(m.eq_obj1id[e]), int(m.eq_obj2id[e])):
        if int(m.eq_objtype[e]) == int(mujoco.mjtObj.mjOBJ_SITE):
            out.append(int(m.site_bodyid[o]) if o >= 0 else 0)
        else:
            out.append(max(o, 0))
    return out


def _tendon_parts(m: mujoco.MjModel, t: int) -> tuple[list[int], list[int]]:
    """The joints (a fixed tendon) and the bodies (a spatial tendon's sites and wrapping geoms) of tendon t."""
    adr, num = int(m.tendon_adr[t]), int(m.tendon_num[t])
    joints, bodies = [], []
    for w in range(adr, adr + num):
        kind, o = int(m.wrap_type[w]), int(m.wrap_objid[w])
        if kind == _WRAP_JOINT:
            joints.append(o)
        elif kind in _WRAP_SITE and o >= 0:
            bodies.append(int(m.site_bodyid[o]))
        elif kind in _WRAP_GEOM and o >= 0:
            bodies.append(int(m.geom_bodyid[o]))
    return joints, bodies


def _names(m: mujoco.MjModel, joints: list[int]) -> str:
    s = "s" if len(joints) > 1 else ""
    return f"controlled joint{s} " + ", ".join(label(m, _J, j) for j in joints)


_CNSTR_EQ = int(mujoco.mjtConstraint.mjCNSTR_EQUALITY)
CLOSE_TOL = 1e-10  # m (rad): a constraint residual below this is closed


def _touches(m: mujoco.MjModel, e: int, tree: _Tree) -> bool:
    """A removed equality that ties something left out or a mocap body: nothing to close."""
    if int(m.eq_type[e]) not in (int(mujoco.mjtEq.mjEQ_CONNECT), int(mujoco.mjtEq.mjEQ_WELD)):
        return False
    return any(b in tree.dropped or b in tree.mocap for b in _eq_bodies(m, e))


def _close_linkages(m: mujoco.MjModel, qpos: np.ndarray, movable: list[int], eqs: list[int]) -> tuple[np.ndarray, float, int]:
    """qpos with the ``movable`` joints moved so the equalities ``eqs`` hold; the largest residual left
    (m or rad) and the equality it is on."""
    if not eqs:
        return qpos, 0.0, -1
    mm = copy.copy(m)
    mm.opt.jacobian = int(mujoco.mjtJacobian.mjJAC_DENSE)
    mm.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    d = mujoco.MjData(mm)
    qadr = np.array([int(m.jnt_qposadr[j]) for j in movable], dtype=int)
    dadr = np.array([int(m.jnt_dofadr[j]) for j in movable], dtype=int)
    wanted = set(eqs)
    q = qpos.copy()
    gap, worst = 0.0, -1
    for _ in range(50):
        d.qpos[:] = q
        mujoco.mj_forward(mm, d)
        rows = [i for i in range(d.nefc) if int(d.efc_type[i]) == _CNSTR_EQ and int(d.efc_id[i]) in wanted]
        r = np.array(d.efc_pos[rows])
        gap = float(np.max(np.abs(r))) if r.size else 0.0
        worst = int(d.efc_id[rows[int(np.argmax(np.abs(r)))]]) if r.size else -1
        if gap <= CLOSE_TOL * 1e-3 or not movable:
            break
        J = np.asarray(d.efc_J[: d.nefc * mm.nv]).reshape(d.nefc, mm.nv)[np.ix_(rows, dadr)]
        step = np.linalg.lstsq(J, -r, rcond=None)[0]
        q[qadr] += step
        if float(np.max(np.abs(step))) < 1e-15:
            break
    return q, gap, worst


def hold_joints(
    spec: mujoco.MjSpec,
    m: mujoco.MjModel,
    path: str | Path,
    controlled: list[str],
    qpos: np.ndarray,
    pinned: tuple[str, ...] = (),
) -> Held:
    """Delete every joint of ``spec`` (compiled as ``m``) not in ``controlled``, held at ``qpos`` (m.nq,).

    ``controlled`` comes from :func:`select_joints` (which refuses a free base unless ``plant.base:
    fixed``; a free root joint of the arm that reaches here is held, i.e. welded at its pose in
    ``qpos``). Bodies outside the arm's trees with joints (a scene's loose objects) are left out with
    what names them; constraints and tendons that only tie parts holding makes rigid go; one that
    couples a controlled joint is refused. Keyframes keep their controlled entries.

    A linkage the removed constraints close (a four-bar gripper) that ``qpos`` leaves open is closed
    first: the held hinges and slides not in ``pinned`` (the joints ``plant.hold`` sets) are moved, by
    Gauss-Newton on MuJoCo's constraint residuals, to the nearest pose that satisfies them, so the held
    parts sit where the full model puts them.
    """
    qpos = np.array(qpos, dtype=float)
    keep = {mujoco.mj_name2id(m, _J, n) for n in controlled}
    tree = _Tree(m, keep)
    dropped_joints = {j for j in range(m.njnt) if int(m.jnt_bodyid[j]) in tree.dropped}
    held_ids = [j for j in range(m.njnt) if j not in keep and j not in dropped_joints]
    for j in held_ids:
        if int(m.jnt_type[j]) == _FREE and int(m.body_parentid[int(m.jnt_bodyid[j])]) != 0:
            raise ModelError(path, f"joint {label(m, _J, j)}", FREE_BASE)
    held_set = set(held_ids)
    gone_joints = held_set | dropped_joints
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
            raise ModelError(path, f"body {label(m, _B, b)}", "holding a joint of a body inside a <frame> is not supported")

    notes: list[str] = []  # one line per change that is not a held joint's plain removal
    noted: set[tuple[str, int]] = set()  # ("tendon" | "equality", id): on a line of its own, not in ``removed``
    # tendons: a fixed one of held or left-out joints, a spatial one on bodies that holding makes rigid together
    tendons = set()
    for t in range(m.ntendon):
        joints, tbodies = _tendon_parts(m, t)
        if joints and all(j in gone_joints for j in joints) and not tbodies:
            tendons.add(t)
        elif tbodies and not joints:
            if all(b in tree.dropped for b in tbodies):
                tendons.add(t)
            elif len({tree.rigid[b] for b in tbodies}) == 1:
                tendons.add(t)
                noted.add(("tendon", t))
                notes.append(f"tendon {label(m, _TEN, t)} removed: its path is rigid once the joints are held")
    actuators = set()
    for a in range(m.nu):
        trn, target = int(m.actuator_trntype[a]), int(m.actuator_trnid[a, 0])
        if (trn in _JOINT_TRN and target in gone_joints) or (trn == int(mujoco.mjtTrn.mjTRN_TENDON) and target in tendons):
            actuators.add(a)
        if trn == int(mujoco.mjtTrn.mjTRN_BODY) and target in tree.dropped:
            actuators.add(a)
        on_site = trn in (int(mujoco.mjtTrn.mjTRN_SITE), int(mujoco.mjtTrn.mjTRN_SLIDERCRANK))
        if on_site and int(m.site_bodyid[target]) in tree.dropped:
            actuators.add(a)
    equalities = set()
    for e in range(m.neq):
        et, o1, o2 = int(m.eq_type[e]), int(m.eq_obj1id[e]), int(m.eq_obj2id[e])
        what = f"equality {label(m, _EQ, e)}"
        if et == int(mujoco.mjtEq.mjEQ_JOINT):
            touched = [j for j in (o1, o2) if j >= 0 and j in keep]
            if not touched:
                equalities.add(e)
                continue
        elif et == int(mujoco.mjtEq.mjEQ_TENDON):
            if o1 in tendons and (o2 < 0 or o2 in tendons):
                equalities.add(e)
                continue
            touched = sorted({j for t in (o1, o2) if t >= 0 for j in _tendon_parts(m, t)[0] if j in keep})
            touched = touched or tree.controlled_between([b for t in (o1, o2) if t >= 0 for b in _tendon_parts(m, t)[1]] or [0])
        elif et in (int(mujoco.mjtEq.mjEQ_CONNECT), int(mujoco.mjtEq.mjEQ_WELD)):
            b1, b2 = _eq_bodies(m, e)
            kind = _EQ_KIND[et]
            if b1 in tree.dropped or b2 in tree.dropped:
                gone = label(m, _B, b1 if b1 in tree.dropped else b2)
                equalities.add(e)
                noted.add(("equality", e))
                notes.append(f"{what} removed: a {kind} to body {gone}, left out")
                continue
            if b1 in tree.mocap or b2 in tree.mocap:
                mocap, other = (b1, b2) if b1 in tree.mocap else (b2, b1)
                equalities.add(e)
                noted.add(("equality", e))
                notes.append(f"{what} removed: a {kind} of mocap body {label(m, _B, mocap)} to body {label(m, _B, other)}")
                continue
            if tree.rigid[b1] == tree.rigid[b2]:
                equalities.add(e)
                noted.add(("equality", e))
                pair = f"bodies {label(m, _B, b1)} and {label(m, _B, b2)}"
                notes.append(f"{what} removed: a {kind} between {pair}, rigid together once the joints are held")
                continue
            touched = tree.controlled_between([b1, b2])
        else:
            continue  # flex and other kinds: refused by the model checks
        if not m.eq_active0[e]:
            equalities.add(e)
            noted.add(("equality", e))
            notes.append(f"{what} removed: inactive in the file (gpnft never activates it)")
            continue
        raise ModelError(
            path,
            what,
            f"a {_EQ_KIND[et]} constraint that couples {_names(m, touched)}; only constraints within held parts "
            "are removed (hold the joints it ties, or delete it)",
        )
    closing = [e for e in sorted(equalities) if m.eq_active0[e] and not _touches(m, e, tree)]
    movable = [j for j in held_ids if int(m.jnt_type[j]) in (_HINGE, _SLIDE) and mujoco.mj_id2name(m, _J, j) not in pinned]
    qpos, gap, worst = _close_linkages(m, qpos, movable, closing)
    if gap > CLOSE_TOL:
        notes.append(
            f"warning: equality {label(m, _EQ, worst)} stays violated by {gap:.3g} (m or rad) at the held values: "
            "plant.hold asks for a pose the closed linkage cannot take"
        )
    sensors = set()
    gone = {
        int(mujoco.mjtObj.mjOBJ_JOINT): gone_joints,
        int(mujoco.mjtObj.mjOBJ_TENDON): tendons,
        int(mujoco.mjtObj.mjOBJ_ACTUATOR): actuators,
        int(mujoco.mjtObj.mjOBJ_BODY): tree.dropped,
        int(mujoco.mjtObj.mjOBJ_XBODY): tree.dropped,
        int(mujoco.mjtObj.mjOBJ_SITE): {s for s in range(m.nsite) if int(m.site_bodyid[s]) in tree.dropped},
        int(mujoco.mjtObj.mjOBJ_GEOM): {g for g in range(m.ngeom) if int(m.geom_bodyid[g]) in tree.dropped},
        int(mujoco.mjtObj.mjOBJ_CAMERA): {c for c in range(m.ncam) if int(m.cam_bodyid[c]) in tree.dropped},
    }
    for s in range(m.nsensor):
        if int(m.sensor_objid[s]) in gone.get(int(m.sensor_objtype[s]), ()):
            sensors.add(s)
        if int(m.sensor_refid[s]) >= 0 and int(m.sensor_refid[s]) in gone.get(int(m.sensor_reftype[s]), ()):
            sensors.add(s)
    geoms = gone[int(mujoco.mjtObj.mjOBJ_GEOM)]
    signatures = [int(s) for s in m.exclude_signature]  # body1 << 16 | body2
    excludes = {i for i, s in enumerate(signatures) if {s >> 16, s & 0xFFFF} & tree.dropped}
    pairs = {i for i in range(m.npair) if int(m.pair_geom1[i]) in geoms or int(m.pair_geom2[i]) in geoms}

    removed = [f"actuator {label(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a)}" for a in sorted(actuators)]
    removed += [f"tendon {label(m, _TEN, t)}" for t in sorted(tendons) if ("tendon", t) not in noted]
    removed += [f"equality {label(m, _EQ, e)}" for e in sorted(equalities) if ("equality", e) not in noted]
    removed += [f"sensor {label(m, mujoco.mjtObj.mjOBJ_SENSOR, s)}" for s in sorted(sensors)]

    left_out = sorted(b for b in tree.dropped if int(m.body_parentid[b]) == 0)
    for b in left_out:
        sub = [j for j in sorted(dropped_joints) if _root(m, int(m.jnt_bodyid[j])) == b]
        joints = ", ".join(label(m, _J, j) for j in sub)
        notes.append(f"body {label(m, _B, b)} left out: not part of the arm (joints {joints})")
    static = sorted(
        b for b in range(1, m.nbody) if int(m.body_parentid[b]) == 0 and _root(m, b) not in tree.arm and b not in tree.dropped
    )
    if static:
        kept = ", ".join(f"{label(m, _B, b)}{' (mocap, not driven)' if b in tree.mocap else ''}" for b in static)
        notes.append(f"kept as static geometry (no contacts unless plant.truth.contacts: true): body {kept}")
    free_held = [j for j in held_ids if int(m.jnt_type[j]) == _FREE]
    for j in free_held:
        adr = int(m.jnt_qposadr[j])
        notes.append(
            f"plant.base: fixed: free joint {label(m, _J, j)} of body {label(m, _B, int(m.jnt_bodyid[j]))} welded to the "
            f"world at pos {_fmt(qpos[adr : adr + 3].tolist())}, quat {_fmt(qpos[adr + 3 : adr + 7].tolist())}"
        )

    if not (held_ids or tree.dropped or actuators or tendons or equalities or sensors):
        return Held(list(controlled), {}, [], notes)
    keys = _trimmed_keys(spec, m, held_ids + sorted(dropped_joints), actuators)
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
        (spec.excludes, excludes),
        (spec.pairs, pairs),
    ):
        for el in [el for i, el in enumerate(list(kind)) if i in ids]:
            spec.delete(el)
    for b in bodies:
        for js in [js for js in spec.bodies[b].joints if mujoco.mj_name2id(m, _J, js.name) in held_set or not js.name]:
            spec.delete(js)
    for b in [spec.bodies[b] for b in left_out]:
        spec.delete(b)
    for name, values in keys:
        key = spec.add_key(name=name)
        for attr, v in values.items():
            setattr(key, attr, v)
    held = {}
    for j in held_ids:
        if int(m.jnt_type[j]) == _FREE:
            continue  # on its own line
        adr, width = int(m.jnt_qposadr[j]), 4 if int(m.jnt_type[j]) == _BALL else 1
        held[mujoco.mj_id2name(m, _J, j) or f"#{j}"] = qpos[adr : adr + width].tolist()
    return Held([mujoco.mj_id2name(m, _J, j) for j in range(m.njnt) if j in keep], held, removed, notes)


def _trimmed_keys(spec: mujoco.MjSpec, m: mujoco.MjModel, held_ids: list[int], actuators: set[int]) -> list[tuple[str, dict]]:
    """The keyframes with the entries of what stays (qpos, qvel of controlled joints; ctrl, act of kept actuators)."""
    qpos_keep, qvel_keep = np.ones(m.nq, dtype=bool), np.ones(m.nv, dtype=bool)
    for j in held_ids:
        wq, wv = _WIDTH[int(m.jnt_type[j])]
        qpos_keep[int(m.jnt_qposadr[j]) : int(m.jnt_qposadr[j]) + wq] = False
        qvel_keep[int(m.jnt_dofadr[j]) : int(m.jnt_dofadr[j]) + wv] = False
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
            values[attr] = (v[keep[: v.size]] if v.size <= keep.size else v).tolist()  # MuJoCo pads a short one
        for attr in ("mpos", "mquat"):
            values[attr] = np.asarray(getattr(key, attr), dtype=float).tolist()
        out.append((key.name, values))
    return out
