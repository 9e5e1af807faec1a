"""The page after a glTF upload: what was read of the file, shown to the person who
dropped it in, and the up axis as a field of the schema-driven form."""

from __future__ import annotations

from pathlib import Path

from .pageutil import doc_get, field, open_app, wait_new_frame, wait_settled

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures" / "gltf"


def test_a_draco_upload_says_what_was_read_and_up_turns_it(page, server) -> None:
    seq = open_app(page, server)
    page.locator("#mesh-file").set_input_files(str(FIXTURES / "torus-draco.glb"))
    toast = page.locator(".toast.ok", has_text="torus-draco.glb")
    toast.wait_for()
    text = toast.inner_text()
    assert "1,024 triangles" in text and "2 materials" in text
    assert "decoded KHR_draco_mesh_compression" in text
    assert "size 2.8 × 0.8 × 2.8 as the file places it" in text
    assert doc_get(page, "scene.mesh.source").startswith("upload:")
    seq = wait_new_frame(page, seq)
    wait_settled(page)
    up = field(page, "scene.mesh.up").locator("select")
    assert up.input_value() == '"y"'  # option values are the enum values' JSON
    up.select_option(label="z")
    page.wait_for_function("() => window.toonlab.doc.preset.scene.mesh.up === 'z'")
    wait_new_frame(page, seq)
