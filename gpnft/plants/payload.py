"""A payload carried by a body of the truth: a point-like sphere whose mass follows a formula of t.

Its inertia about its centre is that of a solid sphere, 2/5 m r^2, so per kilogram it is
``unit_inertia(radius)`` and the loop scales it with the mass each step.
"""

from __future__ import annotations

import mujoco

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
