"""A Monte Carlo study, planned: the config, draws, controllers and seeds, all checked before any
sample starts, and the columns of its results file. Running it is :mod:`gpnft.studies.montecarlo`,
its summary :mod:`gpnft.studies.montecarlo_report`."""

from __future__ import annotations

import shlex
from dataclasses import dataclass
from pathlib import Path

from ..config import Scenario
from ..config.distributions import Distribution, DrawError, draw_overrides, flatten, resolve_target
from ..errors import ConfigError, GpnftError
from ..sim.metrics import METRIC_COLUMNS
from .scenario_text import ConfigText

RESULTS = "results.csv"


STUDY = "study.json"
PILOT = "pilot_model.npz"  # montecarlo.warm_start: pilot, the GP every sample's first training starts from


METRICS = (*METRIC_COLUMNS, "d_rmse_ratio")


COLUMNS = ("seed", "controller", "axis", "status", "reason", *METRICS, "run_s", "collect_s", "train_s", "sample_s")


def needs_model(controller: str, sc: Scenario | None = None) -> bool:
    """Whether the controller needs a GP trained on the sample's own data (its registry entry says)."""
    from ..controllers.registry import needs_model as _needs

    return _needs(controller, sc)


@dataclass
class Study:
    """A planned study: everything checked before any sample starts."""

    config: Path
    text: ConfigText
    scenario: Scenario
    overrides: list[str]
    controllers: list[str]
    seeds: list[int]
    targets: list[str]
    out: Path

    @property
    def columns(self) -> list[str]:
        return [*COLUMNS, *(f"set:{t}" for t in self.targets)]

    @property
    def per_sample(self) -> int:
        return len(self.controllers) * self.scenario.n

    def identity(self) -> dict:
        """What must match for ``--resume`` to continue a results file."""
        return {
            "config": str(self.config),
            "config_digest": self.text.digest(),
            "overrides": self.overrides,
            "controllers": self.controllers,
            "columns": self.columns,
        }

    def rerun_commands(self, seed: int, draws: list[str], controller: str) -> list[str]:
        """The gpnft command lines that redo one controller's run of one sample."""
        sets = " ".join(f"--set {shlex.quote(o)}" for o in [*self.overrides, *draws])
        cfg = shlex.quote(str(self.config))
        d = f"runs/rerun-{seed}"
        cmds = []
        model = ""
        if needs_model(controller, self.scenario):
            warm = ""
            if self.scenario.montecarlo.warm_start == "pilot":
                warm = f" --warm-start {shlex.quote(str(self.out / PILOT))}"
            cmds.append(f"gpnft collect {cfg} --out {d}/data.npz{warm} {sets}")
            cmds.append(f"gpnft train {d}/data.npz --out {d}/model.npz")
            model = f" -m {d}/model.npz"
        cmds.append(f"gpnft run {cfg} -c {controller}{model} --out {d}/{controller} {sets}")
        return cmds


def plan(config: Path, overrides: list[str], controllers: list[str] | None, samples: int, seed: int, out: Path) -> Study:
    """Validate the study: config, draws (parsed and resolved), controllers, sample count."""
    from ..controllers import registry
    from .compare import default_controllers

    if samples < 1:
        raise GpnftError(f"--samples: must be >= 1, got {samples}")
    if seed < 0:
        raise GpnftError(f"--seed: must be >= 0, got {seed}")
    text = ConfigText.from_file(config)
    sc = text.load(overrides)
    draws = flatten(sc.montecarlo.draw)
    if not draws:
        raise ConfigError(sc.source, "montecarlo.draw", "nothing to draw: add e.g. plant.nominal.m1: truth * uniform(0.7, 1.3)")
    names = controllers or sc.montecarlo.controllers or default_controllers(sc, has_model=True)[0]
    for name in names:
        try:
            missing = registry.missing_section(registry.lookup(name, sc), sc)
        except GpnftError as exc:
            raise GpnftError(f"--controllers: {exc}") from None
        if missing is not None:
            raise GpnftError(f"--controllers: {name} needs controllers.{missing} in {sc.source}")
    if len(set(names)) != len(names):
        raise GpnftError("--controllers: a controller is listed twice")
    targets = []
    for key, dist in draws.items():
        path = resolve_target(sc, key, Distribution.parse(dist)).path
        if path not in targets:
            targets.append(path)
    try:  # one dry draw, so a draw that cannot work fails here and not in every sample
        draw_overrides(sc, draws, seed)
    except DrawError as exc:
        raise GpnftError(f"{sc.source}: montecarlo.draw: {exc}") from None
    return Study(config, text, sc, list(overrides), list(names), list(range(seed, seed + samples)), targets, out)
