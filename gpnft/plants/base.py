"""MuJoCo plants: the true model, the controller's nominal model, and external forces.

Both models are compiled from the same MJCF in ``models/`` through :class:`mujoco.MjSpec`,
with the scenario's true and nominal parameters written into the same bodies, so the nominal
model can never drift from the truth's structure. The nominal H0(q) and C0 q' + g0 come from
MuJoCo on the nominal model; generalised forces a kind's MJCF does not model (the chaser's
Clohessy-Wiltshire terms, ``PlantSpecs.extra_bias``) are added analytically: the true ones by the
kind's ``external_forces`` hook, the nominal ones into the nominal bias.
"""

from __future__ import annotations

import logging

import mujoco
import numpy as np

from ..config import Scenario
from ..errors import ConfigError
from .benchmarks import PAYLOAD_RADIUS, CWTerms, arm_spec, chaser_spec  # noqa: F401 - re-exported
from .kinds import PLANT_KINDS

MUJOCO_LOG = logging.getLogger("gpnft.mujoco")


def log_mujoco_warning(message: str) -> None:
    """MuJoCo's warning callback: to the ``gpnft.mujoco`` logger instead of MUJOCO_LOG.TXT in the
    working folder (MuJoCo writes that file only when no callback is installed)."""
    MUJOCO_LOG.warning("MuJoCo warning: %s", " ".join(message.split()))


def route_mujoco_warnings() -> None:
    """Install :func:`log_mujoco_warning` unless the application has its own callback already.

    Called at import; simulations swap in a silent callback while stepping (they report
    divergence in ``Rollout.status``) and restore whatever was installed before.
    """
    if mujoco.get_mju_user_warning() is None:
        mujoco.set_mju_user_warning(log_mujoco_warning)


route_mujoco_warnings()


def _limit_actuators(spec: mujoco.MjSpec, limits: list[float] | None) -> None:
    for i, act in enumerate(spec.actuators):
        if limits is None:
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        else:
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.ctrlrange = [-limits[i], limits[i]]


class NominalModel:
    """The controller's model: H0(q) and C0(q, q') q' + g0(q) from MuJoCo on the nominal MJCF."""

    def __init__(
        self,
        model: mujoco.MjModel,
        extra_bias: CWTerms | None,
        damping: np.ndarray | None = None,
        frictionloss: np.ndarray | None = None,
        friction_velocity: float = 0.01,
    ):
        self.model = model
        self.damping = damping  # (n,) kept joint damping: bias += D q'
        self.frictionloss = frictionloss  # (n,) kept friction loss: bias += f tanh(q' / friction_velocity)
        self._inv_fv = 1.0 / friction_velocity
        self.data = mujoco.MjData(model)
        self.n = model.nv
        self.extra_bias = extra_bias  # bias += Cm q' + Gm q (analytic terms the MJCF does not model)
        self._qpos = self.data.qpos
        self._qvel = self.data.qvel
        self._tmp = np.zeros(self.n)
        self.constant_mass = bool(np.all(model.jnt_type == mujoco.mjtJoint.mjJNT_SLIDE))
        self._H_const = None
        if self.constant_mass:
            self._H_const = np.zeros((self.n, self.n))
            self._fill_mass(self._H_const)

    def _fill_mass(self, H_out: np.ndarray) -> None:
        m, d = self.model, self.data
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_crb(m, d)
        mujoco.mj_fullM(m, d, H_out)

    def mass_and_bias(self, q: np.ndarray, qd: np.ndarray, H_out: np.ndarray, bias_out: np.ndarray) -> None:
        """Write H0(q) (n, n) and C0 q' + g0 (n,) at the state (q, q') into the given buffers."""
        m, d = self.model, self.data
        self._qpos[:] = q
        self._qvel[:] = qd
        if self.constant_mass:
            H_out[:] = self._H_const
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
        else:
            self._fill_mass(H_out)
        mujoco.mj_comVel(m, d)
        mujoco.mj_rne(m, d, 0, bias_out)
        if self.extra_bias is not None:
            np.dot(self.extra_bias.Cm, qd, out=self._tmp)
            bias_out += self._tmp
            np.dot(self.extra_bias.Gm, q, out=self._tmp)
            bias_out += self._tmp
        if self.damping is not None:
            np.multiply(self.damping, qd, out=self._tmp)
            bias_out += self._tmp
        if self.frictionloss is not None:
            np.multiply(qd, self._inv_fv, out=self._tmp)
            np.tanh(self._tmp, out=self._tmp)
            self._tmp *= self.frictionloss
            bias_out += self._tmp


def _compile(spec: mujoco.MjSpec, source: str, what: str) -> mujoco.MjModel:
    """spec.compile(), with MuJoCo's refusal (e.g. a body too light) as a one-line ConfigError."""
    try:
        return spec.compile()
    except ValueError as exc:
        raise ConfigError(source, what, f"MuJoCo cannot compile the model: {' '.join(str(exc).split())[:200]}") from None


class Plant:
    """The true MuJoCo plant of a scenario, with its nominal model beside it."""

    def __init__(self, scenario: Scenario, with_payload: bool = True):
        kind = scenario.plant.kind
        built = PLANT_KINDS[kind].build(scenario, with_payload)
        spec, nom_spec = built.truth, built.nominal
        self.payload_formula = payload = built.payload_formula
        self.payload_unit_inertia = built.payload_unit_inertia  # kg m^2 per kg of payload
        self.preparation: list[str] = built.preparation  # mjcf: servo conversions and held joints, one line each
        self.kind_data = built.kind_data  # the kind's own, for its hooks (PlantSpecs.kind_data)
        self.extra_bias = built.extra_bias  # the truth's Cm q' + Gm q beyond MuJoCo (the kind's hook applies it)
        nominal_passive = built.nominal_passive
        for s in (spec, nom_spec):
            s.option.timestep = scenario.simulation.dt
        if not built.own_limits or scenario.plant.actuator_limit is not None:  # own limits: null = the model's
            _limit_actuators(spec, scenario.plant.actuator_limit)
        self.spec = spec
        self.model = _compile(spec, scenario.source, "plant.truth")
        self.data = mujoco.MjData(self.model)
        self.nominal = NominalModel(
            _compile(nom_spec, scenario.source, "plant.nominal"), built.nominal_extra_bias, **nominal_passive
        )
        self.n = self.model.nv
        if self.n != scenario.n:
            raise ConfigError(scenario.source, "axes", f"the model has {self.n} DoF, got {scenario.n} axis names")
        self.kind = kind
        self.payload_body = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, "payload") if payload is not None else -1
        lo = self.model.actuator_ctrlrange[:, 0].copy()
        hi = self.model.actuator_ctrlrange[:, 1].copy()
        limited = self.model.actuator_ctrllimited.astype(bool)
        self.u_low = np.where(limited, lo, -np.inf)
        self.u_high = np.where(limited, hi, np.inf)

    def reset(self, q0, qd0) -> None:
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = q0
        self.data.qvel[:] = qd0
        mujoco.mj_forward(self.model, self.data)

    def true_mass_and_bias(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """H(q) and C q' + g of the true plant (including the kind's analytic terms), for tests and analysis."""
        d = mujoco.MjData(self.model)
        d.qpos[:] = q
        d.qvel[:] = qd
        mujoco.mj_forward(self.model, d)
        H = np.zeros((self.n, self.n))
        mujoco.mj_fullM(self.model, d, H)
        bias = d.qfrc_bias.copy()
        if self.extra_bias is not None:
            bias += self.extra_bias.Cm @ qd + self.extra_bias.Gm @ q
        return H, bias
