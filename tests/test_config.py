"""Settings from TOONLAB_* environment variables (server/config.py reads them itself)."""

from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import ValidationError

from server.config import REPO_ROOT, Settings


@pytest.fixture(autouse=True)
def clean_environment(monkeypatch):
    import os

    for name in [k for k in os.environ if k.upper().startswith("TOONLAB_")]:
        monkeypatch.delenv(name)


def test_defaults_without_the_environment():
    s = Settings()
    assert (s.host, s.port, s.allowed_hosts, s.egl_device) == ("127.0.0.1", 8000, [], None)
    assert s.presets_dir == REPO_ROOT / "presets"
    assert s.job_deadline_s == 5.0


def test_each_field_from_its_variable_typed_as_the_field(monkeypatch, tmp_path):
    monkeypatch.setenv("TOONLAB_PORT", "9001")
    monkeypatch.setenv("TOONLAB_JOB_DEADLINE_S", "2.5")
    monkeypatch.setenv("TOONLAB_PRESETS_DIR", str(tmp_path))
    monkeypatch.setenv("TOONLAB_EGL_DEVICE", "1")
    monkeypatch.setenv("TOONLAB_ALLOWED_HOSTS", '["box.local", "render.lan"]')
    monkeypatch.setenv("TOONLAB_WARM_PRESET", "")  # empty: no warm-up render
    monkeypatch.setenv("toonlab_max_size", "1024")  # any case, as before
    s = Settings()
    assert (s.port, s.job_deadline_s, s.egl_device, s.max_size) == (9001, 2.5, 1, 1024)
    assert s.presets_dir == Path(tmp_path)
    assert s.allowed_hosts == ["box.local", "render.lan"]
    assert s.warm_preset == ""


def test_an_argument_wins_over_the_environment(monkeypatch):
    monkeypatch.setenv("TOONLAB_PORT", "9001")
    monkeypatch.setenv("TOONLAB_TOKEN", "from-env")
    s = Settings(port=7000)
    assert (s.port, s.token) == (7000, "from-env")


@pytest.mark.parametrize(
    ("name", "value", "field"),
    [
        ("TOONLAB_PORT", "eighty", "port"),
        ("TOONLAB_PORT", "70000", "port"),
        ("TOONLAB_JOB_DEADLINE_S", "0", "job_deadline_s"),
        ("TOONLAB_ALLOWED_HOSTS", "box.local", "allowed_hosts"),  # a list is JSON
    ],
)
def test_a_bad_value_is_refused_naming_its_field(monkeypatch, name, value, field):
    monkeypatch.setenv(name, value)
    with pytest.raises(ValidationError) as caught:
        Settings()
    assert [e["loc"] for e in caught.value.errors()] == [(field,)]
