"""The parameter schemas' own account of which fields matter when (``x-active-when``) and of
limits set by a sibling (``x-bounds``), server/techniques/schema_rules.py: every rule names real
fields and real values, and a field declared inert really is: changing it changes 0 pixels,
while the same change, with the field active, changes the image (so the rule is not a blanket)."""

from __future__ import annotations

import itertools
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from pydantic import ValidationError

from server.preset import Preset
from server.techniques import REGISTRY
from server.techniques.schema_rules import bound_value, is_active

PRESETS = Path(__file__).resolve().parents[1] / "presets"
BASE = "cel-two-tone-teapot"

# Values to try where "another value" is not obvious from the schema alone.
OTHER: dict[str, Any] = {
    "rect": [0.1, 0.1, 0.6, 0.6],
    "circle": [0.3, 0.4, 0.3],
    "up": [1.0, 0.0, 0.0],
    "image": "upload:" + "0" * 64 + ".png",
    "sigma": 6.0,
}
# Fields whose change is invisible on this scene even while active (so the "active changes
# pixels" half of the check cannot show anything), and why.
NOT_SHOWN_WHEN_ACTIVE = {
    ("cel", "method"): "a 256-texel lookup gives the conditional's tones exactly",
    ("cel", "texture_size"): "any size large enough gives the same two tones",
    ("cel", "ramp_filter"): "the one-texel highlight is too small at 96 px to smear visibly",
    ("cel", "texel_centres"): "as ramp_filter: the bleeding is under a pixel here",
    ("xtoon", "image"): "needs an image file to render with tone_map 'image'",
    ("explicit_edges", "material_color"): "the teapot has a single material: no such edges",
}
# Nested models and where a technique holds them: (technique, model) -> params key.
NESTED = {("stencil", "Area"): "areas"}


def rule_sites() -> list[tuple[str, str | None, str]]:
    """(technique, nested model or None, field) for every field that declares x-active-when."""
    out = []
    for name, tech in REGISTRY.items():
        schema = tech.params.model_json_schema()
        models = [(None, schema), *schema.get("$defs", {}).items()]
        for model, s in models:
            for key, prop in s.get("properties", {}).items():
                if "x-active-when" in prop:
                    out.append((name, model, key))
    return out


def model_schema(technique: str, model: str | None) -> dict[str, Any]:
    schema = REGISTRY[technique].params.model_json_schema()
    return schema if model is None else schema["$defs"][model]


def choices(prop: dict[str, Any]) -> list[Any]:
    """The values of an enum or boolean field (the only kinds a rule may depend on)."""
    if prop.get("type") == "boolean":
        return [True, False]
    if "enum" in prop:
        return list(prop["enum"])
    raise AssertionError(f"a rule depends on a field that is neither enum nor boolean: {prop}")


def test_every_rule_names_real_fields_and_values() -> None:
    sites = rule_sites()
    assert ("cel", None, "texture_size") in sites and ("cel", None, "ramp_texels") in sites
    for technique, model, key in sites:
        props = model_schema(technique, model)["properties"]
        alternatives = props[key]["x-active-when"]
        assert isinstance(alternatives, list) and alternatives, (technique, key)
        for alt in alternatives:
            for name, allowed in alt.items():
                assert name in props and name != key, f"{technique}.{key} names {name!r}"
                assert set(allowed) <= set(choices(props[name])), (technique, key, name)
    for name, tech in REGISTRY.items():
        schema = tech.params.model_json_schema()
        for s in [schema, *schema.get("$defs", {}).values()]:
            for key, prop in s.get("properties", {}).items():
                for rule in prop.get("x-bounds", []):
                    assert rule["field"] in s["properties"], f"{name}.{key}: {rule}"
                    assert rule["kind"] in {"minimum", "maximum", "exclusiveMinimum"} | {
                        "exclusiveMaximum"
                    }
                    assert rule["message"]


def test_cel_highlight_texels_bound_is_the_models_check() -> None:
    prop = model_schema("cel", None)["properties"]["highlight_texels"]
    (rule,) = prop["x-bounds"]
    params = REGISTRY["cel"].params
    for ramp in range(3, 40):
        limit = bound_value(rule, {"ramp_texels": ramp})
        params(mode="lake_ramp", ramp_texels=ramp, highlight_texels=int(limit))
        with pytest.raises(ValidationError):
            params(mode="lake_ramp", ramp_texels=ramp, highlight_texels=int(limit) + 1)


def other_value(key: str, prop: dict[str, Any], value: Any, siblings: dict[str, Any]) -> Any:
    """A different valid-looking value for a field: what a person would change it to."""
    if key in OTHER:
        return OTHER[key]
    if prop.get("type") == "boolean":
        return not value
    if "enum" in prop:
        return next(v for v in prop["enum"] if v != value)
    if prop.get("format") == "color":
        return "#2080f0" if value != "#2080f0" else "#f08020"
    if prop.get("type") in ("number", "integer"):
        lo = prop.get("minimum", prop.get("exclusiveMinimum", value - 1))
        hi = prop.get("maximum", prop.get("exclusiveMaximum", value + 1))
        for rule in prop.get("x-bounds", []):
            limit = bound_value(rule, siblings)
            if "aximum" in rule["kind"]:
                hi = min(hi, limit)
            else:
                lo = max(lo, limit)
        new = value + (hi - value) * 0.6 if hi - value > value - lo else value - (value - lo) * 0.6
        return round(new) if prop["type"] == "integer" else new
    if prop.get("type") == "array" and isinstance(value, list) and value:
        first = {**value[0], "color": "#20f080"}
        return [first, *value[1:]]
    if isinstance(value, dict):  # a nested model of colours (tf2's ambient cube)
        return {k: "#ff30c0" for k in value}
    raise AssertionError(f"no other value for {key}: {prop}")


def preset_with(technique: str, params: dict[str, Any]) -> Preset:
    base = json.loads((PRESETS / f"{BASE}.json").read_text())
    base["size"] = [96, 96]
    kind = REGISTRY[technique].kind
    entry = {"technique": technique, "params": params}
    if kind == "material":
        base["material"] = entry
    else:
        base[{"edge": "edges", "post": "post"}[kind]] = [entry]
    return Preset.model_validate(base)


def render(renderer, technique: str, params: dict[str, Any]) -> np.ndarray:  # noqa: ANN001
    return renderer.render(preset_with(technique, params)).pixels


def states(technique: str, model: str | None, key: str) -> tuple[dict, dict | None, list[str]]:
    """The nearest state to the defaults (the fields' own values) where `key` is inert, and one
    where it is active (None if the defaults already are), for the fields its rule reads."""
    props = model_schema(technique, model)["properties"]
    defaults = REGISTRY[technique].params().model_dump(mode="json")
    values = defaults if model is None else defaults[NESTED[(technique, model)]][0]
    names = sorted({n for alt in props[key]["x-active-when"] for n in alt})
    combos = [
        dict(zip(names, c, strict=True))
        for c in itertools.product(*(choices(props[n]) for n in names))
    ]
    combos.sort(key=lambda c: sum(c[n] != values.get(n) for n in names))
    inert = next(c for c in combos if not is_active(props[key], {**values, **c}))
    active = next(c for c in combos if is_active(props[key], {**values, **c}))
    return {**values, **inert}, {**values, **active}, names


def params_for(technique: str, model: str | None, values: dict[str, Any]) -> dict[str, Any]:
    if model is None:
        return values
    return {NESTED[(technique, model)]: [values]}


@pytest.mark.parametrize(("technique", "model", "key"), rule_sites())
def test_a_field_declared_inert_changes_no_pixel(renderer, technique, model, key) -> None:  # noqa: ANN001
    prop = model_schema(technique, model)["properties"][key]
    inert, active, _ = states(technique, model, key)
    checks = [(inert, False)]
    if (technique, key) not in NOT_SHOWN_WHEN_ACTIVE:
        checks.append((active, True))
    for state, should_change in checks:
        changed = {**state, key: other_value(key, prop, state.get(key), state)}
        before = render(renderer, technique, params_for(technique, model, state))
        after = render(renderer, technique, params_for(technique, model, changed))
        differ = int(np.any(before != after, axis=-1).sum())
        if should_change:
            assert differ > 0, f"{technique}.{key} changed nothing even when active: {state}"
        else:
            assert differ == 0, f"{technique}.{key} changed {differ} pixels while inert: {state}"
