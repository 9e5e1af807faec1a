"""The web process stays light: it validates presets, names targets and routes
requests, and never builds a frame, a mesh or a texture, so it never loads numpy, Pillow or GL.
A sheet composes its picture in the web process (in a thread) and loads Pillow then."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from server.config import REPO_ROOT

HEAVY = ("numpy", "PIL", "moderngl", "glcontext", "OpenGL", "trimesh", "shapely")
HEAVY += ("DracoPy", "meshopt")  # the glTF decoders: the worker's only

SCRIPT = """
import json, sys
from pathlib import Path
from fastapi.testclient import TestClient
sys.path.insert(0, {root!r})
from server.api.app import create_app
from server.config import Settings
HEAVY = {heavy!r}

def loaded():
    return sorted(m for m in sys.modules if m.split(".")[0] in HEAVY)

report = {{"imported": loaded()}}
tmp = Path({tmp!r})
settings = Settings(
    presets_dir=Path({root!r}) / "presets",  # read only here
    meshes_dir=tmp / "meshes",
    uploads_dir=tmp / "uploads",
    textures_dir=tmp / "textures",
    cache_dir=tmp / "cache",
    token="test-token",
    golden_dir=Path({root!r}) / "tests" / "golden",
)
app = create_app(settings)
with TestClient(app, base_url="http://127.0.0.1:8000") as c:
    answers = [
        c.get("/"),
        c.get("/healthz"),
        c.get("/api/techniques"),
        c.get("/api/schema"),
        c.get("/api/presets"),
        c.get("/api/presets/cel-two-tone-teapot"),
        c.get("/api/meshes"),
        c.post("/api/targets", json={{"size": [32, 32], "post": [{{"technique": "sepia"}}]}}),
        c.post("/api/render", json={{"size": [32, 32], "edges": [{{"technique": "sobel"}}]}}),
        c.post("/api/render", json={{"size": [32, 32], "material": {{"technique": "xtoon"}}}}),
        c.post("/api/render", json={{"size": [32, 32], "detail": 0}}),
    ]
    answers.append(c.get("/api/presets/cel-two-tone-teapot/golden.png"))
    answers.append(c.get("/api/presets/post-dof-teapot/golden-tolerance"))
    with c.websocket_connect(
        "ws://127.0.0.1:8000/api/stream?token=test-token",
        headers={{"origin": "http://127.0.0.1:8000"}},
    ) as ws:
        ws.send_text(json.dumps({{"type": "state", "seq": 1, "preset": {{"size": [32, 32]}}}}))
        while True:
            message = json.loads(ws.receive_text())
            if message["type"] in ("frame", "error"):
                break
        report["stream"] = [message["type"], len(ws.receive_bytes()) == message.get("bytes")]
    report["statuses"] = [a.status_code for a in answers]
    report["served"] = loaded()
    sheet = c.post(
        "/api/sheet?format=png",
        json={{"preset": {{"size": [32, 32]}}, "params": [{{"path": "material.params.threshold",
              "values": [0.3, 0.6]}}], "cell_size": [32, 32]}},
    )
    report["sheet"] = sheet.status_code
    report["after_sheet"] = loaded()
print(json.dumps(report))
"""


def test_the_web_process_never_loads_numpy_pillow_or_gl(tmp_path: Path) -> None:
    script = SCRIPT.format(root=str(REPO_ROOT), heavy=HEAVY, tmp=str(tmp_path))
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=180, cwd=REPO_ROOT
    )
    assert done.returncode == 0, done.stderr[-3000:]
    report = json.loads(done.stdout.strip().splitlines()[-1])
    assert report["imported"] == []  # importing the app and building it
    assert report["statuses"] == [200, 200, 200, 200, 200, 200, 200, 200, 200, 200, 422, 200, 200]
    assert report["stream"] == ["frame", True]
    # The page's requests, renders, a refused preset, a golden and its tolerance, a streamed frame.
    assert report["served"] == []
    assert report["sheet"] == 200
    # A sheet is composed here (decoded, assembled, encoded off the event loop): Pillow and
    # numpy come with it, and still no GL.
    assert {m.split(".")[0] for m in report["after_sheet"]} == {"PIL", "numpy"}
