"""The technique registry is one list (server/techniques/__init__.py): every module of the
package that registers a technique is imported by it, so none is left out silently, and the
registry's order is the listing's: materials, then edges, then post effects."""

from __future__ import annotations

import re
import sys

from server import techniques
from server.config import REPO_ROOT

PACKAGE = REPO_ROOT / "server" / "techniques"
CALL = re.compile(r"^register\(", re.M)  # a module-level registration


def test_every_module_that_registers_a_technique_is_imported_by_the_list():
    registering = [
        path.relative_to(REPO_ROOT).with_suffix("").as_posix().replace("/", ".")
        for path in sorted(PACKAGE.rglob("*.py"))
        if CALL.search(path.read_text())
    ]
    assert len(registering) >= 20
    assert [m for m in registering if m not in sys.modules] == []


def test_the_registry_lists_materials_then_edges_then_post():
    kinds = [t.kind for t in techniques.REGISTRY.values()]
    assert kinds == sorted(kinds, key=["material", "edge", "post"].index)
    assert next(iter(techniques.REGISTRY)) == "cel"
