"""The technique registry: one module per technique, each imported by the list below.

The preset schema (``server.preset``), ``GET /api/techniques`` and the page's controls are all
generated from this table, so a new technique or parameter needs no other code.

The web process imports every technique for its parameter model but never builds a frame, so
a technique module imports numpy (and Pillow) inside the functions that build data, which run
in the render worker, not at its top: the web process holds neither (tests/test_web_imports.py).
"""

from __future__ import annotations

from .base import SceneInfo, Technique
from .registry import REGISTRY, by_kind, get, register

# The registry's one list: importing a technique module registers it, in this order (the
# order of GET /api/techniques and the page's lists): the materials (cel first, the default),
# then the edge techniques in the lecture's order, then the post effects. A new technique is
# its module and a line here (tests/test_technique_registry.py finds a module left out).
# ruff: isort: off
from .materials import cel, gooch, tf2, xtoon, hatching  # noqa: E402, F401
from .edges import surface_angle, backface, edge_expansion, shell  # noqa: E402, F401
from .edges import sobel, explicit_edges  # noqa: E402, F401
from .post import blur, contrast, grayscale, sepia  # noqa: E402, F401
from .post import ripple, stencil  # noqa: E402, F401
from .post import convolution, dof, tone_mapping, bloom  # noqa: E402, F401
from .post import shockwave  # noqa: E402, F401
# ruff: isort: on

__all__ = ["REGISTRY", "SceneInfo", "Technique", "by_kind", "get", "register"]
