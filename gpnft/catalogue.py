"""Every built-in family in one place: importing this module registers them all.

- ``gpnft.controllers.registry``: the control laws, the estimators of d, the named controllers;
- ``gpnft.gp.methods``: the GP methods (``gp.method``), registered by ``gpnft.gp.exact``, ``gpnft.gp.sparse`` and
  ``gpnft.gp.online`` (in that order: each imports the one before);
- ``gpnft.plants.kinds``: the plant kinds (``plant.kind``) and their config sections.

Each family registers itself in the module that declares it; this module only imports them.
A registry of the configuration layer (``config.PLANT_SECTIONS``) imports this module by name the
first time it is read (gpnft/config/registries.py), so the configuration layer, the JSON Schema,
``gpnft describe`` and the CLI see the same catalogue with no import made for its side effect.
A family shipped later is one more line here.
"""

from __future__ import annotations

from .controllers import registry as controllers
from .gp import methods as gp_methods
from .gp import online as _gp_online  # noqa: F401 - registers exact, sparse and online (it imports the other two)
from .plants import kinds as plant_kinds

FAMILIES = {"controllers": controllers, "gp methods": gp_methods, "plant kinds": plant_kinds}
