"""Saving presets: atomic under crashes and concurrent writers, names confined to the folder."""

from __future__ import annotations

import json
import os
import threading

import pytest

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
