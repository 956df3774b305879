"""Registries looked up when asked: no layer keeps a copy of one taken at import.

Two helpers every registry of the package uses:

- :class:`Names`, a read-only, tuple-like view of a registry's names as they are *now* (a name
  registered later is in it), for public names that used to be tuples
  (``gpnft.CONTROLLER_NAMES``, ``controllers.registry.ALL_ESTIMATORS``);
- :class:`Catalogue`, a registry that holds the built-in families before it is first read: its
  first lookup imports :data:`BUILTINS` (``gpnft/catalogue.py``), the one module that imports every
  built-in family (laws, estimators and controllers, GP methods, plant kinds). So
  ``config.parse_scenario`` on a plain mapping knows every plant kind without anyone importing
  ``gpnft.plants`` first.

The configuration layer sits below the families, so it cannot import them; it loads
:data:`BUILTINS` by name, once, when a catalogue is first read. That is the one load by name that
runs up the layers, and tests/test_architecture.py checks it stays the only one. Registration
writes without loading (a family registers while the catalogue is being imported).
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Mapping, MutableMapping, Sequence
from typing import Any

BUILTINS = "gpnft.catalogue"  # imports every built-in family (its registrations are at import)


def load_builtins() -> None:
    """Import :data:`BUILTINS`: done once; afterwards a lookup in ``sys.modules`` (under a microsecond).

    Python's import lock makes it right from any thread: another thread waits for the import to
    finish, and inside the import itself (a family registering) it returns at once.
    """
    importlib.import_module(BUILTINS)


class Names(Sequence):
    """The keys of ``table`` as they are now: iterates, indexes, compares and prints as a tuple of them."""

    __slots__ = ("_table",)

    def __init__(self, table: Mapping[str, Any]):
        self._table = table

    def __getitem__(self, i):
        return tuple(self._table)[i]

    def __len__(self) -> int:
        return len(self._table)

    def __iter__(self) -> Iterator[str]:
        return iter(tuple(self._table))

    def __contains__(self, name: object) -> bool:
        return name in self._table

    def __eq__(self, other: object) -> bool:
        if isinstance(other, (tuple, Names)):
            return tuple(self) == tuple(other)
        return NotImplemented

    __hash__ = None  # type: ignore[assignment] - its value changes as names are registered

    def __add__(self, other):
        return tuple(self) + tuple(other)

    def __radd__(self, other):
        return tuple(other) + tuple(self)

    def __repr__(self) -> str:
        return repr(tuple(self))


class Catalogue(MutableMapping):
    """A registry (name -> declaration) whose first read imports the built-in families (:func:`load_builtins`).

    ``register(name, value)`` adds without loading; reading, iterating, ``in``, ``len`` and
    ``del`` see the built-ins and everything registered since. Looking up a name already registered
    does not load (so a family that checks what it names while it is being imported, e.g. a named
    controller naming its law, never starts the catalogue's import half-way through another's).
    """

    def __init__(self, what: str):
        self.what = what
        self._items: dict[str, Any] = {}

    def _load(self) -> dict[str, Any]:
        load_builtins()
        return self._items

    def register(self, name: str, value: Any) -> None:
        self._items[name] = value

    def __getitem__(self, name: str) -> Any:
        if name in self._items:  # registered already: no load (a family registering during the import of another)
            return self._items[name]
        return self._load()[name]

    def __setitem__(self, name: str, value: Any) -> None:
        self._items[name] = value

    def __delitem__(self, name: str) -> None:
        del self._load()[name]

    def __iter__(self) -> Iterator[str]:
        return iter(tuple(self._load()))

    def __len__(self) -> int:
        return len(self._load())

    def __contains__(self, name: object) -> bool:
        return name in self._items or name in self._load()

    def __repr__(self) -> str:
        return f"<{self.what}: {', '.join(self._load())}>"
