"""Presets from the page: save (Ctrl+S) writes the file, reload shows it; save as, duplicate,
delete with confirmation, and no unsaved edit is lost without a question."""

from __future__ import annotations

import json

from .pageutil import WAIT_MS, doc_get, field, open_app, wait_new_frame, wait_settled

VICTIM = "cel-lake-ramp-teapot"  # only these tests change it


def test_ctrl_s_saves_the_file_and_a_reload_shows_the_saved_values(page, server) -> None:
    seq = open_app(page, server, VICTIM)
    # ramp_texels: a Lake ramp's own parameter (threshold has no effect there and is disabled).
    box = field(page, "material.params.ramp_texels").locator('input[type="number"]')
    box.fill("20")
    page.locator("#doc-dirty").wait_for(state="visible")
    # Orbit a little too: the camera is part of the preset.
    frame = page.locator("#frame").bounding_box()
    page.mouse.move(frame["x"] + 100, frame["y"] + 100)
    page.mouse.down()
    page.mouse.move(frame["x"] + 160, frame["y"] + 90, steps=4)
    page.mouse.up()
    wait_new_frame(page, seq)
    wait_settled(page)
    eye = doc_get(page, "scene.camera.eye")
    page.locator("#preview").focus()
    page.keyboard.press("Control+s")
    page.locator("#doc-dirty").wait_for(state="hidden")
    saved = json.loads((server.presets_dir / f"{VICTIM}.json").read_text())
    assert saved["material"]["params"]["ramp_texels"] == 20
    assert saved["scene"]["camera"]["eye"] == eye

    page.reload()
    open_app(page, server, VICTIM)
    assert (
        field(page, "material.params.ramp_texels").locator('input[type="number"]').input_value()
        == "20"
    )
    assert doc_get(page, "scene.camera.eye") == eye
    assert not page.locator("#doc-dirty").is_visible()


def test_save_as_then_delete_with_confirmation(page, server) -> None:
    open_app(page, server)
    page.locator("#btn-save-as").click()
    page.locator("#dlg-name").wait_for(state="visible")
    page.locator("#dlg-name-input").fill("browser-copy")
    page.locator("#dlg-name-ok").click()
    page.wait_for_function("() => window.toonlab.doc.name === 'browser-copy'")
    assert page.url.endswith("#browser-copy")
    target = server.presets_dir / "browser-copy.json"
    assert json.loads(target.read_text())["name"] == "browser-copy"
    page.locator('#preset-list li[data-name="browser-copy"]').wait_for()

    page.locator("#btn-delete").click()
    page.locator("#dlg-confirm").wait_for(state="visible")
    page.locator("#dlg-confirm button[value=cancel]").click()
    assert target.exists()
    page.locator("#btn-delete").click()
    page.locator("#dlg-confirm-ok").click()
    page.wait_for_function("() => window.toonlab.doc.name !== 'browser-copy'")
    assert not target.exists()
    assert page.locator('#preset-list li[data-name="browser-copy"]').count() == 0


def test_duplicate_carries_the_edits_to_a_new_preset(page, server) -> None:
    open_app(page, server, "cel-three-tone-torus")
    field(page, "material.params.threshold").locator('input[type="number"]').fill("0.42")
    page.locator("#btn-duplicate").click()
    page.wait_for_function("() => window.toonlab.doc.name === 'cel-three-tone-torus-copy'")
    copy = json.loads((server.presets_dir / "cel-three-tone-torus-copy.json").read_text())
    assert copy["material"]["params"]["threshold"] == 0.42
    original = json.loads((server.presets_dir / "cel-three-tone-torus.json").read_text())
    assert original["material"]["params"]["threshold"] != 0.42
    assert not page.locator("#doc-dirty").is_visible()
    (server.presets_dir / "cel-three-tone-torus-copy.json").unlink()


def test_unsaved_edits_are_not_lost_without_a_question(page, server) -> None:
    seq = open_app(page, server)
    field(page, "material.params.threshold").locator('input[type="number"]').fill("0.2")
    wait_new_frame(page, seq)
    page.locator('#preset-list li[data-name="cel-three-tone-torus"]').click()
    page.locator("#dlg-confirm").wait_for(state="visible")
    page.locator("#dlg-confirm button[value=cancel]").click()
    assert doc_get(page, "name") == "cel-two-tone-teapot"
    assert doc_get(page, "material.params.threshold") == 0.2
    assert page.url.endswith("#cel-two-tone-teapot")

    page.locator('#preset-list li[data-name="cel-three-tone-torus"]').click()
    page.locator("#dlg-confirm-ok").click()
    page.wait_for_function("() => window.toonlab.doc.name === 'cel-three-tone-torus'")

    # Leaving the page with edits asks too (beforeunload).
    field(page, "material.params.threshold").locator('input[type="number"]').fill("0.25")
    dialogs = []
    page.on("dialog", lambda d: (dialogs.append(d.type), d.dismiss()))
    page.close(run_before_unload=True)
    page.wait_for_timeout(500)
    assert dialogs == ["beforeunload"]


def test_a_preset_changed_on_disk_reloads_when_not_edited(page, server) -> None:
    name = "cel-per-vertex-coarse-sphere"
    open_app(page, server, name)
    path = server.presets_dir / f"{name}.json"
    original = path.read_text()
    data = json.loads(original)
    data["material"]["params"]["threshold"] = 0.35
    try:
        path.write_text(json.dumps(data, indent=2))
        page.wait_for_function(
            "() => window.toonlab.doc.preset.material.params.threshold === 0.35", timeout=WAIT_MS
        )
        number = field(page, "material.params.threshold").locator('input[type="number"]')
        assert number.input_value() == "0.35"
        assert not page.locator("#doc-dirty").is_visible()
    finally:
        path.write_text(original)


# Every "changed" message from the file watcher, as the page got it.
WATCH_CHANGES = """() => { window.__changes = [];
  window.toonlab.stream.addEventListener('changed',
    (e) => window.__changes.push(e.detail.path)); }"""


def _not_found(page) -> list[str]:  # noqa: ANN001
    seen: list[str] = []
    page.on("response", lambda r: r.status == 404 and seen.append(r.url))
    return seen


def test_deleting_presets_with_the_watcher_on_never_asks_for_them_again(page, server) -> None:
    # Twenty copies on disk, each opened and deleted from the page while the watcher reports
    # the deletion (before or after the neighbour has opened: a race the page must not lose).
    body = json.loads((server.presets_dir / "cel-two-tone-teapot.json").read_text())
    names = [f"zz-doomed-{i:02d}" for i in range(20)]
    for name in names:
        (server.presets_dir / f"{name}.json").write_text(json.dumps({**body, "name": name}))
    open_app(page, server)
    page.evaluate(WATCH_CHANGES)
    page.wait_for_function(
        "(names) => names.every((n) => window.toonlab.actions.browser.has(n))", arg=names
    )
    not_found = _not_found(page)
    for name in names:
        page.evaluate("(n) => window.toonlab.actions.open(n, { force: true })", name)
        page.wait_for_function("(n) => window.toonlab.doc.name === n", arg=name)
        page.locator("#btn-delete").click()
        page.locator("#dlg-confirm-ok").click()
        page.wait_for_function("(n) => window.toonlab.doc.name !== n", arg=name)
        page.wait_for_function("(n) => window.__changes.includes(n)", arg=name)
        page.wait_for_timeout(150)  # what the page does about that message
        assert not (server.presets_dir / f"{name}.json").exists()
    wait_settled(page)
    page.wait_for_timeout(500)
    listed = page.evaluate("() => window.toonlab.actions.browser.presets.map((p) => p.name)")
    assert not set(names) & set(listed)
    assert not_found == []
    assert page.console_errors == []


# True once the preset's thumbnail has loaded (made eager, so that one out of view loads too).
THUMB_LOADED = """(n) => {
  const img = [...document.querySelectorAll("img")].find(
    (i) => (i.dataset.src || "").includes(`/api/presets/${n}.png`));
  if (!img) return false;
  if (!img.getAttribute("src")) img.src = img.dataset.src;
  img.loading = "eager";
  return img.complete && img.naturalWidth > 0;
}"""


def test_the_open_preset_deleted_on_disk_is_not_fetched_and_stays_open(page, server) -> None:
    name = "zz-deleted-outside"
    body = json.loads((server.presets_dir / "cel-two-tone-teapot.json").read_text())
    path = server.presets_dir / f"{name}.json"
    path.write_text(json.dumps({**body, "name": name}))
    open_app(page, server, name)
    page.evaluate(WATCH_CHANGES)
    # Its thumbnail is asked for while the file exists (after the first frame, lazily): let
    # that request finish first, or it races the deletion below and may come back a 404
    # that says nothing about the page (seen under load, two test processes on two cores).
    page.wait_for_function("() => window.toonlab.actions.browser.thumbs")
    page.wait_for_function(THUMB_LOADED, arg=name)
    not_found = _not_found(page)
    path.unlink()
    page.wait_for_function("(n) => window.__changes.includes(n)", arg=name)
    page.wait_for_function("(n) => !window.toonlab.actions.browser.has(n)", arg=name)
    page.wait_for_timeout(300)
    # Still open, its edits kept; the page says so, and Save would write it back.
    assert page.evaluate("() => window.toonlab.doc.name") == name
    assert "deleted" in page.text_content("#toasts")
    assert not_found == []
    assert page.console_errors == []
