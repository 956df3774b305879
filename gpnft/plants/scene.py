"""What a plant kind adds to a recording's 3D scene (``PlantKind.scene``): hooks the recording calls,
each optional. The plants layer sits below the recording, so a hook gets the recording's stream as
``out`` and logs through it:

- ``out.static(path, archetype)``: a static entity (a Rerun archetype);
- ``out.columns(path, times, columns)``: columns of an archetype on the recording's timeline at ``times`` (s).

A kind without a scene of its own draws, as the default does, the desired configuration as a
translucent ghost beside every controller's bodies.
"""

from __future__ import annotations

from typing import Any


class KindScene:
    """The default: the reference ghost and nothing else. Subclass it and override what the kind adds."""

    ghost_reference: bool = True  # the desired configuration as a translucent ghost (/world/reference)

    def begin(self, out: Any) -> None:
        """Before any run: the kind's static entities."""

    def chunk(self, out: Any, root: str, ro: Any, idx: Any) -> None:
        """A chunk of one run's rows (``ro``, a :class:`~gpnft.sim.loop.Rollout` of just those rows) under
        ``root`` (``/world/<controller>``); ``idx``: each scene row's index among the chunk's rows."""

    def finish(self, out: Any, root: str, ro: Any, colour: tuple[int, int, int]) -> None:
        """After one run (``ro`` whole), in the controller's colour."""


DEFAULT_SCENE = KindScene()
