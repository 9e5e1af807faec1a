"""The EXR button: shown where the view shows a float target, it downloads the
target's stored values as the API writes them (POST /api/render?format=exr); hidden on an
8-bit one."""

from __future__ import annotations

from pathlib import Path

from .pageutil import open_app, wait_new_frame, wait_settled
from .test_vector_export import post_render


def test_the_exr_button_follows_the_targets_precision(page, server) -> None:
    seq = open_app(page, server, "post-hdr-reinhard-teapot")
    wait_settled(page)
    exr = page.locator("#btn-export-exr")
    # rgba16f from the scene pass through the tone mapper: the final target is a float one.
    assert page.evaluate("window.toonlab.preview.lastMeta.precision") == "float16"
    assert exr.is_visible()
    preset = page.evaluate("() => window.toonlab.doc.preset")
    with page.expect_download() as info:
        exr.click()
    download = info.value
    assert download.suggested_filename == "post-hdr-reinhard-teapot-final.exr"
    data = Path(download.path()).read_bytes()
    assert data == post_render(server, preset, "format=exr&target=final&time=0")

    page.locator("#target-select").select_option("depth")  # the depth view: an 8-bit picture
    wait_new_frame(page, seq)
    wait_settled(page)
    assert page.evaluate("window.toonlab.preview.lastMeta.precision") == "8-bit"
    assert not exr.is_visible()
    assert page.console_errors == []
