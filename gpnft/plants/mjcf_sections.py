"""The ``plant.truth`` and ``plant.nominal`` sections of an MJCF plant (declared with its kind in
gpnft/plants/kinds.py): what the truth adds to the file as written, and the nominal model's
declared mis-parameterisation."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..config.checks import LENGTH_RANGE, MAX_PASSIVE, SCALE_RANGE, magnitude, within
from ..config.checks import check as _check

Vec = list[float]


@dataclass(frozen=True)
class MjcfJointExtra:
    """Passive effects added to one joint of the truth (N m s/rad or N s/m; N m or N)."""

    damping: float = field(default=0.0, metadata=_check(within(0.0, MAX_PASSIVE, lo_open=False)))
    frictionloss: float = field(default=0.0, metadata=_check(within(0.0, MAX_PASSIVE, lo_open=False)))


@dataclass(frozen=True)
class MjcfPayload:
    """A sphere carried by a named body of the truth; mass (kg) is a formula of t."""

    body: str
    mass: str
    pos: Vec = field(default_factory=lambda: [0.0, 0.0, 0.0], metadata={"per_axis": False, "check": magnitude(LENGTH_RANGE[1])})
    radius: float = field(default=0.03, metadata=_check(within(*LENGTH_RANGE, lo_open=False)))


@dataclass(frozen=True)
class MjcfTruth:
    """``plant.truth`` of ``kind: mjcf``: the MJCF as written plus these additions.

    ``damping``/``frictionloss`` are added to every controlled joint, ``joints: {name: {damping,
    frictionloss}}`` to single ones; ``contacts: false`` (default) disables all contacts.
    """

    damping: float = field(default=0.0, metadata=_check(within(0.0, MAX_PASSIVE, lo_open=False)))
    frictionloss: float = field(default=0.0, metadata=_check(within(0.0, MAX_PASSIVE, lo_open=False)))
    joints: dict = field(default_factory=dict)
    payload: MjcfPayload | None = None
    contacts: bool = False


@dataclass(frozen=True)
class MjcfBodyNominal:
    """Mis-parameterisation of one body in the nominal model (multiplies the global scales)."""

    mass_scale: float = field(default=1.0, metadata=_check(within(*SCALE_RANGE, lo_open=False)))
    inertia_scale: float | None = field(default=None, metadata=_check(within(*SCALE_RANGE, lo_open=False)))
    com_shift: Vec = field(
        default_factory=lambda: [0.0, 0.0, 0.0], metadata={"per_axis": False, "check": magnitude(LENGTH_RANGE[1])}
    )


@dataclass(frozen=True)
class MjcfNominal:
    """``plant.nominal`` of ``kind: mjcf``: the same MJCF with a declared mis-parameterisation.

    Masses scale by ``mass_scale``, inertias about the COM by ``inertia_scale`` (default: the
    mass scale), per body times ``bodies: {name: {mass_scale, inertia_scale, com_shift [m, body
    frame]}}``. Damping and friction loss are dropped unless ``keep_*`` is true; armature (the
    drive's reflected rotor inertia, a datasheet value that no payload or tooling changes) is kept
    as written unless ``keep_armature: false`` (docs/your-own-robot.md, "Armature").
    """

    mass_scale: float = field(default=1.0, metadata=_check(within(*SCALE_RANGE, lo_open=False)))
    inertia_scale: float | None = field(default=None, metadata=_check(within(*SCALE_RANGE, lo_open=False)))
    bodies: dict = field(default_factory=dict)
    keep_damping: bool = False
    keep_frictionloss: bool = False
    keep_armature: bool = True
