"""Algorithm 1: training data for the GP, d = q'' - H0(q)^-1 u with q'' measured by MuJoCo.

``rollout``: record along the scenario under a data-collection controller (the paper's choice
for the arm) and subsample to N points. ``uniform``: draw N states, torques and times uniformly
over the config's ranges and take one MuJoCo evaluation each. No sample is dropped: without a
sensor model the labels are exact simulation quantities; with one (``sensors.enabled``, rollout
only) inputs and labels are the measured signals, as on a real robot, noise included; the labels
are then rebuilt offline without phase lag from the measured positions (``collect.smooth_labels``,
on by default; gpnft/sim/smoothing.py).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import mujoco
import numpy as np

from ..config import MAX_ABS_NUMBER, Scenario
from ..errors import DataError
from ..gp.dataset import Dataset
from ..gp.features import build_features, feature_names
from ..plants.base import Plant
from ..versions import versions
from .hooks import external_forces
from .loop import disturbance_array
from .smoothing import smoothed_labels


def _meta(sc: Scenario, strategy: str, seed: int, samples: int, extra: dict) -> dict:
    return {
        "kind": "gpnft-dataset/1",
        "scenario": sc.name,
        "axes": list(sc.axes),
        "features": list(sc.gp.features),
        "feature_names": feature_names(sc.gp.features, sc.axes, sc.gp.phase_periods),
        "phase_periods": sc.gp.phase_periods,
        "label": "d = qdd - H0(q)^-1 u",
        "strategy": strategy,
        "seed": seed,
        "samples": samples,
        "versions": versions(),
        **extra,
    }


def _subsample(m: int, samples: int, rng: np.random.Generator) -> np.ndarray:
    """One index drawn at random in each of ``samples`` equal time bins (sorted)."""
    if samples >= m:
        return np.arange(m)
    edges = np.linspace(0, m, samples + 1)
    return np.minimum((edges[:-1] + rng.random(samples) * np.diff(edges)).astype(int), m - 1)


def collect_rollout(sc: Scenario, samples: int, seed: int, controller, progress: Callable[[int], None] | None = None) -> Dataset:
    from .loop import simulate

    ro = simulate(sc, controller, progress=progress, record_scene=False)
    if not ro.ok:
        raise DataError(f"data-collection run {ro.status}")
    rng = np.random.default_rng(seed)
    if "measured" in ro.extras:
        c = sc.collect
        smoothing = (c.smooth_window, c.smooth_polyorder) if c.smooth_labels else None
        q, qd, qdd, d = measured_labels(ro, smoothing)
        extra = {"controller": controller.name, "signals": "measured (sensors.enabled)"}
        if smoothing is not None:
            extra["labels"] = f"zero-phase Savitzky-Golay, window {smoothing[0]:g} s, degree {smoothing[1]}"
    else:
        q, qd, qdd, d = ro.q, ro.qd, ro.qdd, ro.d_true
        extra = {"controller": controller.name}
    idx = _subsample(len(d), samples, rng)
    X = build_features(sc.gp.features, qdd[idx], qd[idx], q[idx], ro.t[idx], sc.gp.phase_periods)
    return Dataset(X, d[idx], _meta(sc, "rollout", seed, len(idx), extra))


def measured_labels(ro, smoothing: tuple[float, int] | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """q, q', q'' and the label d = q'' - H0(q)^-1 u as the sensor model measured them, (m - 1, n) each.

    The measured q''_k (the filtered difference of the measured velocity) is only known at step
    k + 1, so the last step has no label. With ``smoothing`` = (window s, degree), the label is
    instead the zero-phase estimate of gpnft/sim/smoothing.py, from the central difference of the
    measured positions: steps 1..m-2, (m - 2, n) each; the inputs stay the measured signals the GP
    will see in the loop.
    """
    m = ro.extras["measured"]
    qdd = m["qdd_last"][1:]
    sl = slice(0, len(qdd))
    q, qd = m["q"][sl], m["qd"][sl]
    if smoothing is None:
        d = qdd - np.linalg.solve(m["H0"][sl], ro.u[sl][..., None])[..., 0]
        return q, qd, qdd, d
    d = smoothed_labels(m["q"], m["H0"], ro.u, ro.dt, *smoothing)
    return q[1:], qd[1:], qdd[1:], d


def collect_uniform(sc: Scenario, samples: int, seed: int, progress: Callable[[int], None] | None = None) -> Dataset:
    c = sc.collect
    missing = [f for f in ("q_range", "qd_range", "u_range") if getattr(c, f) is None]
    if missing:
        raise DataError(f"{sc.source}: strategy 'uniform' needs collect.{missing[0]} in the config")
    if sc.sensors.enabled:
        raise DataError(f"{sc.source}: strategy 'uniform' reads exact MuJoCo accelerations; with sensors.enabled use rollout")
    rng = np.random.default_rng(seed)
    n = sc.n
    plant = Plant(sc, with_payload=False)
    if plant.payload_formula is not None:
        raise DataError(f"{sc.source}: strategy 'uniform' does not support a time-varying payload; use rollout")
    lo_hi = {f: np.asarray(getattr(c, f)) for f in ("q_range", "qd_range", "u_range")}
    Q = rng.uniform(lo_hi["q_range"][0], lo_hi["q_range"][1], (samples, n))
    QD = rng.uniform(lo_hi["qd_range"][0], lo_hi["qd_range"][1], (samples, n))
    U = rng.uniform(lo_hi["u_range"][0], lo_hi["u_range"][1], (samples, n))
    U = np.clip(U, plant.u_low, plant.u_high)
    t_lo, t_hi = c.t_range if c.t_range is not None else (0.0, sc.simulation.duration)
    T = rng.uniform(t_lo, t_hi, samples)
    UD = disturbance_array(sc, T)
    if not np.all(np.abs(UD) <= MAX_ABS_NUMBER):
        i = int(np.argmax(~np.all(np.abs(UD) <= MAX_ABS_NUMBER, axis=1)))
        raise DataError(f"{sc.source}: disturbance is not finite at t = {T[i]:.6g} s; narrow collect.t_range")
    QDD = np.zeros((samples, n))
    D = np.zeros((samples, n))
    H0, b0 = np.zeros((n, n)), np.zeros(n)
    m, d = plant.model, plant.data
    forces = external_forces(plant, T, sc.source)
    for i in range(samples):
        plant.reset(Q[i], QD[i])
        d.ctrl[:] = U[i]
        d.qfrc_applied[:] = UD[i]
        if forces is not None:  # the kind's state-dependent forces at the sample's state (no payload here)
            forces(i)
        mujoco.mj_forward(m, d)
        if any(d.warning[w].number for w in _UNSTABLE):
            raise DataError(
                f"{sc.source}: MuJoCo flagged uniform sample {i} as unstable (q = {Q[i].tolist()}, q' = {QD[i].tolist()}, "
                f"u = {U[i].tolist()}); narrow collect.q_range, qd_range or u_range"
            )
        QDD[i] = d.qacc
        plant.nominal.mass_and_bias(Q[i], QD[i], H0, b0)
        D[i] = d.qacc - np.linalg.solve(H0, U[i])
        if progress is not None and i % 50 == 0:
            progress(i)
    X = build_features(sc.gp.features, QDD, QD, Q, T, sc.gp.phase_periods)
    return Dataset(X, D, _meta(sc, "uniform", seed, samples, {"ranges": {k: v.tolist() for k, v in lo_hi.items()}}))


def train_intermediate(sc: Scenario, ds: Dataset, seed: int, log: Callable[[str], None], warm_start: list[dict] | None = None):
    """The GP of an intermediate round of Algorithm 1 (and a Monte Carlo pilot): the scenario's gp
    settings, no holdout, from ``warm_start``'s hyperparameters or the cold start."""
    from ..gp.exact import train_gp

    g = sc.gp
    return train_gp(ds.X, ds.Y, ds.meta, ard=g.ard, restarts=g.restarts, holdout=0.0, noise_floor=g.noise_floor, seed=seed,
                    log=log, fit_points=g.fit_points, warm_start=warm_start)  # fmt: skip


_UNSTABLE = (mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADQVEL, mujoco.mjtWarning.mjWARN_BADQPOS)


def collect(
    sc: Scenario,
    samples: int,
    strategy: str,
    seed: int,
    model_path: str | Path | None = None,
    rounds: int | None = None,
    log: Callable[[str], None] = print,
    progress_factory: Callable[[int, str], Callable[[int], None]] | None = None,
    warm_start: list[dict] | None = None,
) -> Dataset:
    """Algorithm 1 with the config's (or given) strategy, controller and number of rounds.

    With ``rounds`` = R > 1 (rollout only), round r >= 2 trains a GP on round r-1's data
    and re-collects under GP-NFTTSM with it, so the data lie near the trajectory the
    compensated loop really flies (the paper's Remark 4); the file keeps the last round.
    The first intermediate training starts from ``warm_start`` (``gpnft.gp.exact.warm_start_of`` of
    another model) when given, every other one from the cold start.
    """
    from ..controllers.registry import build
    from ..gp.exact import warm_start_of
    from ..gp.methods import offline_predictor
    from .runner import make_controller

    steps = sc.steps
    bar = (lambda total, label: progress_factory(total, label)) if progress_factory else (lambda total, label: None)
    if strategy == "uniform":
        ds = collect_uniform(sc, samples, seed, progress=bar(samples, "uniform"))
    else:
        name = "gp-nfttsm" if model_path is not None else sc.collect.controller
        ctrl = make_controller(name, sc, model_path)
        ds = collect_rollout(sc, samples, seed, ctrl, progress=bar(steps, f"round 1 ({name})"))
        history = [name]
        warm = warm_start
        for r in range(2, (rounds or sc.collect.rounds) + 1):
            log(f"round {r}: training an intermediate GP on {len(ds.X)} points")
            gp = train_intermediate(sc, ds, seed, log, warm_start=warm_start if r == 2 else None)
            warm = warm_start_of(gp)
            # gp-nfttsm as the registry declares it, on the intermediate GP's offline predictor
            ctrl = build("gp-nfttsm", sc, gp, make_gp=lambda s, model, name: offline_predictor(s, model))
            ds = collect_rollout(sc, samples, seed, ctrl, progress=bar(steps, f"round {r} (gp-nfttsm)"))
            history.append("gp-nfttsm")
        ds.meta["rounds"] = history
        if warm is not None:  # the last intermediate GP's (or, with one round, the given) hyperparameters:
            ds.meta["gp_warm_start"] = warm  # the final training's warm start
    # law (25)'s K_c: the gain that must dominate what the GP leaves (gpnft train's held-out warning)
    ds.meta["switching_gain_floor"] = [float(v) for v in np.broadcast_to(sc.controllers.nfttsm.K_c, (len(sc.axes),))]
    ds.meta["gp_defaults"] = {
        "ard": sc.gp.ard,
        "restarts": sc.gp.restarts,
        "max_points": sc.gp.max_points,
        "holdout": sc.gp.holdout,
        "noise_floor": sc.gp.noise_floor,
        "fit_points": sc.gp.fit_points,
    }
    return ds
