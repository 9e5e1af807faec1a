"""What every technique declares: its name, kind, parameter model and plan builder."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

from pydantic import BaseModel

from ..render.fusion import PixelEffect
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
    # whose names are exactly ``targets`` (a repeated entry's get a suffix: server/targets.py).
    build: Callable[[Any, SceneInfo], Any]
    # Stage files under shaders/ that this technique's passes use (the editor's tabs).
    shader_files: tuple[str, ...]
    # Intermediate render targets this technique can add (for the pass inspector).
    targets: tuple[str, ...] = ()
    # A target made only in some modes: {target: {param: allowed values}}. Declarative, so the
    # API (validating ?target=, listing a preset's targets for the page's inspector) knows
    # without building passes.
    target_when: dict[str, dict[str, tuple[Any, ...]]] = field(default_factory=dict)
    # Where neither says it (the stencil's targets follow its areas' effects): the targets
    # made with these params, computed from the params alone (no passes are built).
    target_list: Callable[[Any], tuple[str, ...]] | None = None
    # A post effect that reads only its own pixel, as a GLSL function: consecutive ones are
    # fused into one pass (server/render/fusion.py) unless a target between them is asked for.
    pixel_effect: PixelEffect | None = None

    def target_names(self, params: Any) -> tuple[str, ...]:
        if self.target_list is not None:
            return self.target_list(params)

        def made(target: str) -> bool:
            rule = self.target_when.get(target, {})
            return all(getattr(params, key) in allowed for key, allowed in rule.items())

        return tuple(t for t in self.targets if made(t))

    def describe(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "kind": self.kind,
            "title": self.title,
            "description": self.description,
            "shader_files": list(self.shader_files),
            "targets": list(self.targets),
            "target_when": {
                t: {k: list(v) for k, v in r.items()} for t, r in self.target_when.items()
            },
            "params_schema": self.params.model_json_schema(),
            # The schema leaves default_factory fields (gradient stops) without defaults.
            "defaults": self.params().model_dump(mode="json"),
        }
