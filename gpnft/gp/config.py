"""The scenario's ``gp`` section: the GP's inputs and kernel, ML-II training, the per-step method
and the online part's settings; its defaults and cross-field rules (registered as the ``gp`` field
of the scenario with :func:`gpnft.config.scenario_section`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cache
from typing import Literal

from ..config.checks import MAX_GP_POINTS, MAX_SEED, positive, within
from ..config.checks import check as _check
from ..config.convert import show
from ..config.sections import assembled_dataclass, scenario_section
from ..errors import ConfigError

Vec = list[float]

GP_FEATURES = ("qdd", "qd", "q", "t", "phase")


@scenario_section("gp")
@dataclass(frozen=True)
class GPConfig:
    """Offline GP: its inputs, kernel and the online variance schedule."""

    features: list[str] = field(default_factory=lambda: ["qdd", "qd", "q"])
    phase_periods: Vec | None = field(default=None, metadata={"per_axis": False, "check": positive})
    ard: bool = False
    # ML-II starts beyond the first (gpnft/gp/multistart.py); 2 chosen on the zoo of published arms (docs/gp-speed.md)
    restarts: int = field(default=2, metadata=_check(within(0, 100, lo_open=False)))
    max_points: int = field(default=1005, metadata=_check(within(2, MAX_GP_POINTS, lo_open=False)))
    noise_floor: float = field(default=1e-6, metadata=_check(within(0.0, 1.0)))  # standardised units
    variance_every: int = field(default=1, metadata=_check(within(1, 1_000_000_000, lo_open=False)))
    holdout: float = 0.2
    # speed and online learning (docs/gp-speed.md)
    # hyperparameters on this many points; 0 = all
    fit_points: int = field(default=300, metadata=_check(within(0, MAX_GP_POINTS, lo_open=False)))
    method: str = "sparse"  # per-step predictor of gp-nfttsm: a name in gpnft/gp/methods.py (exact, sparse, online)
    # M, inducing points per output (sparse, online)
    size: int = field(default=100, metadata=_check(within(1, MAX_GP_POINTS, lo_open=False)))
    online: bool = False  # learn from each step's label d_k during the run
    forgetting: float = 0.999  # per step, in (0, 1]: weights relax towards the prior by this factor
    # random Fourier features of the online residual
    budget: int = field(default=64, metadata=_check(within(1, 4096, lo_open=False)))
    # the online part's prior std and label noise, counted per output in gp.online_units of d: "output" = the
    # offline model's std of d_j (its y_std; a cold start: the labels' running RMS), "physical" = 1 (rad/s^2, m/s^2)
    online_signal_std: float = field(default=1.0, metadata=_check(positive))
    online_noise_std: float = field(default=1.0e-2, metadata=_check(positive))
    online_units: Literal["output", "physical"] = "output"
    online_length_scale: float | None = field(default=None, metadata=_check(positive))  # standardised; None: model's
    cold_length_scale: Vec | None = field(default=None, metadata={"per_axis": False, "check": positive})  # SI units
    seed: int = field(default=0, metadata=_check(within(0, MAX_SEED, lo_open=False)))  # random Fourier features

    def check(self, source: str) -> None:
        """The inputs named, a period for the phase input, the holdout share and the forgetting factor in range."""
        bad = [f for f in self.features if f not in GP_FEATURES]
        if bad or not self.features:
            raise ConfigError(source, "gp.features", f"got {show(self.features)}, allowed: {', '.join(GP_FEATURES)}")
        if "phase" in self.features and not self.phase_periods:
            raise ConfigError(source, "gp.phase_periods", "the 'phase' input needs at least one period (s)")
        if not 0.0 <= self.holdout < 0.9:
            raise ConfigError(source, "gp.holdout", "must be in [0, 0.9)")
        if not 0.0 < self.forgetting <= 1.0:
            raise ConfigError(source, "gp.forgetting", "must be in (0, 1]")
        for name in method_sections():
            check = getattr(getattr(self, name), "check", None)
            if check is not None:
                check(source)

    @classmethod
    def __config_type__(cls) -> type:
        """The ``gp`` section as read now: this class, plus ``gp.<method>`` for each registered GP method
        that declares a section of its own (:attr:`gpnft.gp.methods.GPMethod.section`)."""
        sections = method_sections()
        return _with_method_sections(tuple(sections.items())) if sections else GPConfig


METHOD_SECTIONS: dict[str, type] = {}  # GP method name -> its own section class (written by gp.methods.register)


def method_sections() -> dict[str, type]:
    """GP method name -> its own section class, for the registered methods that declare one."""
    return METHOD_SECTIONS


@cache
def _with_method_sections(sections: tuple[tuple[str, type], ...]) -> type:
    fields = [(name, cls | None, field(default=None)) for name, cls in sections]
    doc = GPConfig.__doc__ + " With the sections of GP methods: " + ", ".join(n for n, _ in sections) + "."
    return assembled_dataclass("GPConfig", GPConfig, fields, doc, bases=(GPConfig,))
