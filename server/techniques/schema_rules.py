"""How a technique's parameters depend on each other, declared in its JSON Schema so that the
page can show it without code of its own per technique (web/js/field-rules.js reads it):

- ``x-active-when`` on a field: a list of alternatives, each a map from a sibling field's name to
  the values it may take; the field has an effect only while at least one alternative holds
  (every field it names has one of its values). Otherwise the page shows it disabled with the
  reason, e.g. cel's ``texture_size`` does nothing unless the method is ``texture``.
- ``x-bounds`` on a number field: limits that depend on a sibling, ``{"kind": "maximum",
  "field": "ramp_texels", "times": 0.5, "round": "ceil", "plus": -1, "message": ...}`` meaning
  the value must be at most ``ceil(ramp_texels * 0.5) - 1``. The page limits the slider and shows
  the message at the field; the model's own validator stays the authority.

Use them through pydantic's ``json_schema_extra``: ``Field(..., json_schema_extra=rules(
active_when({"mode": "lake_ramp"}), bound("maximum", "ramp_texels", ...)))``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Any, Literal

BoundKind = Literal["minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"]


def active_when(*alternatives: Mapping[str, object]) -> dict[str, Any]:
    """The field has an effect when any alternative holds; a value that is not a list or tuple
    is the one value allowed."""
    out = []
    for alternative in alternatives:
        out.append(
            {
                name: list(allowed) if isinstance(allowed, list | tuple) else [allowed]
                for name, allowed in alternative.items()
            }
        )
    return {"x-active-when": out}


def bound(
    kind: BoundKind,
    field: str,
    *,
    message: str,
    times: float = 1.0,
    plus: float = 0.0,
    round: Literal["floor", "ceil"] | None = None,  # noqa: A002 - the schema's own word
) -> dict[str, Any]:
    """A limit of ``kind`` at ``round(field * times) + plus``."""
    rule: dict[str, Any] = {"kind": kind, "field": field, "message": message}
    if times != 1.0:
        rule["times"] = times
    if plus != 0.0:
        rule["plus"] = plus
    if round is not None:
        rule["round"] = round
    return {"x-bounds": [rule]}


def rules(*parts: Mapping[str, Any]) -> dict[str, Any]:
    """Several declarations for one field (bounds add up)."""
    out: dict[str, Any] = {}
    for part in parts:
        for key, value in part.items():
            out[key] = [*out.get(key, []), *value] if key == "x-bounds" else value
    return out


def is_active(schema: Mapping[str, Any], values: Mapping[str, Any]) -> bool:
    """Whether a field with this (property) schema has an effect given its siblings' values."""
    alternatives: Iterable[Mapping[str, list[Any]]] | None = schema.get("x-active-when")
    if alternatives is None:
        return True
    return any(
        all(values.get(name) in allowed for name, allowed in alt.items()) for alt in alternatives
    )


def bound_value(rule: Mapping[str, Any], values: Mapping[str, Any]) -> float:
    """The limit an ``x-bounds`` rule sets given the siblings' values."""
    v = float(values[rule["field"]]) * float(rule.get("times", 1.0))
    if rule.get("round") == "ceil":
        v = math.ceil(v)
    elif rule.get("round") == "floor":
        v = math.floor(v)
    return v + float(rule.get("plus", 0.0))
