"""A published MJCF arm as the controller needs it: controlled joints chosen, the others held,
servos turned into torque motors (:mod:`.held`, :mod:`.servos`), on the :class:`mujoco.MjSpec`
before anything else reads it, so the truth and the nominal model are prepared alike."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import mujoco

from ..errors import ConfigError, ModelError
from .held import Held, hold_joints, select_joints
from .servos import Conversion, convert_servos

_HINGE_SLIDE = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))


@dataclass(frozen=True)
class ModelOptions:
    """``plant.joints``, ``plant.hold``, ``plant.servos`` and ``plant.base`` of an mjcf scenario (hashable)."""

    joints: tuple[str, ...] | None = None
    hold: tuple[tuple[str, float], ...] = ()
    servos: str = "torque"  # "torque": servos become torque motors; "refuse": a servo is an error
    base: str = "refuse"  # "fixed": a free root joint is welded to the world at its held pose; "refuse": an error

    @classmethod
    def of(cls, joints, hold, servos, source: str = "<memory>", base: str = "refuse") -> ModelOptions:
        """From the raw or typed plant fields; one-line :class:`ConfigError` for a wrong type."""
        if joints is not None and (not isinstance(joints, list) or not all(isinstance(j, str) for j in joints)):
            raise ConfigError(source, "plant.joints", "expected a list of joint names")
        if not isinstance(hold, dict):
            raise ConfigError(source, "plant.hold", "expected a mapping {joint: value} (rad or m)")
        for name, value in hold.items():
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ConfigError(source, f"plant.hold.{name}", f"expected a number (rad or m), got {value!r}")
        if servos not in ("torque", "refuse"):
            raise ConfigError(source, "plant.servos", f"got {servos!r}, allowed: 'torque', 'refuse'")
        if base not in ("fixed", "refuse"):
            raise ConfigError(source, "plant.base", f"got {base!r}, allowed: 'fixed', 'refuse'")
        held = tuple((str(k), float(v)) for k, v in hold.items())
        return cls(None if joints is None else tuple(joints), held, servos, base)


@dataclass(frozen=True)
class Preparation:
    """What was done to the file: servo conversions and held joints (with what went with them)."""

    conversions: list[Conversion] = field(default_factory=list)
    held: Held | None = None

    def lines(self) -> list[str]:
        """One line per converted actuator, then the held joints: for describe and the start of a run."""
        return [c.line() for c in self.conversions] + (self.held.lines() if self.held else [])


def load_spec(path: str | Path) -> mujoco.MjSpec:
    """Parse an MJCF file (meshes, includes and assets resolve relative to it, as MuJoCo does)."""
    try:
        return mujoco.MjSpec.from_file(str(path))
    except Exception as exc:  # noqa: BLE001 - MuJoCo raises ValueError/RuntimeError with its own text
        raise ModelError(path, "<mujoco>", f"cannot load: {_first_line(exc)}") from None


def prepared_spec(path: str | Path, options: ModelOptions, source: str = "<memory>") -> tuple[mujoco.MjSpec, Preparation]:
    """The file's spec with its controlled joints selected, the others held and its servos converted."""
    spec = load_spec(path)
    return spec, prepare(spec, path, options, source)


def prepare(spec: mujoco.MjSpec, path: str | Path, options: ModelOptions, source: str = "<memory>") -> Preparation:
    """Select, hold and convert in place on ``spec`` (parsed from ``path``); the held values come from
    the keyframe 'home' (else qpos0), overridden by ``options.hold``."""
    m = compile_model(spec, path)
    controlled = select_joints(m, path, None if options.joints is None else list(options.joints), base=options.base)
    key = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "home")
    qpos = (m.key_qpos[key] if key >= 0 else m.qpos0).copy()
    for name, value in options.hold:
        j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        held_names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, i) for i in range(m.njnt)]
        held_names = [n for n in held_names if n and n not in controlled]
        if j < 0 or name in controlled or int(m.jnt_type[j]) not in _HINGE_SLIDE:
            why = f"no held hinge or slide joint of that name (held: {', '.join(held_names) or 'none'})"
            raise ConfigError(source, f"plant.hold.{name}", why)
        qpos[int(m.jnt_qposadr[j])] = value
    held = hold_joints(spec, m, path, controlled, qpos, tuple(name for name, _ in options.hold))
    conversions = convert_servos(spec, compile_model(spec, path), path, convert=options.servos == "torque")
    return Preparation(conversions, held)


def compile_model(spec: mujoco.MjSpec, path: str | Path) -> mujoco.MjModel:
    """spec.compile(), MuJoCo's refusal as a one-line :class:`ModelError` naming the file."""
    try:
        return spec.compile()
    except Exception as exc:  # noqa: BLE001 - MuJoCo raises ValueError/RuntimeError with its own text
        raise ModelError(path, "<mujoco>", f"does not compile: {_first_line(exc)}") from None


def _first_line(exc: Exception) -> str:
    text = " ".join(str(exc).split("\n")[:2]).strip()
    return text.removeprefix("Error: ").strip() or type(exc).__name__
