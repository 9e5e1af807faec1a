"""What every technique declares: its name, kind, parameter model and plan builder."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

from pydantic import BaseModel

from ..render.plan import SceneInfo

TechniqueKind = Literal["material", "edge", "post"]
__all__ = ["SceneInfo", "Technique", "TechniqueKind"]


@dataclass(frozen=True)
class Technique:
    name: str
    kind: TechniqueKind
    title: str
    description: str
    params: type[BaseModel]
    # material: (params, scene) -> MaterialPlan; edge and post: (params, scene) -> [Pass, ...]
    # whose names are exactly ``targets`` (server/pipeline.py renames repeated entries).
    build: Callable[[Any, SceneInfo], Any]
    # Stage files under shaders/ that this technique's passes use (the editor's tabs).
    shader_files: tuple[str, ...]
    # Intermediate render targets this technique adds (for the pass inspector).
    targets: tuple[str, ...] = ()

    def describe(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "kind": self.kind,
            "title": self.title,
            "description": self.description,
            "shader_files": list(self.shader_files),
            "targets": list(self.targets),
            "params_schema": self.params.model_json_schema(),
            # The schema leaves default_factory fields (gradient stops) without defaults.
            "defaults": self.params().model_dump(mode="json"),
        }
