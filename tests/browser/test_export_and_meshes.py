"""Export the frame (PNG, curl through the REST API) and change the mesh by upload or drop."""

from __future__ import annotations

import subprocess
from pathlib import Path

from .pageutil import (
    canvas_pixels,
    differs,
    doc_get,
    frame_seq,
    open_app,
    png_pixels,
    wait_new_frame,
    wait_settled,
)

CUBE_OBJ = (
    "\n".join(
        [
            "v -1 -1 -1",
            "v 1 -1 -1",
            "v 1 1 -1",
            "v -1 1 -1",
            "v -1 -1 1",
            "v 1 -1 1",
            "v 1 1 1",
            "v -1 1 1",
        ]
        + ["f 1 3 2", "f 1 4 3", "f 5 6 7", "f 5 7 8", "f 1 2 6", "f 1 6 5"]
        + ["f 4 7 3", "f 4 8 7", "f 2 3 7", "f 2 7 6", "f 1 5 8", "f 1 8 4"]
    )
    + "\n"
)


def test_png_download_is_the_frame_on_screen(page, server) -> None:
    open_app(page, server)
    with page.expect_download() as info:
        page.locator("#btn-export-png").click()
    download = info.value
    assert download.suggested_filename == "cel-two-tone-teapot-final.png"
    data = Path(download.path()).read_bytes()
    assert not differs(png_pixels(data), canvas_pixels(page), min_fraction=0.0)


def test_copied_curl_command_reproduces_the_frame(page, server, tmp_path) -> None:
    open_app(page, server)
    page.locator("#btn-copy-curl").click()
    page.wait_for_function("() => document.querySelector('.toast')?.textContent.includes('copied')")
    command = page.evaluate("navigator.clipboard.readText()")
    assert command.startswith("curl ") and "/api/render?target=final" in command
    subprocess.run(["bash", "-e", "-c", command], cwd=tmp_path, check=True, timeout=60)
    out = tmp_path / "cel-two-tone-teapot-final.png"
    assert not differs(png_pixels(out.read_bytes()), canvas_pixels(page), min_fraction=0.0005)


def test_uploading_an_obj_switches_the_mesh(page, server, tmp_path) -> None:
    seq = open_app(page, server)
    before = canvas_pixels(page)
    obj = tmp_path / "cube.obj"
    obj.write_text(CUBE_OBJ)
    page.locator("#mesh-file").set_input_files(str(obj))
    page.wait_for_function(
        "() => window.toonlab.doc.preset.scene.mesh.source.startsWith('upload:')"
    )
    wait_new_frame(page, seq)
    wait_settled(page)
    assert differs(before, canvas_pixels(page))
    assert page.locator('[data-path="scene.mesh.source"] select').input_value() == doc_get(
        page, "scene.mesh.source"
    )


def test_dropping_a_mesh_on_the_preview_uses_it(page, server) -> None:
    seq = open_app(page, server, "cel-three-tone-torus")
    before = canvas_pixels(page)
    page.evaluate(
        """(text) => {
          const data = new DataTransfer();
          data.items.add(new File([text], 'dropped.obj', { type: 'text/plain' }));
          const zone = document.querySelector('#preview');
          for (const type of ['dragenter', 'dragover', 'drop']) {
            const init = { dataTransfer: data, bubbles: true, cancelable: true };
            zone.dispatchEvent(new DragEvent(type, init));
          }
        }""",
        CUBE_OBJ,
    )
    page.wait_for_function(
        "() => window.toonlab.doc.preset.scene.mesh.source.startsWith('upload:')"
    )
    wait_new_frame(page, seq)
    wait_settled(page)
    assert differs(before, canvas_pixels(page))
    assert frame_seq(page) > seq


def test_an_image_parameter_takes_an_uploaded_png(page, server, tmp_path) -> None:
    """X-toon's tone map 'image': a generic image-reference control with an upload."""
    from PIL import Image

    seq = open_app(page, server)
    page.locator('[data-path="material"] select').first.select_option("xtoon")
    page.wait_for_function("() => window.toonlab.doc.preset.material.technique === 'xtoon'")
    seq = wait_new_frame(page, seq)
    before = canvas_pixels(page)
    ramp = tmp_path / "ramp.png"
    Image.new("RGB", (8, 4), (40, 200, 90)).save(ramp)
    row = page.locator('[data-path="material.params.image"]').first
    row.locator('input[type="file"]').set_input_files(str(ramp))
    page.wait_for_function(
        "() => (window.toonlab.doc.preset.material.params.image || '').startsWith('upload:')"
    )
    page.locator('[data-path="material.params.tone_map"] select').select_option(label="image")
    wait_new_frame(page, seq)
    wait_settled(page)
    assert doc_get(page, "material.params.tone_map") == "image"
    assert differs(before, canvas_pixels(page))
