"""An image is a function of its preset: every preset renders to the same PNG bytes (a) alone
on a fresh renderer, (b) in one renderer after the others, in a seeded shuffled order, twice
over, and (c) through the Ray backend (actors that render in whatever order Ray gives them).
The bytes are the worker's encoder's (server/render/png.py, encode_frame) in each."""

from __future__ import annotations

import os
import random
import subprocess
import sys

import pytest

from server.config import REPO_ROOT
from server.preset import Preset
from server.render.png import encode_frame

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
    differ = [r.label for r in results if r.png != fresh[r.label]]
    assert not differ, f"these differ on Ray: {differ}"
