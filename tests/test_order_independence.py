"""An image is a function of its preset: every preset renders to the same PNG bytes (a) alone
on a fresh renderer, (b) in one renderer after the others, in a seeded shuffled order, twice
over, and (c) through the Ray backend (actors that render in whatever order Ray gives them).
The bytes are the worker's encoder's (server/render/png.py, encode_frame) in each."""

from __future__ import annotations

import os
import random
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from server.config import REPO_ROOT
from server.preset import Preset
from server.render.png import decode_png, encode_frame

from .conftest import PRESETS

NAMES = sorted(p.stem for p in PRESETS.glob("*.json"))
SEED = int(os.environ.get("TOONLAB_ORDER_SEED", "1412"))


@pytest.fixture(scope="module")
def fresh(tmp_path_factory) -> dict[str, bytes]:
    """(a): each preset on a new GL context and renderer, in a process with no other."""
    out = tmp_path_factory.mktemp("fresh")
    done = subprocess.run(
        [sys.executable, "-m", "tests.fresh_renders", str(out), *NAMES],
        cwd=REPO_ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return {name: (out / f"{name}.png").read_bytes() for name in NAMES}


def load(name: str) -> Preset:
    return Preset.model_validate_json((PRESETS / f"{name}.json").read_text())


def test_every_preset_is_the_same_alone_and_after_the_others_in_any_order(fresh, renderer):
    """(b): one renderer, the presets in a shuffled order (TOONLAB_ORDER_SEED), twice."""
    order = NAMES * 2
    random.Random(SEED).shuffle(order)
    differ = set()
    for name in order:
        if encode_frame(renderer.render(load(name)).pixels) != fresh[name]:  # the worker's encoder
            differ.add(name)
    assert not differ, f"seed {SEED}: these differ from a fresh renderer: {sorted(differ)}"


def test_every_preset_is_the_same_on_ray(fresh, ray_cluster, tmp_path):
    """(c): the Ray backend's PNGs are the fresh renderer's bytes."""
    from server.batch.jobs import Job
    from server.batch.ray_backend import RayBackend
    from server.worker.protocol import render_job

    from .conftest import make_settings

    jobs = [
        Job(i, name, render_job(load(name).model_dump(mode="json"))) for i, name in enumerate(NAMES)
    ]
    # A generous deadline: this checks bytes, not speed (the machine may be busy).
    backend = RayBackend(make_settings(tmp_path, job_deadline_s=120.0))
    try:
        results = backend.run(jobs)
    finally:
        backend.close()
    assert [r.status for r in results] == [200] * len(NAMES)
    differ = [r for r in results if r.png != fresh[r.label]]
    assert not differ, "these differ on Ray: " + "; ".join(
        how_they_differ(r.label, r.png, fresh[r.label], tmp_path) for r in differ
    )


def how_they_differ(name: str, got: bytes, want: bytes, folder: Path) -> str:
    """A failure's evidence: how many pixels moved and by how much, both images kept."""
    (folder / f"{name}.ray.png").write_bytes(got)
    (folder / f"{name}.fresh.png").write_bytes(want)
    a, b = decode_png(got).astype(int), decode_png(want).astype(int)
    if a.shape != b.shape:
        return f"{name}: {a.shape} against {b.shape}"
    moved = np.abs(a - b).max(axis=2)
    return (
        f"{name}: {int((moved > 0).sum())} pixels differ, by up to {int(moved.max())}/255 "
        f"(both in {folder})"
    )
