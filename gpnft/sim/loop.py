"""The closed loop: MuJoCo plant, nominal model, controller, external forces.

Everything that does not change per step (references, u_d(t), payload masses, array views
into MuJoCo's buffers, bound functions) is computed before the loop; the loop itself copies
into preallocated arrays and calls ``mj_step``. Logging happens after the run, columnar.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import mujoco
import numpy as np

from ..config import Scenario
from ..config.formula import Formula
from ..controllers.base import Controller, StepInput
from ..errors import ConfigError
from ..plants.base import Plant
from ..plants.sensors import Sensors

CHECK_EVERY = 50  # steps between divergence checks (non-finite state, MuJoCo warnings)
CHUNK_S = 0.25  # s of simulated time between on_chunk calls (live streaming)


@dataclass
class Rollout:
    """A closed-loop run, sampled at the start of every control step.

    Arrays are (steps, n) unless noted; ``d_true`` is the true lumped disturbance
    d = q'' - H0(q)^-1 u from MuJoCo's acceleration; ``mu``/``var`` the controller's estimate.
    ``scene_*`` hold body poses at ``scene_hz`` for the 3D view (world frame, MuJoCo order).
    """

    scenario: Scenario
    controller: str
    controller_params: dict
    axes: list[str]
    dt: float
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    qr: np.ndarray
    qrd: np.ndarray
    qrdd: np.ndarray
    u: np.ndarray
    ud: np.ndarray
    s: np.ndarray
    mu: np.ndarray
    var: np.ndarray
    d_true: np.ndarray
    scene_t: np.ndarray
    scene_xpos: np.ndarray
    scene_xquat: np.ndarray
    steps: int
    status: str = "ok"
    wall_s: float = 0.0
    extras: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def pos_error(self) -> np.ndarray:
        return self.q - self.qr

    @property
    def vel_error(self) -> np.ndarray:
        return self.qd - self.qrd


def reference_arrays(scenario: Scenario, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q_d, q_d', q_d'' on the time grid t, each (len(t), n)."""
    fs = scenario.reference_formulas()
    return tuple(np.stack([f.derivative(t, o) for f in fs], axis=1) for o in range(3))


def disturbance_array(scenario: Scenario, t: np.ndarray) -> np.ndarray:
    return np.stack([f(t) for f in scenario.disturbance_formulas()], axis=1)


def simulate(
    scenario: Scenario,
    controller: Controller,
    plant: Plant | None = None,
    duration: float | None = None,
    progress: Callable[[int], None] | None = None,
    record_scene: bool = True,
    on_chunk: Callable[[Rollout, int], bool | None] | None = None,
    chunk_s: float = CHUNK_S,
) -> Rollout:
    """Run the closed loop for ``duration`` (s, default the scenario's) and return a Rollout.

    A run that diverges stops early with ``status`` saying why; the arrays hold what was
    computed until then. ``on_chunk(part, k0)``, if given, receives the rows [k0, k0 + len(part.t))
    as a Rollout about every ``chunk_s`` of simulated time (at the periodic checks, outside the
    per-step work) and the remaining rows after the loop, e.g. to stream them to a viewer; a callback
    that returns False gets the same rows again, with more, at the next call.
    """
    plant = plant or Plant(scenario)
    sim = scenario.simulation
    dt = sim.dt
    steps = int(round((duration or sim.duration) / dt))
    n = plant.n
    t = np.arange(steps) * dt
    QR, QRD, QRDD = reference_arrays(scenario, t)
    UD = disturbance_array(scenario, t)
    Q, QD, QDD, U, S, MU, VAR = (np.zeros((steps, n)) for _ in range(7))
    H0s = np.zeros((steps, n, n))
    scene_stride = max(1, int(round(1.0 / (sim.scene_hz * dt))))
    n_scene = (steps + scene_stride - 1) // scene_stride if record_scene else 0
    nbody = plant.model.nbody
    XPOS = np.zeros((n_scene, nbody, 3))
    XQUAT = np.zeros((n_scene, nbody, 4))

    plant.reset(sim.q0, sim.qd0)
    controller.reset(n, dt, plant.u_low, plant.u_high)
    x = StepInput(n)
    u = np.zeros(n)
    m, d = plant.model, plant.data
    sens = Sensors.for_plant(scenario.sensors, m, n, dt) if scenario.sensors.enabled else None
    xs = x  # the true state: x itself unless a sensor model stands between plant and controller
    if sens is not None:
        xs = x.truth = StepInput(n)
        sens.reset(d.qpos, d.qvel)
        measure = sens.measure
        QM, QDM, QDDM, H0m = np.zeros((steps, n)), np.zeros((steps, n)), np.zeros((steps, n)), np.zeros((steps, n, n))
    qpos, qvel, qacc, ctrl, qfrc = d.qpos, d.qvel, d.qacc, d.ctrl, d.qfrc_applied
    xpos, xquat = d.xpos, d.xquat
    nominal = plant.nominal.mass_and_bias
    compute = controller.compute
    step = mujoco.mj_step
    s_c, mu_c, var_c = controller.s, controller.mu, controller.var
    cw = plant.cw
    if cw is not None:
        xfrc = d.xfrc_applied[plant.chaser_body, :3]
        f_tmp = np.zeros(3)
        Cm_neg, Gm_neg = -cw.Cm, -cw.Gm
    payload = plant.payload_body >= 0
    if payload:
        ML = Formula(plant.payload_formula)(t)
        if np.any(ML <= 0):
            raise ConfigError(scenario.source, "plant.payload_mass", "must stay > 0 kg during the run")
        body_mass = m.body_mass
        body_inertia = m.body_inertia[plant.payload_body]
        pb = plant.payload_body
        unit_inertia = plant.payload_unit_inertia
    warn_stats = [d.warning[w] for w in _WARNINGS]
    progress_every = max(1, steps // 100)
    chunk_steps = max(1, int(round(chunk_s / dt)))
    sent = 0

    def rows(a: int, b: int) -> Rollout:
        sl = slice(a, b)
        j0, j1 = ((a + scene_stride - 1) // scene_stride, (b + scene_stride - 1) // scene_stride) if record_scene else (0, 0)
        return Rollout(
            scenario=scenario,
            controller=controller.name,
            controller_params=controller.params(),
            axes=list(scenario.axes),
            dt=dt,
            t=t[sl],
            q=Q[sl],
            qd=QD[sl],
            qdd=QDD[sl],
            qr=QR[sl],
            qrd=QRD[sl],
            qrdd=QRDD[sl],
            u=U[sl],
            ud=UD[sl],
            s=S[sl],
            mu=MU[sl],
            var=VAR[sl],
            d_true=QDD[sl] - np.linalg.solve(H0s[sl], U[sl][..., None])[..., 0],
            scene_t=t[j0 * scene_stride : j1 * scene_stride : scene_stride],
            scene_xpos=XPOS[j0:j1],
            scene_xquat=XQUAT[j0:j1],
            steps=b - a,
            extras=measured(sl) if sens is not None else {},
        )

    def measured(sl: slice) -> dict:
        labels = [f"{s}[{a}]" for s in ("q", "qd", "qdd_last") for a in scenario.axes]
        return {
            "measured": {"q": QM[sl], "qd": QDM[sl], "qdd_last": QDDM[sl], "H0": H0m[sl]},
            "series": {"/sensors/measured": (labels, np.concatenate([QM[sl], QDM[sl], QDDM[sl]], axis=1))},
        }

    status = "ok"
    done = steps
    t0 = time.perf_counter()
    previous_handler = mujoco.get_mju_user_warning()
    previous_np_errors = np.seterr(all="ignore")  # a diverging loop overflows; its status says so
    mujoco.set_mju_user_warning(_quiet_warning)  # divergence is reported in Rollout.status
    try:
        for k in range(steps):
            x.t = xs.t = t[k]
            xs.q[:] = qpos
            xs.qd[:] = qvel
            if sens is not None:
                nominal(xs.q, xs.qd, xs.H0, xs.bias0)
                measure(qpos, qvel, x.q, x.qd, x.qdd_last)
            x.qr[:] = QR[k]
            x.qrd[:] = QRD[k]
            x.qrdd[:] = QRDD[k]
            nominal(x.q, x.qd, x.H0, x.bias0)
            compute(x, u)
            ctrl[:] = u
            qfrc[:] = UD[k]
            if cw is not None:
                np.dot(Cm_neg, qvel, out=xfrc)
                np.dot(Gm_neg, qpos, out=f_tmp)
                xfrc += f_tmp
            if payload:
                body_mass[pb] = ML[k]
                body_inertia[:] = unit_inertia * ML[k]
            step(m, d)
            if record_scene and k % scene_stride == 0:  # mj_step's kinematics are of the state before it: q[k]
                j = k // scene_stride
                XPOS[j] = xpos
                XQUAT[j] = xquat
            Q[k] = xs.q
            QD[k] = xs.qd
            QDD[k] = qacc
            U[k] = u
            S[k] = s_c
            MU[k] = mu_c
            VAR[k] = var_c
            H0s[k] = xs.H0
            xs.qdd_last[:] = qacc
            if sens is not None:
                QM[k] = x.q
                QDM[k] = x.qd
                QDDM[k] = x.qdd_last
                H0m[k] = x.H0
            if warn_stats[0].number or warn_stats[1].number or warn_stats[2].number or warn_stats[3].number:
                status = f"diverged at t = {t[k]:.4f} s: {_divergence(d, Q[k], U[k])}"
                done = max(k, 1)
                break
            if k % CHECK_EVERY == 0:
                if progress is not None and k % progress_every == 0:
                    progress(k)
                if not (np.isfinite(Q[k]).all() and np.isfinite(U[k]).all()):  # warnings are checked above
                    status = f"diverged at t = {t[k]:.4f} s: non-finite state or control"
                    done = k + 1
                    break
                if on_chunk is not None and k + 1 - sent >= chunk_steps:
                    if on_chunk(rows(sent, k + 1), sent) is not False:  # False: not taken, offer them again
                        sent = k + 1
    except np.linalg.LinAlgError:  # a controller solving with a nominal H0(q) gone singular
        status = f"diverged at t = {t[k]:.4f} s: the nominal mass matrix became singular"
        done = max(k, 1)
    except ValueError as exc:  # MuJoCo raises its engine errors (mju_error) as ValueError
        if "engine error" not in str(exc):
            raise
        status = f"diverged at t = {t[k]:.4f} s: MuJoCo engine error: {' '.join(str(exc).split())[:200]}"
        done = max(k, 1)
    finally:
        mujoco.set_mju_user_warning(previous_handler)
        np.seterr(**previous_np_errors)
    if on_chunk is not None and done > sent:
        on_chunk(rows(sent, done), sent)
    wall = time.perf_counter() - t0
    if status == "ok":
        bad = _divergence(d, qpos, u)
        if bad:
            status = f"diverged at t = {t[-1]:.4f} s: {bad}"
    if progress is not None:
        progress(steps)
    ro = rows(0, done)
    ro.status = status
    ro.wall_s = wall
    return ro


_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADCTRL,
)
_WARNING_TEXT = (
    "MuJoCo reported a bad acceleration (mjWARN_BADQACC)",
    "MuJoCo reported a bad velocity (mjWARN_BADQVEL)",
    "MuJoCo reported a bad position (mjWARN_BADQPOS)",
    "the control became non-finite or huge (mjWARN_BADCTRL)",
)


def _quiet_warning(message: str) -> None:
    return None


def _divergence(d: mujoco.MjData, q: np.ndarray, u: np.ndarray) -> str:
    for w, what in zip(_WARNINGS, _WARNING_TEXT, strict=True):
        if d.warning[w].number > 0:
            return what
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(u))):
        return "non-finite state or control"
    return ""
