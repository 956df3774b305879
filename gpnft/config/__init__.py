"""The configuration layer: a scenario's typed sections, read and checked without any plant model.

``gpnft.config.sections`` holds the dataclasses, ``convert`` turns YAML values into them,
``rules`` checks what spans fields, ``loading`` reads files (``extends``, ``--set``), ``formula``
parses the formulas of t, ``distributions`` the Monte Carlo draws, ``schema`` exports the JSON
Schema and ``scenarios`` finds the shipped ones. A full load, with the rules that need the model,
is :func:`gpnft.plants.scenario.load_scenario` (``gpnft.load_scenario``).
"""

from __future__ import annotations

from .checks import (
    DT_RANGE,
    LENGTH_RANGE,
    MASS_RANGE,
    MAX_ABS_NUMBER,
    MAX_ACTUATOR_LIMIT,
    MAX_DURATION,
    MAX_GP_POINTS,
    MAX_PASSIVE,
    MAX_SAMPLES,
    MAX_SEED,
    MAX_STATE,
    MAX_STEPS,
    SCALE_RANGE,
    format_number,
)
from .loading import parse_scenario, read_raw, set_override
from .scenarios import models_dir
from .sections import (
    CONTROLLER_SECTIONS,
    PLANT_SECTIONS,
    SCENARIO_SECTIONS,
    ArmParams,
    ChaserParams,
    CollectConfig,
    CombinationConfig,
    ControllersConfig,
    ControllerSection,
    GPSection,
    MetricsConfig,
    MjcfBodyNominal,
    MjcfJointExtra,
    MjcfNominal,
    MjcfPayload,
    MjcfTruth,
    MonteCarloConfig,
    PlantConfig,
    RegisteredSection,
    Scenario,
    SensorsConfig,
    SimulationConfig,
    TaskReference,
    controller_section,
    register_plant_sections,
    scenario_section,
)

__all__ = [
    "DT_RANGE", "LENGTH_RANGE", "MASS_RANGE", "MAX_ABS_NUMBER", "MAX_ACTUATOR_LIMIT", "MAX_DURATION", "MAX_GP_POINTS",
    "MAX_PASSIVE", "MAX_SAMPLES", "MAX_SEED", "MAX_STATE", "MAX_STEPS", "SCALE_RANGE", "format_number",
    "parse_scenario", "read_raw", "set_override", "models_dir", "ArmParams",
    "ChaserParams", "CollectConfig", "ControllersConfig", "GPSection", "RegisteredSection",
    "SCENARIO_SECTIONS", "scenario_section",
    "MetricsConfig",
    "MjcfBodyNominal", "MjcfJointExtra", "MjcfNominal", "MjcfPayload", "MjcfTruth", "MonteCarloConfig",
    "PlantConfig", "Scenario", "SensorsConfig", "SimulationConfig",
    "TaskReference", "PLANT_SECTIONS", "register_plant_sections", "CONTROLLER_SECTIONS", "CombinationConfig",
    "ControllerSection", "controller_section",
]  # fmt: skip
