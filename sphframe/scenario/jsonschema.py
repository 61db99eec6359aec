"""JSON Schema of scenario files for the installed components (``sphframe schema``).

It is the JSON Schema of :func:`~.schema.scenario_model` (the model the build validates against),
with every definition at the root (``$defs``, where pydantic's ``$ref`` point), wrapped for files:

* a file without ``extends`` must be a complete scenario (``$defs/Scenario``);
* a file with ``extends`` is merged onto its base (mappings key by key, lists replaced), so it may
  be partial (``$defs/PartialScenario``): no key is required in a top-level mapping or in the
  mappings inside it, and a component block may leave out its ``name`` (its keys are then not
  checked: the name comes from the base); lists (``particles``, ``terms``, ``boundaries``)
  replace the base's, so their entries are complete.

Editors use it through a modeline (yaml-language-server)::

    # yaml-language-server: $schema=scenario.schema.json
"""
from __future__ import annotations

import copy

from ..registry import default_registry
from .schema import scenario_model

DRAFT = "https://json-schema.org/draft/2020-12/schema"
#: top-level keys whose value is a list: a child's list replaces the base's, so it stays complete
_LISTS = ("particles", "terms", "boundaries")


def _by_name(node):
    """Each discriminated union (``oneOf`` + ``discriminator``) as ``name: enum`` plus one
    ``if name == ... then <option>`` per option, so that a validator reports a wrong parameter at
    its own path (``terms[2].nu``) and a wrong name with the valid choices."""
    if isinstance(node, list):
        return [_by_name(x) for x in node]
    if not isinstance(node, dict):
        return node
    node = {k: _by_name(v) for k, v in node.items()}
    disc = node.get("discriminator")
    if isinstance(disc, dict) and disc.get("propertyName") == "name" and "oneOf" in node:
        mapping = disc.get("mapping", {})
        node = {k: v for k, v in node.items() if k not in ("oneOf", "discriminator")}
        node.update({
            "type": "object", "required": ["name"],
            "properties": {"name": {"enum": sorted(mapping), "description": "the component's name"}},
            "allOf": [{"if": {"properties": {"name": {"const": n}}, "required": ["name"]}, "then": {"$ref": ref}}
                      for n, ref in sorted(mapping.items())]})
    return node


def _relaxed(node, defs: dict, out: dict):
    """A copy of the schema ``node`` with no ``required`` keys, ``oneOf`` -> ``anyOf``, and every
    ``$ref`` pointing at a relaxed copy of its definition (``Partial<name>`` in ``out``)."""
    if isinstance(node, list):
        return [_relaxed(x, defs, out) for x in node]
    if not isinstance(node, dict):
        return node
    res = {}
    for key, val in node.items():
        if key == "required" and isinstance(val, list):
            continue
        if key == "if":  # the condition of an option (name == ...) stays as it is
            res[key] = copy.deepcopy(val)
            continue
        if key == "$ref" and isinstance(val, str) and val.startswith("#/$defs/"):
            name = val[len("#/$defs/"):]
            part = "Partial" + name
            if part not in out:
                out[part] = {}  # placeholder against recursion
                out[part] = _relaxed(defs[name], defs, out)
            res[key] = f"#/$defs/{part}"
        elif key in ("properties", "$defs", "patternProperties"):
            res[key] = {k: _relaxed(v, defs, out) for k, v in val.items()}
        else:
            res["anyOf" if key == "oneOf" else key] = _relaxed(val, defs, out)
    return res


def scenario_json_schema(registry=None) -> dict:
    """The JSON Schema of scenario files, complete or partial (``extends``)."""
    reg = registry or default_registry()
    full = _by_name(copy.deepcopy(scenario_model(reg).model_json_schema(ref_template="#/$defs/{model}")))
    defs = full.pop("$defs", {})
    props = full["properties"]
    props["extends"] = {"description": "base scenario file(s) to inherit from (a path relative to this file, or a "
                                       "list of them); this file's keys are merged onto the base",
                        "anyOf": [{"type": "string"}, {"type": "array", "items": {"type": "string"}}]}
    full["title"] = "sphframe scenario"
    defs["Scenario"] = full
    partial_defs: dict = {}
    partial = {k: v for k, v in full.items() if k not in ("required", "properties")}
    partial["properties"] = {k: (copy.deepcopy(v) if k in _LISTS else _relaxed(v, defs, partial_defs))
                             for k, v in props.items()}
    partial["required"] = ["extends"]
    partial["title"] = "sphframe scenario extending a base (extends:)"
    defs["PartialScenario"] = partial
    defs.update(partial_defs)
    return {
        "$schema": DRAFT,
        "title": "sphframe scenario",
        "description": "A sphframe scenario file (schema version 1) for the installed components. A file with "
                       "'extends' may be partial: it is merged onto its base.",
        "type": "object",
        "if": {"required": ["extends"]},
        "then": {"$ref": "#/$defs/PartialScenario"},
        "else": {"$ref": "#/$defs/Scenario"},
        "$defs": defs,
    }
