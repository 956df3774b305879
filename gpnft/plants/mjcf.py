"""``plant.kind: mjcf``: any fully actuated, torque-controlled MJCF arm as truth and nominal model.

The controlled DoFs are the model's hinge and slide joints, in MuJoCo's DoF order, each driven by
exactly one motor-like actuator (fixed gain, no bias, no activation dynamics, joint transmission).
Its ``gear``, ``ctrlrange``, ``forcerange`` and the joint's ``actuatorfrcrange`` become one
generalised-force interval per joint; the truth's actuators are rebuilt as unit-gear motors with
that interval as ``ctrlrange``, so ``ctrl = u`` in N m (N for slides).

What the controller cannot handle is refused before anything runs (:class:`ModelError`, one line
naming the file and the element): free and ball joints that are controlled, joints without or with
several actuators, non-motor actuators that are not servos, tendons and equality constraints that couple
controlled joints, flexes. What is converted (servos), held (uncontrolled joints, a free base with
``plant.base: fixed``), removed (what only concerns held parts, a scene's loose objects and mocap welds)
or kept (a scene's static geometry) is done first (:mod:`.published`, :mod:`.held`, :mod:`.servos`).

Truth = the file as written (its masses, inertias, damping, friction loss, armature, springs,
gravity, integrator) with the scenario's time step, contacts off unless ``plant.truth.contacts``,
and the additions of :class:`~gpnft.plants.mjcf_sections.MjcfTruth`. Nominal = the same file through
:class:`mujoco.MjSpec` with every body's compiled inertial written back explicitly and scaled as
:class:`~gpnft.plants.mjcf_sections.MjcfNominal` declares; damping, friction loss and armature dropped unless kept.
"""

from __future__ import annotations

import copy
import dataclasses
import logging
import math
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from ..config import Scenario, models_dir
from ..config.convert import build as _build
from ..config.formula import Formula, FormulaError
from ..errors import ConfigError, ModelError
from .inertia import InertiaCheck
from .mjcf_sections import MjcfBodyNominal, MjcfJointExtra, MjcfNominal, MjcfTruth
from .payload import DEFAULT_RADIUS, add_payload, unit_inertia
from .published import ModelOptions, Preparation, prepared_spec
from .published import compile_model as _compile
from .stiction import StictionCheck
from .taskref import TaskSolution, solve_task, task_start

LOG = logging.getLogger("gpnft.plants")  # load-time warnings (a nominal model off by > 5x on a joint)
FRICTION_VELOCITY = 0.01  # rad/s (m/s): tanh(q'/v) smoothing of a kept friction loss in the nominal model
_NAN6 = [math.nan] * 6


@dataclass(frozen=True)
class JointInfo:
    """One controlled DoF: its joint, range (rad or m; None if unlimited), generalised-force limits."""

    name: str
    kind: str  # "hinge" or "slide"
    range: tuple[float, float] | None
    u_low: float
    u_high: float
    actuator: int  # index of its actuator in the file
    actuator_name: str  # its name ("" if unnamed)


@dataclass(frozen=True)
class ModelInfo:
    """What the config loader needs from an MJCF: its joints (DoF order), bodies, initial pose."""

    path: Path
    joints: list[JointInfo]
    bodies: list[str]
    q_home: list[float]
    home_source: str  # "keyframe 'home'" or "qpos0"
    options: ModelOptions = ModelOptions()
    prep: Preparation = Preparation()  # servo conversions and held joints
    keys: dict[str, list[float]] = field(default_factory=dict)  # keyframe name -> qpos of the controlled joints

    @property
    def names(self) -> list[str]:
        return [j.name for j in self.joints]


# ----------------------------------------------------------------------------- files


def resolve_model(model: str, source: str) -> Path:
    """plant.model as a file: absolute, relative to the config file, to the working folder, or packaged."""
    p = Path(model).expanduser()
    cands = [p] if p.is_absolute() else [Path(source).parent / p, Path.cwd() / p, models_dir() / p, models_dir() / f"{model}.xml"]
    for c in cands:
        if c.is_file():
            return c.resolve()
    packaged = ", ".join(sorted(f.name for f in models_dir().glob("*.xml")))
    raise ConfigError(source, "plant.model", f"no MJCF file {model!r} (relative to the config file, or packaged: {packaged})")


def _name(m: mujoco.MjModel, obj: mujoco.mjtObj, i: int) -> str:
    name = mujoco.mj_id2name(m, obj, i)
    return f"'{name}'" if name else f"#{i} (unnamed)"


# ----------------------------------------------------------------------------- checks


_JOINT_KIND = {int(mujoco.mjtJoint.mjJNT_HINGE): "hinge", int(mujoco.mjtJoint.mjJNT_SLIDE): "slide"}


def inspect_model(path: str | Path, options: ModelOptions = ModelOptions(), source: str = "<memory>") -> ModelInfo:
    """Load, prepare (:func:`prepared_spec`) and check an MJCF; :class:`ModelError` for anything the
    controller cannot handle."""
    spec, prep = prepared_spec(path, options, source)
    m = _compile(spec, path)
    J = mujoco.mjtObj.mjOBJ_JOINT
    A = mujoco.mjtObj.mjOBJ_ACTUATOR
    for j in range(m.njnt):
        t = int(m.jnt_type[j])
        if t not in _JOINT_KIND:
            kind = "free" if t == mujoco.mjtJoint.mjJNT_FREE else "ball"
            raise ModelError(
                path, f"joint {_name(m, J, j)}", f"{kind} joints are not supported (gpnft controls hinge and slide joints only)"
            )
    if m.ntendon:
        raise ModelError(
            path, f"tendon {_name(m, mujoco.mjtObj.mjOBJ_TENDON, 0)}", "tendons are not supported (they couple joints)"
        )
    if m.neq:
        raise ModelError(
            path,
            f"equality {_name(m, mujoco.mjtObj.mjOBJ_EQUALITY, 0)}",
            "equality constraints are not supported (the controlled joints must be independent)",
        )
    if m.nflex:
        raise ModelError(path, "flex", "deformable (flex) bodies are not supported")
    if m.njnt == 0:
        raise ModelError(path, "<worldbody>", "has no hinge or slide joint to control")
    per_joint: dict[int, list[int]] = {j: [] for j in range(m.njnt)}
    for a in range(m.nu):
        aname = _name(m, A, a)
        if m.actuator_trntype[a] != mujoco.mjtTrn.mjTRN_JOINT:
            raise ModelError(
                path, f"actuator {aname}", "only joint transmissions are supported (not tendon, site, slider-crank or body)"
            )
        if (
            m.actuator_gaintype[a] != mujoco.mjtGain.mjGAIN_FIXED
            or m.actuator_biastype[a] != mujoco.mjtBias.mjBIAS_NONE
            or m.actuator_dyntype[a] != mujoco.mjtDyn.mjDYN_NONE
            or m.actuator_gainprm[a, 0] == 0.0
        ):
            raise ModelError(
                path,
                f"actuator {aname}",
                "is not a motor (position/velocity servos, filters and general actuators with gain or bias terms "
                "are not supported; use <motor>)",
            )
        if getattr(m, "actuator_damping", np.zeros((m.nu, 1)))[a].any() or getattr(m, "actuator_armature", np.zeros(m.nu))[a]:
            raise ModelError(path, f"actuator {aname}", "actuator damping/armature is not supported (put them on the joint)")
        if getattr(m, "actuator_delay", np.zeros(m.nu))[a]:
            raise ModelError(path, f"actuator {aname}", "actuator delay is not supported")
        per_joint[int(m.actuator_trnid[a, 0])].append(a)
    joints = []
    for j in range(m.njnt):
        jname = mujoco.mj_id2name(m, J, j)
        jlabel = _name(m, J, j)
        acts = per_joint[j]
        if not jname:
            raise ModelError(path, f"joint {jlabel}", "a controlled joint needs a name (the axes are named after the joints)")
        if not acts:
            raise ModelError(
                path, f"joint {jlabel}", "has no actuator (every hinge/slide joint must be driven by exactly one motor)"
            )
        if len(acts) > 1:
            names = ", ".join(_name(m, A, a) for a in acts)
            raise ModelError(
                path, f"joint {jlabel}", f"is driven by {len(acts)} actuators ({names}); exactly one motor per joint is supported"
            )
        lo, hi = _force_interval(m, acts[0], j)
        rng = (float(m.jnt_range[j, 0]), float(m.jnt_range[j, 1])) if m.jnt_limited[j] else None
        joints.append(
            JointInfo(jname, _JOINT_KIND[int(m.jnt_type[j])], rng, lo, hi, acts[0], mujoco.mj_id2name(m, A, acts[0]) or "")
        )
    key = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "home")
    if key >= 0:
        q_home, home_source = m.key_qpos[key].tolist(), "keyframe 'home'"
    else:
        q_home, home_source = m.qpos0.tolist(), "qpos0"
    bodies = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) or f"body{b}" for b in range(1, m.nbody)]
    keys = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_KEY, k): m.key_qpos[k].tolist() for k in range(m.nkey)}
    keys.pop(None, None)
    return ModelInfo(Path(path).resolve(), joints, bodies, q_home, home_source, options, prep, keys)


def _force_interval(m: mujoco.MjModel, a: int, j: int) -> tuple[float, float]:
    """The generalised force (N m or N) actuator a can apply at joint j: gear * clip(gain * ctrl)."""
    k, g = float(m.actuator_gainprm[a, 0]), float(m.actuator_gear[a, 0])
    lo, hi = -math.inf, math.inf
    if m.actuator_ctrllimited[a]:
        lo, hi = sorted((k * m.actuator_ctrlrange[a, 0], k * m.actuator_ctrlrange[a, 1]))
    if m.actuator_forcelimited[a]:
        lo, hi = max(lo, m.actuator_forcerange[a, 0]), min(hi, m.actuator_forcerange[a, 1])
    lo, hi = sorted((g * lo, g * hi))
    if m.jnt_actfrclimited[j]:
        lo, hi = max(lo, m.jnt_actfrcrange[j, 0]), min(hi, m.jnt_actfrcrange[j, 1])
    return float(lo), float(hi)


# ----------------------------------------------------------------------------- config load


def prepare_raw(data: dict, source: str) -> tuple[dict, ModelInfo]:
    """Resolve plant.model, check the MJCF, and fill what a config may leave out for it.

    ``axes`` default to the model's joint names, ``simulation.q0`` to its keyframe ``home``
    (else qpos0) and ``simulation.qd0`` to zeros. Returns a new mapping and the model's info.
    """
    plant = data["plant"]
    model = plant.get("model")
    if not isinstance(model, str) or not model:
        raise ConfigError(source, "plant.model", "expected the path of an MJCF file (or a packaged model name)")
    options = ModelOptions.of(
        plant.get("joints"), plant.get("hold", {}), plant.get("servos", "torque"), source, plant.get("base", "refuse")
    )
    info = inspect_model(resolve_model(model, source), options, source)
    out = copy.deepcopy(data)
    if "axes" not in out:
        out["axes"] = info.names
    elif isinstance(out["axes"], list) and len(out["axes"]) != len(info.joints):
        raise ConfigError(
            source,
            "axes",
            f"the model has {len(info.joints)} controlled joints ({', '.join(info.names)}), got {len(out['axes'])} names",
        )
    sim = out.get("simulation")
    if isinstance(sim, dict):
        if isinstance(out.get("reference"), dict) and "q0" not in sim:
            sim["q0"] = task_start(out["reference"], info, source)  # IK at t = 0
        sim.setdefault("q0", info.q_home)
        sim.setdefault("qd0", 0.0)
    return out, info


def scenario_task(sc: Scenario, t: np.ndarray | None = None) -> TaskSolution:
    """The task reference of a loaded scenario as joint references on ``t`` (default: the run's grid)."""
    return solve_task(sc, inspect_model(sc.plant.model, model_options(sc), sc.source), t)


def model_options(sc: Scenario) -> ModelOptions:
    """The scenario's ``plant.joints``, ``plant.hold``, ``plant.servos`` and ``plant.base``."""
    return ModelOptions.of(sc.plant.joints, sc.plant.hold, sc.plant.servos, sc.source, sc.plant.base)


def check_scenario_ranges(sc: Scenario, info: ModelInfo) -> None:
    """q0 and the reference on the run's time grid must stay within every limited joint's range."""
    truth, nominal = sc.param_objects()
    _check_truth(truth, info, sc.source)
    _check_nominal(nominal, info, sc.source)
    if sc.task_reference is not None:
        solve_task(sc, info)  # IK over the horizon: an unreachable path is refused here; cached for the runs
    built = build_specs(dataclasses.replace(sc, plant=dataclasses.replace(sc.plant, model=str(info.path))), with_payload=False)
    truth_model, nominal_model = _compile(built.truth, info.path), _compile(built.nominal, info.path)
    check = InertiaCheck.of(info.names, truth_model, nominal_model, sc.simulation.q0)
    k_max = sc.controllers.nfttsm.K_max
    stiction = StictionCheck.of(info.names, truth_model, built.nominal_frictionloss, nominal_model, sc.simulation.q0, k_max)
    for line in check.warnings() + stiction.warnings():
        LOG.warning("%s: warning: %s", sc.source, line)
    for i, j in enumerate(info.joints):
        if j.range is None:
            continue
        lo, hi = j.range
        q0 = sc.simulation.q0[i]
        if not lo <= q0 <= hi:
            raise ConfigError(
                sc.source,
                "simulation.q0",
                f"joint '{j.name}' starts at {q0:g}, outside its range [{lo:g}, {hi:g}] ({info.home_source} or as set)",
            )
    steps = sc.steps
    t = np.arange(steps) * sc.simulation.dt
    p = truth.payload
    if p is not None:
        mass = Formula(p.mass)(t)
        bad = np.flatnonzero(~(mass > 0))
        if bad.size:
            k = int(bad[0])
            raise ConfigError(sc.source, "plant.truth.payload.mass", f"must stay > 0, is {mass[k]:g} kg at t = {t[k]:g} s")
    for i, (j, f) in enumerate(zip(info.joints, sc.reference_formulas(), strict=sc.task_reference is None)):
        if j.range is None:
            continue
        lo, hi = j.range
        q = f(t)
        bad = np.flatnonzero((q < lo) | (q > hi) | ~np.isfinite(q))
        if bad.size:
            k = int(bad[0])
            raise ConfigError(
                sc.source,
                f"reference[{i}]",
                f"q_d of joint '{j.name}' is {q[k]:g} at t = {t[k]:g} s, outside its range [{lo:g}, {hi:g}]",
            )


def _check_truth(truth: MjcfTruth, info: ModelInfo, source: str) -> dict[str, MjcfJointExtra]:
    extras = {}
    for name, value in truth.joints.items():
        if name not in info.names:
            raise ConfigError(
                source, f"plant.truth.joints.{name}", f"no such controlled joint (allowed: {', '.join(info.names)})"
            )
        extras[name] = _build(MjcfJointExtra, value, source, f"plant.truth.joints.{name}")
    p = truth.payload
    if p is not None:
        if p.body not in info.bodies:
            raise ConfigError(source, "plant.truth.payload.body", f"no body {p.body!r} (allowed: {', '.join(info.bodies)})")
        if len(p.pos) != 3:
            raise ConfigError(source, "plant.truth.payload.pos", f"expected 3 numbers (m, in the body's frame), got {len(p.pos)}")
        try:
            Formula(p.mass)
        except FormulaError as exc:
            raise ConfigError(source, "plant.truth.payload.mass", str(exc)) from None
    return extras


def _check_nominal(nominal: MjcfNominal, info: ModelInfo, source: str) -> dict[str, MjcfBodyNominal]:
    bodies = {}
    for name, value in nominal.bodies.items():
        if name not in info.bodies:
            raise ConfigError(source, f"plant.nominal.bodies.{name}", f"no such body (allowed: {', '.join(info.bodies)})")
        b = _build(MjcfBodyNominal, value if value is not None else {}, source, f"plant.nominal.bodies.{name}")
        if len(b.com_shift) != 3:
            raise ConfigError(source, f"plant.nominal.bodies.{name}.com_shift", f"expected 3 numbers (m), got {len(b.com_shift)}")
        bodies[name] = b
    return bodies


# ----------------------------------------------------------------------------- specs


@dataclass
class MjcfPlantSpecs:
    """The truth and nominal specs of an mjcf scenario, and what the simulation needs beside them."""

    truth: mujoco.MjSpec
    nominal: mujoco.MjSpec
    info: ModelInfo
    payload_mass: str | None  # formula of t (kg), or None
    payload_unit_inertia: float  # payload inertia per kg (m^2): 2/5 r^2
    nominal_damping: np.ndarray | None  # (n,) N m s/rad, added as D q' to the nominal bias
    nominal_frictionloss: np.ndarray | None  # (n,) N m, added as f tanh(q'/v) to the nominal bias


def build_specs(sc: Scenario, with_payload: bool = True) -> MjcfPlantSpecs:
    """Truth and nominal :class:`mujoco.MjSpec` of an mjcf scenario (already checked at load)."""
    info = inspect_model(sc.plant.model, model_options(sc), sc.source)
    truth_cfg, nominal_cfg = sc.param_objects()
    extras = _check_truth(truth_cfg, info, sc.source)
    body_cfg = _check_nominal(nominal_cfg, info, sc.source)
    truth, _ = prepared_spec(info.path, info.options)
    _rebuild_motors(truth, info)
    for j in info.joints:
        e = extras.get(j.name, MjcfJointExtra())
        js = truth.joint(j.name)
        damping = np.array(js.damping, dtype=float).ravel()  # [linear, polynomial terms...] in mujoco 4
        damping[0] += truth_cfg.damping + e.damping
        js.damping = damping.tolist()
        js.frictionloss = float(js.frictionloss) + truth_cfg.frictionloss + e.frictionloss
    if not truth_cfg.contacts:
        truth.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    payload = truth_cfg.payload if with_payload else None
    unit = unit_inertia(payload.radius if payload else DEFAULT_RADIUS)
    if payload is not None:
        m0 = float(Formula(payload.mass)(np.zeros(1))[0])  # > 0 on the whole run (checked at load)
        add_payload(truth.body(payload.body), payload.pos, m0, payload.radius)
    nominal = _nominal_spec(info, nominal_cfg, body_cfg)
    # mj_rne leaves passive forces out: NominalModel adds kept damping and friction loss itself
    damping = frictionloss = None
    if nominal_cfg.keep_damping:
        damping = np.array([_linear_damping(nominal.joint(j.name)) for j in info.joints])
    if nominal_cfg.keep_frictionloss:
        frictionloss = np.array([float(nominal.joint(j.name).frictionloss) for j in info.joints])
    return MjcfPlantSpecs(truth, nominal, info, payload.mass if payload else None, unit, damping, frictionloss)


def _linear_damping(js) -> float:
    return float(np.array(js.damping, dtype=float).ravel()[0])


def _rebuild_motors(spec: mujoco.MjSpec, info: ModelInfo) -> None:
    """Make every actuator a unit-gear motor whose ctrlrange is its joint's force interval, in DoF order.

    Actuators already in DoF order (the usual case) are changed in place, so sensors and keyframes
    that name them still compile; otherwise they are replaced by new ones in DoF order, same names.
    """
    acts = list(spec.actuators)
    if [j.actuator for j in info.joints] == list(range(len(acts))):
        pairs = [(j, acts[j.actuator]) for j in info.joints]
    else:
        for act in acts:
            spec.delete(act)
        pairs = [
            (j, spec.add_actuator(name=j.actuator_name or f"gpnft_{j.name}", target=j.name, trntype=mujoco.mjtTrn.mjTRN_JOINT))
            for j in info.joints
        ]
    for j, act in pairs:
        spec.joint(j.name).actfrclimited = mujoco.mjtLimited.mjLIMITED_FALSE
        act.set_to_motor()
        act.gear = [1.0, 0, 0, 0, 0, 0]
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_FALSE
        if math.isfinite(j.u_low) or math.isfinite(j.u_high):
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
            big = 1e12
            act.ctrlrange = [max(j.u_low, -big), min(j.u_high, big)]
        else:
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE


def _nominal_spec(info: ModelInfo, cfg: MjcfNominal, bodies: dict[str, MjcfBodyNominal]) -> mujoco.MjSpec:
    spec, _ = prepared_spec(info.path, info.options)
    m = _compile(spec, info.path)  # the inertials as compiled (from geoms where the file has none)
    spec, _ = prepared_spec(info.path, info.options)
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    for b in range(1, m.nbody):
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b)
        body = spec.body(name) if name else spec.bodies[b]
        per = bodies.get(name or "", MjcfBodyNominal())
        ms = cfg.mass_scale * per.mass_scale
        gi = cfg.inertia_scale if cfg.inertia_scale is not None else cfg.mass_scale
        pi = per.inertia_scale if per.inertia_scale is not None else per.mass_scale
        body.explicitinertial = True
        body.mass = float(m.body_mass[b]) * ms
        body.ipos = (m.body_ipos[b] + np.asarray(per.com_shift)).tolist()
        body.iquat = m.body_iquat[b].tolist()
        body.inertia = (m.body_inertia[b] * gi * pi).tolist()
        body.fullinertia = _NAN6
    for j in info.joints:
        js = spec.joint(j.name)
        if not cfg.keep_armature:
            js.armature = 0.0
        if not cfg.keep_damping:
            js.damping = np.zeros_like(np.array(js.damping, dtype=float).ravel()).tolist()
        if not cfg.keep_frictionloss:
            js.frictionloss = 0.0
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    return spec
