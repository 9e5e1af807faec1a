"""Saving presets: atomic under crashes and concurrent writers, names confined to the folder."""

from __future__ import annotations

import json
import os
import stat
import threading
import time

import pytest

from server.atomic import remove_stale_temps
from server.preset import Preset
from server.preset_store import PresetNameError, PresetStore


def test_a_crash_during_save_leaves_the_old_file(tmp_path, monkeypatch):
    store = PresetStore(tmp_path)
    store.save(Preset(name="keep", description="old"))

    def crash(*_args, **_kwargs):
        raise OSError("power cut")

    monkeypatch.setattr(os, "replace", crash)
    with pytest.raises(OSError):
        store.save(Preset(name="keep", description="new"))
    monkeypatch.undo()
    assert store.load("keep").description == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["keep.json"]  # no temp file left


def test_concurrent_saves_never_tear_the_file(tmp_path):
    store = PresetStore(tmp_path)
    store.save(Preset(name="race"))
    errors: list[Exception] = []

    def writer(n: int) -> None:
        try:
            for i in range(20):
                store.save(Preset(name="race", description=f"{n}-{i}" * 200))
        except Exception as exc:  # pragma: no cover - reported below
            errors.append(exc)

    def reader() -> None:
        for _ in range(200):
            json.loads((tmp_path / "race.json").read_text())  # always whole

    threads = [threading.Thread(target=writer, args=(n,)) for n in range(4)]
    threads.append(threading.Thread(target=reader))
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    # The last rename wins: one writer's final version, whole.
    assert store.load("race").description in {f"{n}-19" * 200 for n in range(4)}
    assert [p.name for p in tmp_path.iterdir()] == ["race.json"]


def test_names_and_listing(tmp_path):
    store = PresetStore(tmp_path)
    for bad in ("../x", "a/b", "..", ".hidden", "x.json", ""):
        with pytest.raises(PresetNameError):
            store.path(bad)
    (tmp_path / "broken.json").write_text("{ not json")
    store.save(Preset(name="fine"))
    good, bad = store.load_all()
    assert [p.name for p in good] == ["fine"] and set(bad) == {"broken"}
    store.delete("fine")
    with pytest.raises(FileNotFoundError):
        store.delete("fine")


def test_saved_file_is_readable_json_with_compact_lists(tmp_path):
    PresetStore(tmp_path).save(Preset(name="look"))
    text = (tmp_path / "look.json").read_text()
    assert '"size": [512, 512]' in text
    assert Preset.model_validate_json(text).name == "look"


def test_stale_temp_files_are_removed_when_the_store_starts(tmp_path):
    """A kill -9 between the temp file and its rename leaves '.NAME.RANDOM.tmp' behind."""
    PresetStore(tmp_path).save(Preset(name="keep"))
    stale = [".keep.0123456789abcdef.tmp", ".keep.ab_cd123.tmp"]  # ours, and mkstemp's
    fresh = ".keep.fedcba9876543210.tmp"  # a save in progress in another process
    others = [".keep.tmp", "notes.tmp", ".keep.0123456789abcdef.tmp.bak", ".other.json"]
    old = time.time() - 60
    for name in [*stale, fresh, *others]:
        (tmp_path / name).write_text("{")
        if name != fresh:
            os.utime(tmp_path / name, (old, old))
    (tmp_path / ".dir.0123456789abcdef.tmp").mkdir()  # not a file: not ours
    os.utime(tmp_path / ".dir.0123456789abcdef.tmp", (old, old))
    PresetStore(tmp_path)
    left = sorted(p.name for p in tmp_path.iterdir())
    expected = [fresh, *others, ".dir.0123456789abcdef.tmp", "keep.json"]
    assert left == sorted(expected)
    assert remove_stale_temps(tmp_path, older_than_s=0.0) == [fresh]


def test_a_save_keeps_the_files_mode_and_a_new_file_follows_the_umask(tmp_path):
    store = PresetStore(tmp_path)
    old_umask = os.umask(0o022)
    try:
        store.save(Preset(name="new"))
        assert stat.S_IMODE((tmp_path / "new.json").stat().st_mode) == 0o644
        os.umask(0o077)
        store.save(Preset(name="private"))
        assert stat.S_IMODE((tmp_path / "private.json").stat().st_mode) == 0o600
        for mode in (0o644, 0o664, 0o600, 0o640):
            (tmp_path / "new.json").chmod(mode)
            store.save(Preset(name="new", description=f"mode {mode:o}"))
            assert stat.S_IMODE((tmp_path / "new.json").stat().st_mode) == mode
            assert store.load("new").description == f"mode {mode:o}"
    finally:
        os.umask(old_umask)
    assert not [p for p in tmp_path.iterdir() if p.suffix == ".tmp"]


def test_the_app_clears_stale_upload_temps_at_start(tmp_path) -> None:
    """An upload killed mid-write leaves a hidden temp in the uploads folder: gone at start."""
    import os
    import time

    from server.api.app import create_app
    from tests.conftest import make_settings

    settings = make_settings(tmp_path)
    settings.uploads_dir.mkdir(parents=True)
    stale = settings.uploads_dir / ".abc.obj.0123456789abcdef.tmp"
    stale.write_bytes(b"half")
    old = time.time() - 3600
    os.utime(stale, (old, old))
    kept = settings.uploads_dir / "0123456789abcdef.obj"
    kept.write_bytes(b"whole")
    create_app(settings)
    assert not stale.exists() and kept.exists()
