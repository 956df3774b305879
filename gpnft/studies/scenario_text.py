"""A scenario file as self-contained text, so a study task can rebuild it on any machine.

``extends:`` chains are resolved on the submitting side; the text is the merged mapping as
YAML plus the file's name (for messages and relative model paths) and its lineage (for GP
model compatibility). Tasks take this text, a list of ``field=value`` overrides and a seed,
and nothing else, so their results do not depend on where they ran.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import hashlib
from dataclasses import dataclass
from pathlib import Path

import yaml

from ..config import Scenario, read_raw, set_override
from ..plants.scenario import scenario_from_dict


@functools.lru_cache(maxsize=8)
def _parsed(text: str) -> dict:
    return yaml.safe_load(text)


@dataclass(frozen=True)
class ConfigText:
    text: str  # YAML of {"source", "lineage", "data"}

    @classmethod
    def from_file(cls, path: str | Path) -> ConfigText:
        """A scenario file, or a shipped scenario by name (as ``load_scenario`` takes it)."""
        from ..config.scenarios import resolve

        path = resolve(path)
        data, lineage = read_raw(path)
        return cls(yaml.safe_dump({"source": str(path), "lineage": lineage, "data": data}, sort_keys=False))

    @property
    def source(self) -> str:
        return yaml.safe_load(self.text)["source"]

    def digest(self) -> str:
        return hashlib.sha256(self.text.encode()).hexdigest()[:16]

    def load(self, overrides: list[str] | tuple[str, ...] = ()) -> Scenario:
        """The validated scenario with ``overrides`` applied (as ``load_scenario`` does for a file)."""
        doc = copy.deepcopy(_parsed(self.text))  # parsed once per process (a Monte Carlo sample loads twice)
        data = doc["data"]
        for ov in overrides:
            set_override(data, ov, doc["source"])
        sc = scenario_from_dict(data, doc["source"])
        return dataclasses.replace(sc, lineage=[sc.name, *doc["lineage"][1:]])
