"""POST /api/sheet never stops everyone else and refuses what it cannot make:
the sheet is composed off the event loop, labels have a length limit and are fitted with few
measurements, a sheet has a total time bound, and overlapping axes are resolved cell by cell
(a 422 naming the axis, or cells that render)."""

from __future__ import annotations

import json
import threading

import pytest
from fastapi.testclient import TestClient
from PIL import Image, ImageDraw

from server.batch import sheet as sheet_module
from server.render.png import decode_png
from tests.conftest import PRESETS, make_settings
from tests.helpers import ortho_sphere
from tests.test_worker import runaway_override

TEAPOT = json.loads((PRESETS / "cel-two-tone-teapot.json").read_text())
MAX_LABEL_CHARS = 200  # as README documents it
ROW_LABELS_MAX = 240  # px, likewise


def body(params, cell=(32, 32), preset=None, **extra):
    return {"preset": preset or TEAPOT, "params": params, "cell_size": list(cell), **extra}


def problem(client, request):
    answer = client.post("/api/sheet", json=request)
    assert answer.status_code == 422, answer.text
    return answer.json()["detail"]["errors"][0]


def test_healthz_is_answered_while_a_sheet_composes(client, monkeypatch):
    """The sheet's composing waits until /healthz has been answered: on the event loop that
    answer could not come first (the loop would be busy composing)."""
    composing, answered = threading.Event(), threading.Event()
    real = sheet_module.compose

    def slow_compose(*args, **kwargs):
        composing.set()
        answered.wait(30)
        return real(*args, **kwargs)

    monkeypatch.setattr(sheet_module, "compose", slow_compose)  # the route loads it per sheet
    order: list[str] = []

    def post_sheet():
        request = body([{"path": "material.params.threshold", "range": [0.3, 0.7, 3]}])
        assert client.post("/api/sheet", json=request).status_code == 200
        order.append("sheet")

    poster = threading.Thread(target=post_sheet)
    poster.start()
    assert composing.wait(120)
    assert client.get("/healthz").status_code == 200
    order.append("healthz")
    answered.set()
    poster.join(120)
    assert order == ["healthz", "sheet"]


def test_an_entry_label_past_the_limit_is_refused_naming_it(client):
    long = "x" * (MAX_LABEL_CHARS + 1)
    entries = [{"technique": "sobel"}, {"technique": "sobel", "label": long}]
    bad = problem(client, body([{"path": "edges", "entries": entries}]))
    assert bad["loc"] == ["body", "params", 0, "entries", 1, "label"]
    assert str(MAX_LABEL_CHARS) in bad["msg"]
    rows = [{"path": "material.params.threshold", "values": [0.5]}]
    bad = problem(
        client,
        body([*rows, {"path": "material", "entries": [{"technique": "cel", "label": long}]}]),
    )
    assert bad["loc"] == ["body", "params", 1, "entries", 0, "label"]


def test_labels_at_the_limit_make_a_sheet_of_bounded_width(client):
    label = "y" * MAX_LABEL_CHARS
    request = body(
        [
            {"path": "edges", "entries": [{"technique": "sobel", "label": label}]},
            {"path": "material", "entries": [{"technique": "cel", "label": label}]},
        ]
    )
    answer = client.post("/api/sheet", json=request)
    assert answer.status_code == 200, answer.text
    width = decode_png(answer.content).shape[1]
    pad = sheet_module.PAD
    assert width <= ROW_LABELS_MAX + 2 * pad + (32 + pad)


def test_a_values_label_is_cut_to_the_limit():
    from server.batch.sweep import value_axis

    doc = {"description": ""}
    axis = value_axis(doc, "description", ["z" * 5000, "short"], ["params", 0])
    assert len(axis.labels[0]) == MAX_LABEL_CHARS and axis.labels[0].endswith("…")
    assert axis.labels[1] == "short"


def test_fitting_a_label_measures_it_a_logarithmic_number_of_times(monkeypatch):
    calls = []
    real = sheet_module._text_size

    def counting(*args):
        calls.append(1)
        return real(*args)

    monkeypatch.setattr(sheet_module, "_text_size", counting)
    font = sheet_module._font()
    probe = ImageDraw.Draw(Image.new("RGB", (1, 1)))
    for text in ("w" * 2000, "ab" * 17, "iiiiWWWW" * 9):
        calls.clear()
        fitted = sheet_module._fit(probe, text, 100, font)
        assert len(calls) <= 2 + len(text).bit_length()
        # The longest start of the text that fits with its ellipsis.
        assert real(probe, fitted, font)[0] <= 100
        if fitted != text:
            cut = len(fitted) - 1
            assert text.startswith(fitted[:-1]) and fitted.endswith("…")
            assert real(probe, text[: cut + 1] + "…", font)[0] > 100


@pytest.fixture(scope="module")
def bounded_client(tmp_path_factory):
    from server.api.app import create_app

    settings = make_settings(
        tmp_path_factory.mktemp("bounded"), job_deadline_s=1.5, sheet_deadline_s=2.0
    )
    with TestClient(create_app(settings), base_url="http://127.0.0.1:8000") as c:
        yield c


def test_a_sheet_past_its_total_time_is_a_504(bounded_client):
    preset = {**ortho_sphere({}, size=256).model_dump(mode="json"), "shaders": runaway_override()}
    request = body(
        [{"path": "material.params.threshold", "values": [0.3, 0.4, 0.5, 0.6]}],
        cell=(256, 256),
        preset=preset,
    )
    answer = bounded_client.post("/api/sheet", json=request)
    assert answer.status_code == 504, answer.text
    detail = answer.json()["detail"]
    assert detail["error"] == "timeout" and "TOONLAB_SHEET_DEADLINE_S" in detail["message"]
    assert "of 4 cells" in detail["message"]
    assert bounded_client.post("/api/render", json={"size": [32, 32]}).status_code == 200


@pytest.mark.parametrize(
    ("base", "params", "loc", "words"),
    [
        (  # entries replace post, then a path into post.0.params
            {"post": [{"technique": "blur"}]},
            [
                {"path": "post", "entries": [{"technique": "blur"}, {"technique": "sepia"}]},
                {"path": "post.0.params.radius", "values": [1, 2]},
            ],
            ["body", "params", 1, "path"],
            ["post = sepia", "radius"],
        ),
        (  # edges.1 after edges became one entry
            {"edges": [{"technique": "sobel"}, {"technique": "sobel"}]},
            [
                {"path": "edges", "entries": [{"technique": "sobel"}]},
                {"path": "edges.1.params.depth_threshold", "values": [0.1, 0.2]},
            ],
            ["body", "params", 1, "path"],
            ["edges = sobel", "no item 1"],
        ),
        (  # the inner axis first: it is still resolved after the outer one is set
            {"edges": [{"technique": "sobel"}, {"technique": "sobel"}]},
            [
                {"path": "edges.1", "entries": [{"technique": "shell"}]},
                {"path": "edges", "entries": [{"technique": "sobel"}]},
            ],
            ["body", "params", 0, "path"],
            ["edges = sobel", "edges.1"],
        ),
        (  # material.params.* of a material the other axis replaced
            {},
            [
                {"path": "material", "entries": [{"technique": "cel"}, {"technique": "gooch"}]},
                {"path": "material.params.threshold", "values": [0.3, 0.6]},
            ],
            ["body", "params", 1, "path"],
            ["material = gooch", "threshold"],
        ),
        (
            {},
            [
                {"path": "material.params.threshold", "values": [0.3]},
                {"path": "material.params.threshold", "values": [0.6]},
            ],
            ["body", "params", 1, "path"],
            ["both axes"],
        ),
    ],
)
def test_overlapping_axes_that_do_not_fit_are_a_422_naming_the_axis(
    client, base, params, loc, words
):
    bad = problem(client, body(params, preset={**TEAPOT, **base}))
    assert bad["loc"] == loc
    assert all(w in bad["msg"] for w in words), bad["msg"]


def test_overlapping_axes_that_fit_render_each_cell_as_its_two_values_make_it(client):
    request = body(
        [
            {"path": "post.0.params.radius", "values": [1, 6]},
            {
                "path": "post",
                "entries": [
                    {"technique": "blur"},
                    {"technique": "blur", "params": {"kernel": "box"}},
                ],
            },
        ],
        preset={**TEAPOT, "post": [{"technique": "sepia"}]},
        format="json",
    )
    answer = client.post("/api/sheet", json=request)
    assert answer.status_code == 200, answer.text
    cells = answer.json()["cells"]
    assert [c["status"] for c in cells] == [200] * 4
    assert [
        (c["values"]["post.0.params.radius"], c["values"]["post"][0].get("params")) for c in cells
    ] == [
        (1, None),
        (6, None),
        (1, {"kernel": "box"}),
        (6, {"kernel": "box"}),
    ]
    # The cells differ by radius: the inner value was applied after the outer entry.
    first, second = (client.get(c["file"]).content for c in cells[:2])
    assert first != second
