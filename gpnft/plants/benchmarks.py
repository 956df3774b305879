"""The paper's two benchmark plants: the two-link arm (models/two_link_arm.xml) and the
Clohessy-Wiltshire chaser (models/chaser.xml), their specs with a scenario's parameters written in,
the chaser's analytic CW terms, and their ``plant.truth`` / ``plant.nominal`` sections
(:class:`ArmParams`, :class:`ChaserParams`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from ..config import models_dir
from ..config.checks import LENGTH_RANGE, MASS_RANGE, within
from ..config.checks import check as _check
from .payload import DEFAULT_RADIUS, add_payload

PAYLOAD_RADIUS = DEFAULT_RADIUS  # m, sphere carried at the arm's tip
_INERTIA_RATIO_AXIAL = 0.01  # inertia about a link's own axis, as a fraction of m l^2 / 4


@dataclass(frozen=True)
class ArmParams:
    """Two-link arm: masses (kg) and lengths (m); COM at l/2, I = m l^2 / 4."""

    m1: float = field(metadata=_check(within(*MASS_RANGE, lo_open=False)))
    l1: float = field(metadata=_check(within(*LENGTH_RANGE, lo_open=False)))
    m2: float = field(metadata=_check(within(*MASS_RANGE, lo_open=False)))
    l2: float = field(metadata=_check(within(*LENGTH_RANGE, lo_open=False)))
    gravity: float = field(default=9.81, metadata=_check(within(0.0, 1000.0, lo_open=False)))


@dataclass(frozen=True)
class ChaserParams:
    """Chaser: mass (kg) and the target's mean orbital rate n0 (rad/s)."""

    mass: float = field(metadata=_check(within(*MASS_RANGE, lo_open=False)))
    n0: float = field(metadata=_check(within(0.0, 1.0, lo_open=False)))  # rad/s


def _set_link(spec: mujoco.MjSpec, index: int, mass: float, length: float) -> None:
    body = spec.body(f"link{index}")
    inertia = mass * length**2 / 4.0
    body.mass = mass
    body.ipos = [length / 2.0, 0.0, 0.0]
    body.inertia = [_INERTIA_RATIO_AXIAL * inertia, inertia, inertia]
    spec.geom(f"link{index}_geom").fromto = [0.0, 0.0, 0.0, length, 0.0, 0.0]


def arm_spec(params: ArmParams, payload_mass: float | None = None) -> mujoco.MjSpec:
    """The two-link arm's spec with the given parameters (and an optional tip payload body)."""
    spec = mujoco.MjSpec.from_file(str(models_dir() / "two_link_arm.xml"))
    _set_link(spec, 1, params.m1, params.l1)
    _set_link(spec, 2, params.m2, params.l2)
    spec.body("link2").pos = [params.l1, 0.0, 0.0]
    spec.site("tip").pos = [params.l2, 0.0, 0.0]
    spec.option.gravity = [0.0, 0.0, -params.gravity]
    if payload_mass is not None:
        add_payload(spec.body("link2"), [params.l2, 0.0, 0.0], payload_mass, PAYLOAD_RADIUS)
    return spec


def chaser_spec(params: ChaserParams) -> mujoco.MjSpec:
    spec = mujoco.MjSpec.from_file(str(models_dir() / "chaser.xml"))
    spec.body("chaser").mass = params.mass
    return spec


@dataclass(frozen=True)
class CWTerms:
    """Clohessy-Wiltshire generalised forces C e' + g = Cm e' + Gm e (N), shape (3, 3) each."""

    Cm: np.ndarray
    Gm: np.ndarray

    @classmethod
    def of(cls, p: ChaserParams) -> CWTerms:
        n0 = p.n0
        Cm = p.mass * np.array([[0.0, -2 * n0, 0.0], [2 * n0, 0.0, 0.0], [0.0, 0.0, 0.0]])
        Gm = p.mass * np.diag([-3 * n0**2, 0.0, n0**2])
        return cls(Cm, Gm)
