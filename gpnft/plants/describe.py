"""``gpnft describe``: the truth beside the controller's nominal model, per body and per joint.

Everything is read from the two compiled MuJoCo models the run would use (any plant kind), so
what is printed is what the simulation and the controller see: the gap the GP has to learn.
"""

from __future__ import annotations

import math

import mujoco

from ..config import Scenario
from .base import Plant
from .inertia import InertiaCheck
from .kinds import PLANT_KINDS
from .stiction import StictionCheck


def _v(x) -> str:
    return "[" + ", ".join(f"{float(a):.4g}" for a in x) + "]"


def _pair(a: float | None, b: float | None) -> str:
    fa = "–" if a is None else f"{a:.4g}"
    fb = "–" if b is None else f"{b:.4g}"
    return fa if fa == fb else f"{fa} / {fb}"


def _bodies(m: mujoco.MjModel) -> dict[str, int]:
    return {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) or f"body{b}": b for b in range(1, m.nbody)}


def describe(sc: Scenario) -> str:
    """A Markdown report: model, options, bodies (mass, COM, inertia) and joints, truth vs nominal."""
    plant = Plant(sc)
    t, nm = plant.model, plant.nominal.model
    contacts = not (t.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT)
    lines = [
        f"# {sc.name}: truth vs nominal",
        "",
        f"- config: {sc.source}",
        f"- plant: {sc.plant.kind} ({PLANT_KINDS[sc.plant.kind].description}), model {sc.plant.model}",
        f"- {plant.n} controlled DoF: {', '.join(sc.axes)}",
        f"- gravity {_v(t.opt.gravity)} m/s^2, time step {t.opt.timestep:g} s, contacts {'on' if contacts else 'off'}",
        "",
        *(
            ["## The model as prepared (truth and nominal alike)", "", *(f"- {x}" for x in plant.preparation), ""]
            if plant.preparation
            else []
        ),
        "## Bodies (cells: truth / nominal; one value where they agree)",
        "",
        "| body | mass (kg) | COM in body frame (m) | principal inertia about COM (kg m^2) |",
        "|---|---|---|---|",
    ]
    tb, nb = _bodies(t), _bodies(nm)
    for name in list(dict.fromkeys([*tb, *nb])):
        i, j = tb.get(name), nb.get(name)
        mass = _pair(t.body_mass[i] if i is not None else None, nm.body_mass[j] if j is not None else None)
        com_t = _v(t.body_ipos[i]) if i is not None else "–"
        com_n = _v(nm.body_ipos[j]) if j is not None else "–"
        in_t = _v(t.body_inertia[i]) if i is not None else "–"
        in_n = _v(nm.body_inertia[j]) if j is not None else "–"
        com = com_t if com_t == com_n else f"{com_t} / {com_n}"
        inertia = in_t if in_t == in_n else f"{in_t} / {in_n}"
        lines.append(f"| {name} | {mass} | {com} | {inertia} |")
    nom_d = plant.nominal.damping
    nom_f = plant.nominal.frictionloss
    lines += [
        "",
        "## Joints (cells: truth / nominal)",
        "",
        "| joint | type | damping | friction loss | armature | range | torque limit |",
        "|---|---|---|---|---|---|---|",
    ]
    for k, axis in enumerate(sc.axes):
        jt = int(t.dof_jntid[k])
        kind = "slide" if t.jnt_type[jt] == mujoco.mjtJoint.mjJNT_SLIDE else "hinge"
        d_n = 0.0 if nom_d is None else float(nom_d[k])
        f_n = 0.0 if nom_f is None else float(nom_f[k])
        rng = f"[{t.jnt_range[jt, 0]:.4g}, {t.jnt_range[jt, 1]:.4g}]" if t.jnt_limited[jt] else "unlimited"
        lo, hi = plant.u_low[k], plant.u_high[k]
        lim = "none" if not (math.isfinite(lo) or math.isfinite(hi)) else f"[{lo:.4g}, {hi:.4g}]"
        lines.append(
            f"| {axis} | {kind} | {_pair(t.dof_damping[k], d_n)} | {_pair(t.dof_frictionloss[k], f_n)} | "
            f"{_pair(t.dof_armature[k], nm.dof_armature[k])} | {rng} | {lim} |"
        )
    check = InertiaCheck.of(list(sc.axes), t, nm, sc.simulation.q0)
    lines += ["", "## Effective inertia diag H(q0) (armature included)", "", *check.table()]
    lines += [f"- warning: {w}" for w in check.warnings()]
    stiction = StictionCheck.of(list(sc.axes), t, nom_f, nm, sc.simulation.q0, sc.controllers.nfttsm.K_max)
    lines += [f"- warning: {w}" for w in stiction.warnings()]
    lines += ["", _payload_note(sc, plant), ""]
    return "\n".join(lines)


def _payload_note(sc: Scenario, plant: Plant) -> str:
    if plant.payload_body < 0:
        return "No payload. The nominal model has no damping or friction loss unless shown above."
    return (
        f"The truth carries a payload of {plant.payload_formula} kg (a formula of t, the mass shown is at t = 0); "
        "the nominal model does not."
    )
