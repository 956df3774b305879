"""The Python API: what the ``gpnft`` commands do, as functions for scripts and notebooks.

Every entry point is re-exported from the package, so ``import gpnft`` is enough::

    import gpnft

    sc = gpnft.load_scenario("arm", {"simulation.duration": 2.0})
    res = gpnft.run(sc, "nfttsm")                  # simulate + metrics
    print(res.metrics["axes"]["j1"]["IAE"])
    gpnft.write_recording("arm.rrd", [res.rollout], gpnft.build_plant(sc))

    data = gpnft.collect(sc, samples=200)         # Algorithm 1
    model = gpnft.train(data, holdout=0.2)        # one GP per axis
    res_gp = gpnft.run(sc, "gp-nfttsm", model=model)

Bad input raises :class:`~gpnft.errors.ConfigError` (scenario fields) or
:class:`~gpnft.errors.DataError` (dataset and model files), both :class:`~gpnft.errors.GpnftError`
with a one-line message naming the file, the field and what is allowed. Units are SI throughout
(s, rad or m, N m or N); arrays are ``(steps, n)`` for n axes unless a docstring says otherwise.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from .errors import DataError, GpnftError

if TYPE_CHECKING:
    import mujoco

    from .config import Scenario
    from .controllers.base import Controller
    from .gp.dataset import Dataset
    from .gp.exact import GPModel
    from .gp.methods import GPModelProtocol
    from .plants.base import Plant
    from .sim.loop import Rollout
    from .sim.runner import RunResult

Progress = Callable[[int], None]  # called with the number of steps done so far
ProgressFactory = Callable[[int, str], Progress]  # (total steps, label) -> progress callback
Overrides = Mapping[str, Any] | Sequence[str]


def _override_strings(overrides: Overrides) -> list[str]:
    if isinstance(overrides, Mapping):
        return [
            f"{k}={yaml.safe_dump(v, default_flow_style=True).strip().removesuffix('...').strip()}" for k, v in overrides.items()
        ]
    if isinstance(overrides, str):
        return [overrides]
    return list(overrides)


def load_scenario(path: str | Path, overrides: Overrides = ()) -> Scenario:
    """Read and validate a scenario YAML file.

    ``overrides`` set fields after reading, either as a mapping of dotted field paths to values
    (``{"simulation.duration": 2.0, "controllers.nfttsm.K_c": [5, 5]}``) or as the CLI's
    ``"field.path=value"`` strings (values read as YAML). The result is frozen and fully
    validated (types, physical ranges, the paper's exponent conditions, formulas finite over
    the horizon); raises :class:`~gpnft.errors.ConfigError` otherwise.
    """
    from .plants.scenario import load_scenario as _load

    return _load(path, _override_strings(overrides))


def scenario_from_dict(data: Mapping[str, Any], source: str = "<memory>") -> Scenario:
    """Validate a scenario given as a mapping (the YAML file's content), e.g. one built in code."""
    from .plants.scenario import scenario_from_dict as _from_dict

    return _from_dict(dict(data), source)


def build_plant(scenario: Scenario) -> Plant:
    """The MuJoCo plant of a scenario (true model, with the controller's nominal model beside it).

    ``plant.model`` / ``plant.data`` are the true ``MjModel`` / ``MjData``; ``plant.n`` the
    number of actuated axes; ``plant.u_low`` / ``plant.u_high`` the actuator limits (n,).
    """
    from .plants.base import Plant

    return Plant(scenario)


def make_controller(name: str, scenario: Scenario, model: str | Path | GPModel | None = None) -> Controller:
    """A controller by name (``gpnft.CONTROLLER_NAMES``) with the scenario's parameters.

    ``gp-nfttsm`` needs ``model``: a model file from :func:`save_model` / ``gpnft train``, or a
    :class:`~gpnft.gp.exact.GPModel` in memory; it must have been trained for this scenario (or
    one it extends) with the same GP inputs.
    """
    from .sim.runner import make_controller as _make

    return _make(name, scenario, model)


def simulate(
    scenario: Scenario,
    controller: Controller | str,
    plant: Plant | None = None,
    duration: float | None = None,
    progress: Progress | None = None,
    model: str | Path | GPModel | None = None,
) -> Rollout:
    """Run the closed loop and return the :class:`~gpnft.sim.loop.Rollout` (arrays per step).

    ``controller`` is a controller object or a name (then ``model`` is used for gp-nfttsm).
    ``duration`` (s) defaults to ``simulation.duration``. A run that diverges stops early and
    says why in ``rollout.status`` (``rollout.ok`` is False); it does not raise.
    """
    from .sim.loop import simulate as _simulate

    ctrl = make_controller(controller, scenario, model) if isinstance(controller, str) else controller
    return _simulate(scenario, ctrl, plant=plant, duration=duration, progress=progress)


def compute_metrics(rollout: Rollout) -> dict:
    """IAE, ITAE, convergence times Tp/Tv (s), steady-state errors, effort, chattering per axis,
    and the estimate quality of d when the controller has one; the ``metrics.json`` content."""
    from .sim.metrics import compute_metrics as _metrics

    return _metrics(rollout)


def run(
    scenario: Scenario,
    controller: Controller | str = "nfttsm",
    model: str | Path | GPModel | None = None,
    plant: Plant | None = None,
    progress: Progress | None = None,
    on_chunk: Callable[[Rollout, int], bool | None] | None = None,
) -> RunResult:
    """Simulate one controller and compute its metrics: ``result.rollout``, ``result.metrics``.

    ``on_chunk(rows, k0)`` receives the rows simulated since the last call, every fraction of a
    second of simulated time (live streaming, see :class:`gpnft.recording.LiveRecording`).
    """
    from .sim.runner import run_controller

    ctrl = make_controller(controller, scenario, model) if isinstance(controller, str) else controller
    return run_controller(scenario, ctrl, plant=plant, progress=progress, on_chunk=on_chunk)


def compare(
    scenario: Scenario,
    controllers: Sequence[str] | None = None,
    out: str | Path | None = None,
    model: str | Path | GPModel | None = None,
    record: bool = True,
    progress_factory: ProgressFactory | None = None,
) -> list[RunResult]:
    """Run several controllers on one scenario (default: all that apply).

    With ``out``, writes what ``gpnft compare`` writes there: ``<controller>/metrics.json``,
    ``table.md``, ``table.csv`` and (``record``) ``compare.rrd``. Without it, nothing is written.
    """
    from .studies.compare import compare as _compare
    from .studies.compare import default_controllers

    names = list(controllers) if controllers else default_controllers(scenario, model is not None)[0]
    if out is not None:
        return _compare(scenario, names, Path(out), model, record, progress_factory)
    if not names:
        raise GpnftError("no controller to compare")
    built = [make_controller(name, scenario, model) for name in names]
    p = build_plant(scenario)
    results = []
    for ctrl in built:
        bar = progress_factory(scenario.steps, f"{scenario.name}/{ctrl.name}") if progress_factory else None
        results.append(run(scenario, ctrl, plant=p, progress=bar))
    return results


def collect(
    scenario: Scenario,
    samples: int | None = None,
    strategy: str | None = None,
    seed: int | None = None,
    model: str | Path | None = None,
    rounds: int | None = None,
    log: Callable[[str], None] | None = None,
    progress_factory: ProgressFactory | None = None,
    warm_start: str | Path | None = None,
) -> Dataset:
    """Algorithm 1: GP training data d = q'' - H0(q)^-1 u from MuJoCo.

    Defaults come from the scenario's ``collect`` section (samples, strategy ``rollout`` or
    ``uniform``, seed, rounds). ``dataset.X`` is (N, F) GP inputs, ``dataset.Y`` (N, n) labels,
    ``dataset.meta`` the layout and provenance. ``log`` receives progress text (default: silent).
    ``warm_start``: a model of ``train`` whose hyperparameters the first intermediate training starts
    from (and, with one round, ``train``: the dataset carries them), as a Monte Carlo study's pilot.
    """
    from .config import MAX_SAMPLES, MAX_SEED
    from .sim.collect import collect as _collect

    c = scenario.collect
    samples = c.samples if samples is None else samples
    strategy = strategy or c.strategy
    seed = c.seed if seed is None else seed
    if strategy not in ("rollout", "uniform"):
        raise GpnftError(f"strategy: got {strategy!r}, allowed: rollout, uniform")
    if isinstance(samples, bool) or not isinstance(samples, int) or not 2 <= samples <= MAX_SAMPLES:
        raise GpnftError(f"samples: must be an integer in [2, {MAX_SAMPLES}], got {samples!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_SEED:
        raise GpnftError(f"seed: must be an integer in [0, {MAX_SEED}], got {seed!r}")
    if rounds is not None and (isinstance(rounds, bool) or not isinstance(rounds, int) or not 1 <= rounds <= 20):
        raise GpnftError(f"rounds: must be an integer in [1, 20], got {rounds!r}")
    warm = None
    if warm_start is not None:
        from .gp.exact import warm_start_of, warm_start_source

        warm = warm_start_of(warm_start_source(warm_start, scenario))
    return _collect(
        scenario,
        samples,
        strategy,
        seed,
        model_path=model,
        rounds=rounds,
        log=log or (lambda _text: None),
        progress_factory=progress_factory,
        warm_start=warm,
    )


def train_options(
    dataset: Dataset,
    ard: bool | None = None,
    restarts: int | None = None,
    max_points: int | None = None,
    holdout: float | None = None,
    fit_points: int | None = None,
    seed: int = 0,
) -> dict:
    """The training options :func:`train` will use: each given value, else the scenario's ``gp``
    section stored in the dataset; validated (one-line :class:`GpnftError` naming the option)."""
    from .gp.exact import train_options as _options

    return _options(dataset, ard, restarts, max_points, holdout, fit_points, seed)


def train(
    dataset: Dataset,
    ard: bool | None = None,
    restarts: int | None = None,
    max_points: int | None = None,
    holdout: float | None = None,
    seed: int = 0,
    log: Callable[[str], None] | None = None,
    fit_points: int | None = None,
) -> GPModel:
    """Fit one GP per axis (ConstantKernel x RBF + WhiteKernel) by maximum marginal likelihood.

    Options default to the scenario's ``gp`` section stored in the dataset (see
    :func:`train_options`): ``ard`` (one length-scale per input), optimizer ``restarts``,
    ``max_points`` (seeded subsample), ``holdout`` (fraction scored, not fitted; the model keeps
    all points), ``fit_points`` (hyperparameters optimised on this many points, then the GP
    conditioned on all; 0 = all). ``log`` receives one line per axis with the hyperparameters
    and held-out error.
    """
    import numpy as np

    from .gp.exact import train_gp

    opts = train_options(dataset, ard, restarts, max_points, holdout, fit_points, seed)
    try:
        # jobs=None: the outputs' hyperparameters in parallel processes, one per core (same result)
        return train_gp(dataset.X, dataset.Y, dataset.meta, seed=seed, log=log or (lambda _text: None), jobs=None, **opts)
    except np.linalg.LinAlgError as exc:
        raise DataError(f"training failed: the kernel matrix is not positive definite ({exc}); check the dataset") from None


def load_dataset(path: str | Path) -> Dataset:
    """Read a dataset written by :func:`save_dataset` / ``gpnft collect`` (no pickle; validated)."""
    from .gp.dataset import load_dataset as _load

    return _load(path)


def save_dataset(dataset: Dataset, path: str | Path) -> Path:
    """Write a dataset as ``.npz`` (atomically: a failure leaves no file)."""
    from .gp.dataset import save_dataset as _save

    return _save(dataset, path)


def load_model(path: str | Path) -> GPModelProtocol:
    """Read a GP model file of any method — exact (``gpnft train``), sparse, online, or one registered
    later (gpnft/gp/methods.py) — by its ``format`` (no pickle; validated, factors recomputed).
    ``model.predict(X)`` gives mean and variance (m, n)."""
    from .gp.models import load_model as _load

    return _load(path)


def save_model(model: GPModelProtocol, path: str | Path) -> Path:
    """Write a GP model (exact, sparse, online, ...) as ``.npz`` in its method's format (atomically)."""
    from .gp.models import save_model as _save

    return _save(model, path)


def write_metrics(path: str | Path, metrics: dict) -> Path:
    """Write metrics as JSON (atomically; non-finite numbers of a diverged run become null)."""
    from .files import write_json

    return write_json(path, metrics)


def write_recording(
    path: str | Path,
    rollouts: Sequence[Rollout],
    plant: Plant | mujoco.MjModel,
    metrics_markdown: str | None = None,
    gp_info: dict | None = None,
) -> Path:
    """Write one Rerun ``.rrd`` with every rollout (same scenario) on shared plots, a 3D scene
    and the blueprint of the paper's figures. ``plant`` is the :class:`~gpnft.plants.base.Plant` (or its
    ``MjModel``) the rollouts ran on; the metrics table defaults to one built from the rollouts."""
    from .recording import write_recording as _write
    from .sim.metrics import compute_metrics as _metrics
    from .sim.metrics import markdown_table

    if not rollouts:
        raise GpnftError("write_recording: no rollout to record")
    model = getattr(plant, "model", plant)
    if metrics_markdown is None:
        metrics_markdown = markdown_table([_metrics(ro) for ro in rollouts])
    if gp_info is None:
        gp_info = next((ro.extras["gp"] for ro in rollouts if "gp" in ro.extras), None)
    return _write(path, list(rollouts), model, metrics_markdown, gp_info)


def one_blas_thread() -> None:
    """Run BLAS on one thread for the rest of the process, as the ``gpnft`` command does.

    Call it before building controllers when timing a loop: a control loop's products are small, and
    a BLAS pool woken by earlier work spins on the other cores long after (docs/loop.md).
    """
    from .sim.blas import one_blas_thread as limit

    limit()
