"""The technique table and its look-ups. The technique modules register into it; the
package's ``__init__`` imports every module (its one list), so a technique module imports
this module, never the package it is listed in."""

from __future__ import annotations

from .base import Technique, TechniqueKind

REGISTRY: dict[str, Technique] = {}


def register(technique: Technique) -> Technique:
    if technique.name in REGISTRY:
        raise ValueError(f"technique {technique.name!r} registered twice")
    REGISTRY[technique.name] = technique
    return technique


def by_kind(kind: TechniqueKind) -> list[Technique]:
    return [t for t in REGISTRY.values() if t.kind == kind]


def get(name: str) -> Technique:
    try:
        return REGISTRY[name]
    except KeyError:
        raise KeyError(
            f"unknown technique {name!r}; known: {', '.join(sorted(REGISTRY))}"
        ) from None
