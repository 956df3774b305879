"""Every built-in family in one place: importing this module registers them all.

- ``gpnft.controllers``: the control laws with their parameter sections (nfttsm.py, eso_ntsm.py,
  anftsm.py, pid.py), the estimators of d (estimators.py, oracle.py), the named controllers
  (presets.py);
- ``gpnft.gp.config``: the scenario's ``gp`` section; ``gpnft.gp.methods``: the GP methods (``gp.method``),
  registered by ``gpnft.gp.exact``, ``gpnft.gp.sparse`` and ``gpnft.gp.online``, which the registry
  imports when first read (in that order: each imports the one before); the check of ``gp.method``
  joins the scenario loader's checks here (``config.load_checks.SCENARIO_CHECKS``: plants and gp are
  peers, neither imports the other);
- ``gpnft.plants.kinds``: the plant kinds (``plant.kind``) and their config sections.

Each family registers itself in the module that declares it; this module only imports them.
A registry of the configuration layer (``config.PLANT_SECTIONS``) imports this module by name the
first time it is read (gpnft/config/registries.py), so the configuration layer, the JSON Schema,
``gpnft describe`` and the CLI see the same catalogue with no import made for its side effect.
A family shipped later is one more line here.
"""

from __future__ import annotations

from . import controllers  # its __init__ imports the laws, estimators and named pairs in the catalogue's order
from .config.load_checks import register_scenario_check
from .gp import config as gp_config
from .gp import methods as gp_methods
from .plants import kinds as plant_kinds

register_scenario_check("gp.method", gp_methods.check_method)  # gp.method's rule, run by the full load

FAMILIES = {
    "controllers": (controllers,),
    "gp": (gp_config, gp_methods),
    "plant kinds": (plant_kinds,),
}
