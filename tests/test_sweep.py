"""Sweeps and contact sheets: `toonlab sweep` and POST /api/sheet."""

from __future__ import annotations

import json

import numpy as np

from server.render.png import decode_png

from .conftest import PRESETS
from .test_cli import toonlab

TEAPOT = PRESETS / "cel-two-tone-teapot.json"
SILHOUETTES = PRESETS.parent / "sweeps" / "silhouette-methods.json"


def test_cli_sweep_two_axes_writes_sheet_cells_and_index(tmp_path):
    out = tmp_path / "sw"
    done = toonlab(
        "sweep", str(TEAPOT), "--size", "40x32",
        "--param", "material.params.threshold=0.2:0.8:3",
        "--param", 'material.params.lit_color=["#ff0000","#00ff00"]',
        "-o", str(out),
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "6/6 done, 0 failed" in done.stderr
    record = json.loads((out / "index.json").read_text())
    cols, rows = record["axes"]
    assert cols["path"] == "material.params.threshold" and cols["values"] == [0.2, 0.5, 0.8]
    assert rows["values"] == ["#ff0000", "#00ff00"]
    assert len(record["cells"]) == 6
    cell = record["cells"][4]  # row 1 (green), column 1 (0.5)
    assert (cell["row"], cell["col"], cell["status"]) == (1, 1, 200)
    assert cell["values"] == {
        "material.params.threshold": 0.5,
        "material.params.lit_color": "#00ff00",
    }
    pixels = decode_png((out / cell["file"]).read_bytes())
    assert pixels.shape == (32, 40, 3)
    # The lit colour of that cell is green; no cell of the red row has green.
    green = (pixels[..., 1] > 200) & (pixels[..., 0] < 60)
    assert green.any()
    red_cell = decode_png((out / record["cells"][1]["file"]).read_bytes())
    assert not ((red_cell[..., 1] > 200) & (red_cell[..., 0] < 60)).any()
    sheet = decode_png((out / "sheet.png").read_bytes())
    # Label space above and beside a 3 x 2 grid of 40 x 32 cells.
    assert sheet.shape[1] > 3 * 40 and sheet.shape[0] > 2 * 32
    # The sheet holds the cell's pixels exactly somewhere: where its box says, for every cell.
    assert _contains(sheet, pixels)
    for c in record["cells"]:
        x, y, w, h = c["box"]
        cell_pixels = decode_png((out / c["file"]).read_bytes())
        assert np.array_equal(sheet[y : y + h, x : x + w], cell_pixels), c["box"]


def _contains(big: np.ndarray, small: np.ndarray) -> bool:
    h, w = small.shape[:2]
    for y in range(big.shape[0] - h + 1):
        for x in range(big.shape[1] - w + 1):
            if big[y, x, 0] == small[0, 0, 0] and np.array_equal(big[y : y + h, x : x + w], small):
                return True
    return False


def test_cli_sweep_of_whole_entries_the_six_silhouette_methods(tmp_path):
    out = tmp_path / "sil"
    done = toonlab(
        "sweep", str(TEAPOT), "--size", "32x32", "--entries", f"edges=@{SILHOUETTES}",
        "-o", str(out),
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    record = json.loads((out / "index.json").read_text())
    labels = record["axes"][0]["labels"]
    assert [lab.split(" ", 1)[1] for lab in labels] == [
        "surface_angle", "backface", "edge_expansion", "shell", "sobel", "explicit_edges",
    ]  # fmt: skip
    first = record["cells"][0]["values"]["edges"]
    assert first[0]["technique"] == "surface_angle" and len(first) == 1
    assert all(c["status"] == 200 for c in record["cells"])


def test_cli_sweep_bad_paths_are_named(tmp_path):
    bad = toonlab("sweep", str(TEAPOT), "--param", "material.params.treshold=0:1:3")
    assert bad.returncode == 2
    assert "material.params.treshold" in bad.stderr and "threshold" in bad.stderr  # known keys
    bad = toonlab("sweep", str(TEAPOT), "--param", "material.params.mode=0:1:3")
    assert bad.returncode == 2 and "not a number" in bad.stderr
    bad = toonlab("sweep", str(TEAPOT), "--param", "material.params.threshold=0:5:3")
    assert bad.returncode == 2 and "material.params.threshold" in bad.stderr and "5" in bad.stderr


def _body(**changes):
    body = {
        "preset": json.loads(TEAPOT.read_text()),
        "params": [{"path": "material.params.threshold", "range": [0.3, 0.7, 3]}],
        "cell_size": [32, 32],
    }
    body.update(changes)
    return body


def test_api_sheet_png_and_json_with_cell_urls(client):
    png = client.post("/api/sheet", json=_body())
    assert png.status_code == 200 and png.headers["content-type"] == "image/png"
    sheet = decode_png(png.content)
    assert sheet.shape[1] > 3 * 32
    answer = client.post("/api/sheet", json=_body(format="json"))
    assert answer.status_code == 200
    record = answer.json()
    assert record["axes"][0]["values"] == [0.3, 0.5, 0.7]
    assert [c["status"] for c in record["cells"]] == [200, 200, 200]
    cell = client.get(record["cells"][2]["file"])
    assert cell.status_code == 200 and decode_png(cell.content).shape == (32, 32, 3)
    assert client.get(record["sheet"]).content == png.content  # the same sheet, by content
    assert client.get(f"/api/sheet/{record['id']}/80.png").status_code == 404
    assert client.get(f"/api/sheet/{record['id']}/x.png").status_code == 422
    assert client.get("/api/sheet/not-an-id.png").status_code == 422


def test_api_sheet_bad_input_names_the_field(client):
    def problem(body):
        answer = client.post("/api/sheet", json=body)
        assert answer.status_code == 422, answer.text
        return answer.json()["detail"]["errors"][0]

    bad = problem(_body(params=[{"path": "material.params.nope", "range": [0, 1, 2]}]))
    assert bad["loc"] == ["body", "params", 0, "path"] and "material.params.nope" in bad["msg"]
    bad = problem(_body(params=[{"path": "material.params.threshold", "values": [0.5, 9]}]))
    assert bad["loc"] == ["body", "params", 0, "values"] and "9" in bad["msg"]
    bad = problem(_body(params=[{"path": "material.params.threshold"}]))
    assert bad["loc"] == ["body", "params", 0]
    bad = problem(
        _body(params=[{"path": "material.params.threshold", "range": [0, 1, 10]}] * 2)
    )  # 100 cells
    assert bad["loc"] == ["body", "params"] and "81" in bad["msg"]
    assert problem(_body(cell_size=[4096, 32]))["loc"] == ["body", "cell_size"]
    assert problem(_body(target="nope"))["loc"] == ["body", "target"]
    bad = problem(_body(preset={"material": {"technique": "cel", "params": {"threshold": 3}}}))
    assert bad["loc"][:2] == ["body", "preset"] and "threshold" in bad["loc"]
    # The cells' size comes from cell_size: sweeping size would get past both size limits.
    for path in ("size", "size.0"):
        bad = problem(_body(params=[{"path": path, "values": [1024, 1200]}]))
        assert bad["loc"] == ["body", "params", 0, "path"] and "cell_size" in bad["msg"]
    # A target that only some cells make (a single-pass blur has no horizontal pass).
    blur = {"post": [{"technique": "blur"}]}
    bad = problem(
        _body(
            preset=blur,
            target="blur.horizontal",
            params=[{"path": "post.0.params.form", "values": ["separable", "single_pass"]}],
        )
    )
    assert bad["loc"] == ["body", "target"] and "single_pass" in bad["msg"]
