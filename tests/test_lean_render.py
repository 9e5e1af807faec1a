"""POST /api/render's lean path (server/api/routes/render.py, LeanRenderRoute): a good request
skips FastAPI's generic handler, anything else goes through it. The answers must be what they
were: each bad request here is answered as FastAPI's own handler answers it (the same app with
a dependency override, which turns the lean path off), a few pinned as they were before the
lean path, and a good request reaches the worker with the job FastAPI's handler would send."""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import Any

import pytest
from fastapi.testclient import TestClient

from server.api import routes
from server.api.app import create_app

from .conftest import make_settings
from .helpers import CallsInAThread

JSON = {"content-type": "application/json"}


class RecordingPool(CallsInAThread):
    """A worker pool that renders nothing: it records each job and answers at once."""

    active_pid = 1

    def __init__(self) -> None:
        self.jobs: list[dict[str, Any]] = []

    def launch(self) -> None: ...
    def start(self) -> None: ...
    def close(self) -> None: ...

    def call(self, job: dict[str, Any], deadline: float | None = None) -> dict[str, Any]:
        self.jobs.append(job)
        if job["op"] == "probe":
            return {"ok": True, "rgba": [0.5, 0.25, 0.0, 1.0], "precision": "8-bit"}
        if job["op"] == "vector":
            return {"ok": True, "data": b"<svg/>", "media_type": "image/svg+xml",
                    "export_ms": 1.0, "paths": {"silhouette": 1}}  # fmt: skip
        return {"ok": True, "png": b"\x89PNG-not-really", "render_ms": 1.0, "encode_ms": 1.0,
                "built": ["final"], "passes": [{"name": "final", "ms": None}]}  # fmt: skip


@pytest.fixture(scope="module")
def lean(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[TestClient, RecordingPool]]:
    pool = RecordingPool()
    app = create_app(make_settings(tmp_path_factory.mktemp("lean")), pool=pool)  # type: ignore[arg-type]
    with TestClient(app, base_url="http://127.0.0.1:8000") as client:
        yield client, pool


def answer(client: TestClient, fastapi_only: bool, body: bytes, headers: dict, query: str):
    app = client.app
    if fastapi_only:  # any override sends every request through FastAPI's own handler
        app.dependency_overrides[RecordingPool] = RecordingPool  # type: ignore[attr-defined]
    try:
        reply = client.post("/api/render" + query, content=body, headers=headers)
    finally:
        app.dependency_overrides.clear()  # type: ignore[attr-defined]
    try:
        data: Any = reply.json()
    except ValueError:
        data = reply.content
    return reply.status_code, data, reply.headers.get("content-type")


BAD = [
    ("bad json", b"{", JSON, ""),
    ("not an object", b"[1,2]", JSON, ""),
    ("empty body", b"", JSON, ""),
    ("text/plain", b"{}", {"content-type": "text/plain"}, ""),
    ("no content type", b"{}", {}, ""),
    ("unknown field", b'{"bogus": 1}', JSON, ""),
    ("bad size", b'{"size": [0, 5]}', JSON, ""),
    ("over the server's limit", b'{"size": [4096, 64]}', JSON, ""),
    ("negative time", b"{}", JSON, "?time=-1"),
    ("time as text", b"{}", JSON, "?time=abc"),
    ("unknown format", b"{}", JSON, "?format=gif"),
    ("negative x", b"{}", JSON, "?format=json-probe&x=-1&y=0"),
    ("probe without x", b"{}", JSON, "?format=json-probe"),
    ("unknown target", b"{}", JSON, "?target=nope"),
    ("svg of a target", b"{}", JSON, "?format=svg&target=color"),
    ("bad bool", b"{}", JSON, "?hidden=maybe"),
    ("UTF-16", '{"size": [0, 1]}'.encode("utf-16"), JSON, ""),
    ("too deep to parse", b"[" * 100_000 + b"]" * 100_000, JSON, ""),
    ("not UTF-8", b'{"name": "\xff"}', JSON, ""),
    ("body and query both bad", b'{"size": 3}', JSON, "?time=-1"),
    (
        "content type with a charset",
        b'{"bogus": 1}',
        {"content-type": "Application/JSON; charset=utf-8"},
        "",
    ),  # fmt: skip
]


@pytest.mark.parametrize(("name", "body", "headers", "query"), BAD, ids=[c[0] for c in BAD])
def test_a_bad_request_is_answered_as_fastapi_answers_it(lean, name, body, headers, query):
    client, pool = lean
    before = len(pool.jobs)
    lean_answer = answer(client, False, body, headers, query)
    assert lean_answer == answer(client, True, body, headers, query)
    assert 400 <= lean_answer[0] < 500
    assert len(pool.jobs) == before  # nothing reached the worker


# As they were before the lean path (480bb86), field by field.
PINNED = {
    "bad json": (
        422,
        {
            "error": "validation",
            "message": "body.1: JSON decode error",
            "errors": [{"loc": ["body", 1], "msg": "JSON decode error", "type": "json_invalid"}],
        },
    ),
    "empty body": (
        422,
        {
            "error": "validation",
            "message": "body: Field required",
            "errors": [{"loc": ["body"], "msg": "Field required", "type": "missing"}],
        },
    ),
    "text/plain": (415, {"error": "content_type", "message": "send application/json"}),
    "unknown field": (
        422,
        {
            "error": "validation",
            "message": "body.bogus: Extra inputs are not permitted",
            "errors": [
                {
                    "loc": ["body", "bogus"],
                    "msg": "Extra inputs are not permitted",
                    "type": "extra_forbidden",
                }  # fmt: skip
            ],
        },
    ),
    "negative time": (
        422,
        {
            "error": "validation",
            "message": "query.time: Input should be greater than or equal to 0",
            "errors": [
                {
                    "loc": ["query", "time"],
                    "msg": "Input should be greater than or equal to 0",
                    "type": "greater_than_equal",
                }  # fmt: skip
            ],
        },
    ),
    "unknown target": (
        422,
        {
            "error": "validation",
            "message": "query.target: unknown target 'nope'; this preset has: final, color, "
            "normal, depth",
            "errors": [
                {
                    "loc": ["query", "target"],
                    "msg": "unknown target 'nope'; this preset has: final, color, normal, depth",
                    "type": "value_error",
                }  # fmt: skip
            ],
        },
    ),
    "not UTF-8": (400, {"error": "bad_request", "message": "There was an error parsing the body"}),
}


@pytest.mark.parametrize("name", sorted(PINNED))
def test_bad_requests_are_answered_as_before(lean, name):
    client, _ = lean
    _, body, headers, query = next(case for case in BAD if case[0] == name)
    status, data, _ = answer(client, False, body, headers, query)
    assert (status, data) == (PINNED[name][0], {"detail": PINNED[name][1]})


GOOD = [
    "",
    "?target=normal",
    "?time=1.5",
    "?time=1&time=2.25",  # the last one, as FastAPI takes it
    "?time=3&whatever=1",  # a name no one asked for is ignored
    "?format=json-probe&x=3&y=5&target=depth",
    "?format=svg&hidden=true&underlay=1",
    "?format=pdf&hidden=off",
]


@pytest.mark.parametrize("query", GOOD)
def test_a_good_request_sends_the_job_fastapis_handler_sends(lean, monkeypatch, query):
    client, pool = lean
    taken: list[bool] = []
    real = routes.render.lean_values

    def spy(*args: Any) -> Any:
        values = real(*args)
        taken.append(values is not None)
        return values

    monkeypatch.setattr(routes.render, "lean_values", spy)
    body = json.dumps({"size": [48, 32], "name": "lean"}).encode()
    answers, jobs = [], []
    for fastapi_only in (False, True):
        before = len(pool.jobs)
        answers.append(answer(client, fastapi_only, body, JSON, query))
        jobs.append(pool.jobs[before:])
    assert answers[0][0] == 200, answers[0]
    assert answers[0] == answers[1]
    assert len(jobs[0]) == 1 and jobs[0] == jobs[1]
    assert taken == [True]  # the lean path served the first, FastAPI's handler the second


def test_the_render_route_is_the_lean_one(tmp_path):
    app = create_app(make_settings(tmp_path), pool=RecordingPool())  # type: ignore[arg-type]
    route = next(r for r in app.routes if getattr(r, "path", "") == "/api/render")
    assert isinstance(route, routes.render.LeanRenderRoute)
