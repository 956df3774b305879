"""The closed loop: MuJoCo plant, nominal model, controller, external forces.

``simulate`` builds everything a step needs before its loop: :class:`~gpnft.sim.buffers.Buffers`
(the reference and u_d(t) rows, the record arrays, the controller's outputs bound to the step's
record row), the plant's external-force hook and the sensor hook (:mod:`gpnft.sim.hooks`). One step k
then reads the state, the reference row, evaluates the nominal model H0(q), C0 q' + g0, runs the
controller (estimator + law, timed with ``time.perf_counter_ns``), applies u and the external
forces, calls ``mj_step`` and copies one record row. MuJoCo's instability warnings reach the loop
through its warning callback; non-finite values are checked every ``CHECK_EVERY`` steps.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import mujoco
import numpy as np

from ..config import Scenario
from ..controllers.base import Controller
from ..plants.base import Plant
from .buffers import Buffers, disturbance_array, reference_arrays
from .hooks import external_forces, sensor_hook

__all__ = ["CHECK_EVERY", "CHUNK_S", "Rollout", "simulate", "reference_arrays", "disturbance_array"]

CHECK_EVERY = 50  # steps between checks for non-finite state or control (and progress, live chunks)
CHUNK_S = 0.25  # s of simulated time between on_chunk calls (live streaming)
TIMING_SERIES = "/timing/controller_us"  # recording entity of the per-step controller time (µs)


@dataclass
class Rollout:
    """A closed-loop run, sampled at the start of every control step.

    Arrays are (steps, n) unless noted; ``d_true`` is the true lumped disturbance
    d = q'' - H0(q)^-1 u from MuJoCo's acceleration; ``mu``/``var`` the controller's estimate.
    ``scene_*`` hold body poses at ``scene_hz`` for the 3D view (world frame, MuJoCo order).
    ``controller_ns`` (steps,) int64: ns each step spent in the controller's compute (estimator +
    law), None when the run was not timed.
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
    controller_ns: np.ndarray | None = None

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def pos_error(self) -> np.ndarray:
        return self.q - self.qr

    @property
    def vel_error(self) -> np.ndarray:
        return self.qd - self.qrd


def simulate(
    scenario: Scenario,
    controller: Controller,
    plant: Plant | None = None,
    duration: float | None = None,
    progress: Callable[[int], None] | None = None,
    record_scene: bool = True,
    on_chunk: Callable[[Rollout, int], bool | None] | None = None,
    chunk_s: float = CHUNK_S,
    time_controller: bool = True,
) -> Rollout:
    """Run the closed loop for ``duration`` (s, default the scenario's) and return a Rollout.

    A run that diverges stops early with ``status`` saying why; the arrays hold what was
    computed until then. ``on_chunk(part, k0)``, if given, receives the rows [k0, k0 + len(part.t))
    as a Rollout about every ``chunk_s`` of simulated time (at the periodic checks, outside the
    per-step work) and the remaining rows after the loop, e.g. to stream them to a viewer; a callback
    that returns False gets the same rows again, with more, at the next call. ``time_controller=False``
    leaves ``controller_ns`` out (to measure what the timing itself costs).
    """
    plant = plant or Plant(scenario)
    sim = scenario.simulation
    steps = scenario.steps_in(duration)
    B = Buffers(scenario, plant, steps, record_scene, time_controller)
    m, d = plant.model, plant.data
    plant.reset(sim.q0, sim.qd0)
    controller.reset(plant.n, sim.dt, plant.u_low, plant.u_high)
    u, row = B.bind(controller)  # u, s, mu, var: views of the step's record row
    nominal = plant.nominal.mass_and_bias
    x, xs, sense = sensor_hook(scenario, plant, nominal)  # xs: true state (x itself without sensors)
    forces = external_forces(plant, B.t, scenario.source)  # beyond u_d(t); None for most plants
    qpos, qvel, qacc, ctrl, qfrc = d.qpos, d.qvel, d.qacc, d.ctrl, d.qfrc_applied
    compute, step, clock = controller.compute, mujoco.mj_step, time.perf_counter_ns
    t, REF, UD, RX, RC, RM, NS, stride = B.t, B.ref, B.ud, B.x, B.c, B.m, B.controller_ns, B.scene_stride
    warned = [_bad_warning(d) != ""]  # set by MuJoCo's warning callback (first warning of each kind)
    every, chunk_steps, sent, status, done = max(1, steps // 100), max(1, int(round(chunk_s / sim.dt))), 0, "ok", steps
    t0 = time.perf_counter()
    previous_handler, previous_np = mujoco.get_mju_user_warning(), np.seterr(all="ignore")  # divergence: in status
    mujoco.set_mju_user_warning(lambda message: warned.__setitem__(0, True))
    try:
        for k in range(steps):
            x.t = xs.t = t[k]
            xs.q[:] = qpos
            xs.qd[:] = qvel
            if sense is not None:
                sense()  # nominal model at the true state; the measured q, q', q''_{k-1} into x
            x.ref[:] = REF[k]
            nominal(x.q, x.qd, x.H0, x.bias0)
            if NS is not None:
                c0 = clock()
                compute(x, u)
                NS[k] = clock() - c0
            else:
                compute(x, u)
            ctrl[:] = u
            qfrc[:] = UD[k]
            if forces is not None:
                forces(k)
            step(m, d)
            if record_scene and k % stride == 0:  # mj_step's kinematics are of the state before it: q[k]
                B.scene_row(k // stride, d)
            xs.qdd_last[:] = qacc
            RX[k] = xs.sample  # true q, q', q'', H0
            RC[k] = row  # u, s, mu, var
            if RM is not None:
                RM[k] = x.sample  # measured q, q', q''_{k-1}, H0
            if warned[0]:
                if bad := _bad_warning(d):
                    status, done = f"diverged at t = {t[k]:.4f} s: {bad}", max(k, 1)
                    break
                warned[0] = False  # a warning the loop does not stop for
            if k % CHECK_EVERY == 0:
                if progress is not None and k % every == 0:
                    progress(k)
                if not (np.isfinite(xs.q).all() and np.isfinite(u).all()):
                    status, done = f"diverged at t = {t[k]:.4f} s: non-finite state or control", k + 1
                    break
                if on_chunk is not None and k + 1 - sent >= chunk_steps:
                    if on_chunk(rollout(B, controller, sent, k + 1), sent) is not False:  # False: offer again
                        sent = k + 1
    except np.linalg.LinAlgError:  # a controller solving with a nominal H0(q) gone singular
        status, done = f"diverged at t = {t[k]:.4f} s: the nominal mass matrix became singular", max(k, 1)
    except ValueError as exc:  # MuJoCo raises its engine errors (mju_error) as ValueError
        if "engine error" not in str(exc):
            raise
        status = f"diverged at t = {t[k]:.4f} s: MuJoCo engine error: {' '.join(str(exc).split())[:200]}"
        done = max(k, 1)
    finally:
        mujoco.set_mju_user_warning(previous_handler)
        np.seterr(**previous_np)
    if on_chunk is not None and done > sent:
        on_chunk(rollout(B, controller, sent, done), sent)
    wall = time.perf_counter() - t0
    if status == "ok" and (bad := _bad_warning(d) or _non_finite(qpos, u)):
        status = f"diverged at t = {t[-1]:.4f} s: {bad}"
    if progress is not None:
        progress(steps)
    ro = rollout(B, controller, 0, done)
    ro.status, ro.wall_s = status, wall
    return ro


def rollout(B: Buffers, controller: Controller, a: int, b: int) -> Rollout:
    """Rows [a, b) of a run's buffers as a Rollout (its arrays are copies; status and wall time are the caller's)."""
    n, sc, sl, stride = B.n, B.scenario, slice(a, b), B.scene_stride
    j0, j1 = ((a + stride - 1) // stride, (b + stride - 1) // stride) if B.record_scene else (0, 0)
    X, C = B.x[sl], B.c[sl]
    q, qd, qdd, H0 = _cut(X, n)
    u, s, mu, var = (np.ascontiguousarray(C[:, i * n : (i + 1) * n]) for i in range(4))
    extras: dict = {}
    series = {}
    ns = None
    if B.controller_ns is not None:
        ns = B.controller_ns[sl].copy()
        series[TIMING_SERIES] = (["controller_us"], (ns / 1e3)[:, None])
    if B.m is not None:
        qm, qdm, qddm, H0m = _cut(B.m[sl], n)
        extras["measured"] = {"q": qm, "qd": qdm, "qdd_last": qddm, "H0": H0m}
        labels = [f"{v}[{a}]" for v in ("q", "qd", "qdd_last") for a in sc.axes]
        series["/sensors/measured"] = (labels, np.concatenate([qm, qdm, qddm], axis=1))
    if series:
        extras["series"] = series
    return Rollout(
        scenario=sc,
        controller=controller.name,
        controller_params=controller.params(),
        axes=list(sc.axes),
        dt=B.dt,
        t=B.t[sl],
        q=q,
        qd=qd,
        qdd=qdd,
        qr=B.qr[sl],
        qrd=B.qrd[sl],
        qrdd=B.qrdd[sl],
        u=u,
        ud=B.ud[sl],
        s=s,
        mu=mu,
        var=var,
        d_true=qdd - np.linalg.solve(H0, u[..., None])[..., 0],
        scene_t=B.t[j0 * stride : j1 * stride : stride],
        scene_xpos=B.xpos[j0:j1],
        scene_xquat=B.xquat[j0:j1],
        steps=b - a,
        extras=extras,
        controller_ns=ns,
    )


def _cut(block: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """q, q', q'' (rows, n) and H0 (rows, n, n) of a block of StepInput.sample rows, contiguous."""
    q, qd, qdd = (np.ascontiguousarray(block[:, i * n : (i + 1) * n]) for i in range(3))
    return q, qd, qdd, np.ascontiguousarray(block[:, 3 * n :]).reshape(-1, n, n)


_WARNINGS = (
    (mujoco.mjtWarning.mjWARN_BADQACC, "MuJoCo reported a bad acceleration (mjWARN_BADQACC)"),
    (mujoco.mjtWarning.mjWARN_BADQVEL, "MuJoCo reported a bad velocity (mjWARN_BADQVEL)"),
    (mujoco.mjtWarning.mjWARN_BADQPOS, "MuJoCo reported a bad position (mjWARN_BADQPOS)"),
    (mujoco.mjtWarning.mjWARN_BADCTRL, "the control became non-finite or huge (mjWARN_BADCTRL)"),
)


def _bad_warning(d: mujoco.MjData) -> str:
    """What the first instability warning MuJoCo counted says ('' if none)."""
    for w, what in _WARNINGS:
        if d.warning[w].number > 0:
            return what
    return ""


def _non_finite(q: np.ndarray, u: np.ndarray) -> str:
    return "" if np.all(np.isfinite(q)) and np.all(np.isfinite(u)) else "non-finite state or control"
