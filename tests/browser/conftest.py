"""Browser tests: the real server (``python -m server.cli serve``) on a free port over copies of
presets/ and shaders/, driven by Debian's Chromium through Playwright. A failing test leaves a
screenshot in var/browser-failures/ (or $TOONLAB_BROWSER_ARTIFACTS)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from server.devserver import CHROMIUM, CHROMIUM_ARGS, dev_server

from .pageutil import WAIT_MS

REPO = Path(__file__).resolve().parents[2]
ARTIFACTS = Path(os.environ.get("TOONLAB_BROWSER_ARTIFACTS", REPO / "var" / "browser-failures"))

playwright_api = pytest.importorskip("playwright.sync_api", reason="pip install playwright")


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    here = Path(__file__).parent
    for item in items:
        if here in Path(item.fspath).parents:
            item.add_marker(pytest.mark.browser)


@pytest.hookimpl(hookwrapper=True, tryfirst=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo) -> Iterator[None]:
    outcome = yield
    report = outcome.get_result()
    setattr(item, f"rep_{report.when}", report)


@dataclass
class Server:
    url: str
    presets_dir: Path
    shaders_dir: Path
    uploads_dir: Path
    log: Path
    process: subprocess.Popen = field(repr=False)

    @property
    def port(self) -> int:
        return int(self.url.rsplit(":", 1)[1].rstrip("/"))


@pytest.fixture(scope="session")
def server(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    if not Path(CHROMIUM).exists():
        pytest.skip(f"no Chromium at {CHROMIUM} (apt-get install chromium)")
    tmp = tmp_path_factory.mktemp("browser-server")
    presets = tmp / "presets"
    shaders = tmp / "shaders"
    shutil.copytree(REPO / "presets", presets)
    shutil.copytree(REPO / "shaders", shaders)
    env = {
        "TOONLAB_PRESETS_DIR": str(presets),
        "TOONLAB_SHADERS_DIR": str(shaders),
        "TOONLAB_UPLOADS_DIR": str(tmp / "uploads"),
        "TOONLAB_MESHES_DIR": str(tmp / "meshes"),
    }
    try:
        with dev_server(env, tmp / "server.log") as dev:
            yield Server(dev.url, presets, shaders, tmp / "uploads", dev.log, dev.process)
    except RuntimeError as exc:
        pytest.fail(str(exc))


@pytest.fixture(scope="session")
def browser() -> Iterator[object]:
    with playwright_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
        yield b
        b.close()


@pytest.fixture
def page(browser, server: Server, request: pytest.FixtureRequest):  # noqa: ANN201
    """A fresh context and page at 1280x800, with console errors and page errors collected."""
    context = browser.new_context(viewport={"width": 1280, "height": 800})
    context.grant_permissions(["clipboard-read", "clipboard-write"], origin=server.url)
    pg = context.new_page()
    pg.console_errors = []  # type: ignore[attr-defined]
    pg.on(
        "console",
        lambda m: m.type == "error" and pg.console_errors.append(m.text),  # type: ignore[attr-defined]
    )
    pg.on("pageerror", lambda e: pg.console_errors.append(f"pageerror: {e}"))  # type: ignore[attr-defined]
    pg.set_default_timeout(WAIT_MS)
    yield pg
    report = getattr(request.node, "rep_call", None)
    if report is not None and report.passed and not pg.is_closed():
        # The server sends frames in order; the page drops (and counts) any that are not.
        stale = pg.evaluate("() => window.toonlab?.live.staleFrames ?? 0")
        assert stale == 0, f"{stale} frame(s) arrived after a newer one"
    if report is not None and report.failed:
        ARTIFACTS.mkdir(parents=True, exist_ok=True)
        name = re.sub(r"[^A-Za-z0-9_.-]+", "_", request.node.nodeid)
        try:
            pg.screenshot(path=str(ARTIFACTS / f"{name}.png"), full_page=True)
        except Exception as exc:  # the page may be gone; the report matters more
            print(f"could not save a screenshot: {exc}")
        print(f"server log tail:\n{server.log.read_text()[-2000:]}")
    context.close()
