"""JSON Schema of the scenario format, generated from the typed dataclasses that validate it.

pydantic walks the same type hints that :mod:`gpnft.config` converts, so a section or field added
there appears here with no further work. The generator is adjusted to say what the loader accepts:

- unknown fields are errors (``additionalProperties: false``), as in ``gpnft.config.convert.build``;
- a per-axis vector (``list[float]``) may be written as one number, broadcast to every axis;
- a number may be a YAML 1.1 string such as ``1e-3`` (``yaml.safe_load`` reads it as text);
- a string field (names, formulas of t) may be written as a bare number (``"0"`` or ``0``);
- the loader's ``check`` metadata (> 0, >= 0, ranges) becomes ``exclusiveMinimum`` / ``minimum`` /
  ``maximum``; every number is within +-``config.MAX_ABS_NUMBER``;
- the loader's own fields (``source``, ``raw``, ``lineage``) are not part of the file format.

The loader stays authoritative: cross-field rules (vector lengths against ``axes``, the NFTTSM
parameter conditions, formula syntax) are checked at load, not in the schema.
"""

from __future__ import annotations

import copy
import dataclasses
from typing import Any

from pydantic import TypeAdapter
from pydantic.json_schema import GenerateJsonSchema
from pydantic_core import core_schema

from .. import config
from . import checks
from .convert import INTERNAL_FIELDS

DIALECT = "http://json-schema.org/draft-07/schema#"
# what Python's float() accepts in a YAML 1.1 string, without inf/nan (the loader rejects those)
FLOAT_TEXT = r"^\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*$"
CHECKS = {checks.positive: {"exclusiveMinimum": 0}, checks.nonneg: {"minimum": 0}}


def _numeric_nodes(node: Any):
    """Every sub-schema of type number or integer inside ``node``."""
    if isinstance(node, dict):
        if node.get("type") in ("number", "integer"):
            yield node
        for v in node.values():
            yield from _numeric_nodes(v)
    elif isinstance(node, list):
        for v in node:
            yield from _numeric_nodes(v)


class _ScenarioSchema(GenerateJsonSchema):
    def dataclass_schema(self, schema: core_schema.DataclassSchema) -> dict:
        out = super().dataclass_schema(schema)
        cls = schema["cls"]
        props = out.get("properties", {})
        for name in INTERNAL_FIELDS:
            props.pop(name, None)
        if "required" in out:
            out["required"] = [r for r in out["required"] if r in props]
        for f in dataclasses.fields(cls):
            check = f.metadata.get("check")
            bound = CHECKS.get(check) or getattr(check, "json_schema", None)
            if bound and f.name in props:
                props[f.name] = copy.deepcopy(props[f.name])
                for node in _numeric_nodes(props[f.name]):
                    node.update(bound)
        if cls.__doc__ and not cls.__doc__.startswith(f"{cls.__name__}("):
            out["description"] = " ".join(cls.__doc__.split())
        else:
            out.pop("description", None)
        for name, prop in props.items():
            prop["title"] = name
        out["additionalProperties"] = False
        return out

    def list_schema(self, schema: core_schema.ListSchema) -> dict:
        out = super().list_schema(schema)
        if schema.get("items_schema", {}).get("type") == "float":
            return {"anyOf": [copy.deepcopy(out["items"]), out]}
        return out

    def float_schema(self, schema: core_schema.FloatSchema) -> dict:
        number = {**super().float_schema(schema), "minimum": -config.MAX_ABS_NUMBER, "maximum": config.MAX_ABS_NUMBER}
        return {"anyOf": [number, {"type": "string", "pattern": FLOAT_TEXT}]}

    def str_schema(self, schema: core_schema.StringSchema) -> dict:
        return {"type": ["string", "number"]}


PARTIAL = "{}.partial"
# fields a model-file plant kind's loader fills from the model when absent (its prepare_raw: axes from
# the joint names, q0 from a keyframe or qpos0, qd0 zeros) — the other kinds reject their absence
LOADER_FILLED = {"Scenario": ("axes",), "SimulationConfig": ("q0", "qd0")}


def _partial(node: Any) -> Any:
    """The same schema with nothing required and references to the partial definitions."""
    if isinstance(node, dict):
        out = {k: _partial(v) for k, v in node.items() if k != "required"}
        if isinstance(out.get("$ref"), str):
            out["$ref"] = PARTIAL.format(out["$ref"])
        return out
    if isinstance(node, list):
        return [_partial(v) for v in node]
    return node


def scenario_schema() -> dict:
    """The JSON Schema (draft-07, for the widest editor support) of a scenario YAML file.

    A file with ``extends`` inherits its base's fields, so it is checked against a partial form
    of the same definitions (every field optional, unknown fields still rejected).
    """
    body = TypeAdapter(config.Scenario).json_schema(schema_generator=_ScenarioSchema, ref_template="#/definitions/{model}")
    defs = body.pop("$defs", {})
    if "$ref" not in body:
        defs["Scenario"] = body
    kind = defs.get("PlantConfig", {}).get("properties", {}).get("kind")
    if kind is not None and config.PLANT_SECTIONS:  # the plant kinds as registered (the built-ins loaded when read)
        kind.pop("type", None)
        kind["enum"] = list(config.PLANT_SECTIONS)
        kind["description"] = "; ".join(f"{k}: {d}" for k, (_, _, d) in config.PLANT_SECTIONS.items())
    for cls_name, fields in LOADER_FILLED.items():
        d = defs.get(cls_name, {})
        if "required" in d:
            d["required"] = [r for r in d["required"] if r not in fields]
    defs.update({PARTIAL.format(name): _partial(d) for name, d in list(defs.items())})
    return {
        "$schema": DIALECT,
        "title": "gpnft scenario",
        "description": (
            "A gpnft scenario file (gpnft schema). Vectors take one value per axis or one value for all; "
            "formulas are strings of t. `extends` names a base file beside this one or a shipped scenario."
        ),
        "definitions": defs,
        "if": {"type": "object", "required": ["extends"]},
        "then": {"$ref": "#/definitions/" + PARTIAL.format("Scenario")},
        "else": {"$ref": "#/definitions/Scenario"},
    }
