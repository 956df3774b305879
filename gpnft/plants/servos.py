"""Servos become torque motors: how a published MJCF arm is made torque-controlled.

Published MuJoCo arm models drive their joints with servos: ``<position kp=…>``, ``<velocity kv=…>``,
``<intvelocity kp=…>`` or ``<general biastype="affine" gainprm=… biasprm=…>`` (a PD loop around the
joint's position), with the motor's torque limits in ``forcerange``. For torque control the servo's
loop is replaced by a torque motor on the same joint whose control is the generalised force itself
(N m, N for slides), limited to what the servo could apply:

- ``gear * forcerange`` if the actuator is force-limited, intersected with the joint's
  ``actuatorfrcrange`` if that is limited (``source`` says which of the two applied), else
- unlimited.

Activation dynamics of a converted actuator (a filter's time constant, an integrator) are dropped
with a notice: the torque acts at once. Only single-joint (joint transmission) actuators qualify;
a tendon, site, slider-crank or body transmission is refused naming the element. Everything here
works on a :class:`mujoco.MjSpec` and the :class:`mujoco.MjModel` compiled from it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from ..errors import ModelError

_FIXED = int(mujoco.mjtGain.mjGAIN_FIXED)
_AFFINE_GAIN = int(mujoco.mjtGain.mjGAIN_AFFINE)
_NO_BIAS = int(mujoco.mjtBias.mjBIAS_NONE)
_AFFINE_BIAS = int(mujoco.mjtBias.mjBIAS_AFFINE)
_DYN_NAMES = {
    int(mujoco.mjtDyn.mjDYN_NONE): "",
    int(mujoco.mjtDyn.mjDYN_INTEGRATOR): "integrator",
    int(mujoco.mjtDyn.mjDYN_FILTER): "filter",
    int(mujoco.mjtDyn.mjDYN_FILTEREXACT): "filter",
}
_TRN_NAMES = {
    int(mujoco.mjtTrn.mjTRN_TENDON): ("tendon", mujoco.mjtObj.mjOBJ_TENDON),
    int(mujoco.mjtTrn.mjTRN_SITE): ("site", mujoco.mjtObj.mjOBJ_SITE),
    int(mujoco.mjtTrn.mjTRN_SLIDERCRANK): ("slider-crank site", mujoco.mjtObj.mjOBJ_SITE),
    int(mujoco.mjtTrn.mjTRN_JOINTINPARENT): ("joint (in parent frame)", mujoco.mjtObj.mjOBJ_JOINT),
    int(mujoco.mjtTrn.mjTRN_BODY): ("body", mujoco.mjtObj.mjOBJ_BODY),
}


@dataclass(frozen=True)
class Conversion:
    """One servo replaced by a torque motor: what it was and the torque interval it keeps."""

    actuator: str  # the actuator's name (or "#i (unnamed)")
    joint: str
    was: str  # e.g. "position servo (kp 3500, kv 0)"
    low: float  # N m (N for a slide); -inf if unlimited
    high: float
    source: str  # "forcerange", "joint actuatorfrcrange", "forcerange and joint actuatorfrcrange" or "unlimited"
    dropped: str  # activation dynamics dropped ("" if none), e.g. "filter, tau 0.01 s"

    def line(self) -> str:
        """One line for ``gpnft describe`` and the start of a run."""
        rng = "unlimited" if self.source == "unlimited" else f"[{self.low:.4g}, {self.high:.4g}] from {self.source}"
        text = f"actuator {self.actuator} on joint '{self.joint}': {self.was} -> torque motor, {rng}"
        if self.dropped:
            text += f"; its activation dynamics ({self.dropped}) dropped"
        return text


def label(m: mujoco.MjModel, obj: mujoco.mjtObj, i: int) -> str:
    """'name' of an element, or '#i (unnamed)'."""
    name = mujoco.mj_id2name(m, obj, i)
    return f"'{name}'" if name else f"#{i} (unnamed)"


def is_motor(m: mujoco.MjModel, a: int) -> bool:
    """A plain torque motor: fixed nonzero gain, no bias, no activation dynamics."""
    return (
        int(m.actuator_gaintype[a]) == _FIXED
        and int(m.actuator_biastype[a]) == _NO_BIAS
        and int(m.actuator_dyntype[a]) == int(mujoco.mjtDyn.mjDYN_NONE)
        and m.actuator_gainprm[a, 0] != 0.0
    )


def servo_kind(m: mujoco.MjModel, a: int) -> str | None:
    """What a gain/bias actuator is (e.g. "position servo (kp 3500, kv 0)"); None if it is a motor.

    Raises :class:`ValueError` (caught by :func:`conversions`) for actuators that are not servos:
    muscles, user-defined gain/bias/dynamics.
    """
    if is_motor(m, a):
        return None
    g, b = m.actuator_gainprm[a], m.actuator_biasprm[a]
    gt, bt, dt = int(m.actuator_gaintype[a]), int(m.actuator_biastype[a]), int(m.actuator_dyntype[a])
    if gt not in (_FIXED, _AFFINE_GAIN) or bt not in (_NO_BIAS, _AFFINE_BIAS) or dt not in _DYN_NAMES:
        raise ValueError("is a muscle or user-defined actuator, not a servo")
    k = float(g[0])
    if gt == _FIXED and bt == _AFFINE_BIAS and b[0] == 0.0:
        if dt == int(mujoco.mjtDyn.mjDYN_INTEGRATOR) and b[1] == -k and b[2] == 0.0:
            return f"intvelocity servo (kp {k:g})"
        if b[1] == -k and k != 0.0:
            return f"position servo (kp {k:g}, kv {0.0 - float(b[2]):g})"
        if b[1] == 0.0 and b[2] == -k and k != 0.0:
            return f"velocity servo (kv {k:g})"
    if gt == _AFFINE_GAIN and bt == _NO_BIAS and g[0] == 0.0 and g[1] == 0.0:
        return f"damper (kv {0.0 - float(g[2]):g})"
    terms = f"gain {_prm(g)}" + (f", bias {_prm(b)}" if bt == _AFFINE_BIAS else "")
    return f"general actuator ({terms})"


def _prm(p: np.ndarray) -> str:
    return "[" + " ".join(f"{float(x):g}" for x in p[:3]) + "]"


def _dropped(m: mujoco.MjModel, a: int) -> str:
    dt = int(m.actuator_dyntype[a])
    name = _DYN_NAMES.get(dt, "")
    if not name:
        return ""
    if name == "filter":
        return f"filter, tau {float(m.actuator_dynprm[a, 0]):g} s"
    return name


def torque_interval(m: mujoco.MjModel, a: int) -> tuple[float, float, str]:
    """The generalised force a converted actuator may apply: (low, high, which limit applied).

    ``gear * forcerange`` if force-limited, intersected with the joint's ``actuatorfrcrange`` if
    limited; (-inf, inf, "unlimited") if neither.
    """
    j = int(m.actuator_trnid[a, 0])
    lo, hi, parts = -math.inf, math.inf, []
    if m.actuator_forcelimited[a]:
        gear = float(m.actuator_gear[a, 0])
        lo, hi = sorted((gear * float(m.actuator_forcerange[a, 0]), gear * float(m.actuator_forcerange[a, 1])))
        parts.append("forcerange")
    if m.jnt_actfrclimited[j]:
        lo, hi = max(lo, float(m.jnt_actfrcrange[j, 0])), min(hi, float(m.jnt_actfrcrange[j, 1]))
        parts.append("joint actuatorfrcrange")
    return lo, hi, " and ".join(parts) or "unlimited"


def check_transmission(m: mujoco.MjModel, a: int, path: str | Path) -> None:
    """Refuse an actuator that does not act on exactly one joint, naming the element it drives."""
    trn = int(m.actuator_trntype[a])
    if trn == int(mujoco.mjtTrn.mjTRN_JOINT):
        return
    what, obj = _TRN_NAMES.get(trn, ("element", mujoco.mjtObj.mjOBJ_UNKNOWN))
    target = f" {label(m, obj, int(m.actuator_trnid[a, 0]))}" if obj != mujoco.mjtObj.mjOBJ_UNKNOWN else ""
    raise ModelError(
        path,
        f"actuator {label(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a)}",
        f"drives {what}{target}; only actuators on one joint are supported (hold the joints it moves, "
        "or drive them with one actuator each)",
    )


def conversions(m: mujoco.MjModel, path: str | Path, convert: bool = True) -> list[Conversion]:
    """The servos of a compiled model and what each becomes; refuses what cannot be converted.

    With ``convert=False`` a servo is refused instead (one line naming it and the config field).
    """
    out = []
    for a in range(m.nu):
        check_transmission(m, a, path)
        name = label(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a)
        try:
            kind = servo_kind(m, a)
        except ValueError as exc:
            raise ModelError(path, f"actuator {name}", str(exc)) from None
        if kind is None:
            continue
        if not convert:
            raise ModelError(
                path, f"actuator {name}", f"is a {kind}, not a torque motor (plant.servos: torque converts it to one)"
            )
        lo, hi, source = torque_interval(m, a)
        joint = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, int(m.actuator_trnid[a, 0])) or ""
        out.append(Conversion(name, joint, kind, lo, hi, source, _dropped(m, a)))
    return out


def convert_servos(spec: mujoco.MjSpec, m: mujoco.MjModel, path: str | Path, convert: bool = True) -> list[Conversion]:
    """Replace every servo of ``spec`` (compiled as ``m``) by a torque motor, in place; return the list.

    The motor keeps the actuator's name, place and joint; gear 1, ``ctrl`` = generalised force with
    the servo's :func:`torque_interval` as ``ctrlrange``; keyframe controls of converted actuators
    become 0 and the activations of dropped dynamics leave the keyframes.
    """
    convs = conversions(m, path, convert)
    if not convs:
        return convs
    names = {c.actuator for c in convs}
    converted = [a for a in range(m.nu) if label(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a) in names]
    acts = list(spec.actuators)
    keep_act = np.ones(m.na, dtype=bool)
    for a, c in zip(converted, convs, strict=True):
        act = acts[a]
        act.set_to_motor()
        act.dyntype = mujoco.mjtDyn.mjDYN_NONE
        act.dynprm = np.zeros_like(np.asarray(act.dynprm)).tolist()
        act.actlimited = mujoco.mjtLimited.mjLIMITED_FALSE
        act.actdim = -1
        act.actearly = False
        act.gainprm = [1.0] + [0.0] * (len(act.gainprm) - 1)
        act.gear = [1.0, 0, 0, 0, 0, 0]
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_FALSE
        if c.source == "unlimited":
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        else:
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.ctrlrange = [c.low, c.high]
        if m.actuator_actnum[a]:
            adr = int(m.actuator_actadr[a])
            keep_act[adr : adr + int(m.actuator_actnum[a])] = False
    for key in spec.keys:
        ctrl = np.asarray(key.ctrl, dtype=float)
        if ctrl.size == m.nu:
            ctrl[converted] = 0.0
            key.ctrl = ctrl.tolist()
        act = np.asarray(key.act, dtype=float)
        if act.size == m.na and not keep_act.all():
            key.act = act[keep_act].tolist()
    return convs
