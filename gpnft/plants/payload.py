"""A payload carried by a body of the truth: a point-like sphere whose mass follows a formula of t.

Its inertia about its centre is that of a solid sphere, 2/5 m r^2, so per kilogram it is
``unit_inertia(radius)`` and the loop scales it with the mass each step (:func:`payload_forces`, the
external-force hook of the kinds that carry one).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import mujoco
import numpy as np

from ..config.formula import Formula
from ..errors import ConfigError

DEFAULT_RADIUS = 0.03  # m


def unit_inertia(radius: float) -> float:
    """Inertia (kg m^2) per kg of a solid sphere of ``radius`` (m): 2/5 r^2."""
    return 0.4 * radius**2


def add_payload(parent: mujoco.MjsBody, pos: list[float], mass: float, radius: float = DEFAULT_RADIUS) -> mujoco.MjsBody:
    """A body ``payload`` at ``pos`` (m, in the parent's frame) of ``mass`` (kg), with a sphere geom
    that draws it and takes part in no contact."""
    body = parent.add_body(name="payload", pos=list(pos))
    body.explicitinertial = True
    body.ipos = [0.0, 0.0, 0.0]
    body.mass = mass
    body.inertia = [unit_inertia(radius) * mass] * 3
    body.add_geom(
        name="payload_geom",
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=[radius, 0, 0],
        contype=0,
        conaffinity=0,
        rgba=[0.9, 0.8, 0.2, 1.0],
    )
    return body


def payload_forces(plant: Any, t: np.ndarray, source: str) -> Callable[[int], None] | None:
    """``forces(k)``: the payload body's mass m_L(t_k) (kg) and inertia m_L(t_k) times the unit sphere
    inertia (kg m²), written into the truth's model (None without a payload)."""
    pb = plant.payload_body
    if pb < 0:
        return None
    ML = Formula(plant.payload_formula)(t)
    if np.any(ML <= 0):
        raise ConfigError(source, "plant.payload_mass", "must stay > 0 kg during the run")
    m = plant.model
    body_mass, body_inertia, unit = m.body_mass, m.body_inertia[pb], plant.payload_unit_inertia

    def forces(k: int) -> None:
        body_mass[pb] = ML[k]
        body_inertia[:] = unit * ML[k]

    return forces
