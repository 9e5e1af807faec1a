"""A catch-all fuzz test: schemathesis over every operation of /openapi.json, through the real
worker, with a fixed seed, positive and negative cases. No answer may be a 5xx other than the
documented 503 and 504, every status must be one the operation documents, and every body must
match its documented schema and content type."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest
import schemathesis
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, seed, settings
from schemathesis import GenerationMode
from schemathesis.specs.openapi.checks import (
    content_type_conformance,
    response_schema_conformance,
    status_code_conformance,
)

from server.api.app import create_app
from server.config import Settings

from .conftest import make_settings
from .helpers import TOKEN

BASE_URL = "http://127.0.0.1:8000"
TINY = 64
TARGETS = ("final", "color", "normal", "depth")
# About 1,100 cases in all (9 operations with inputs x 2 modes x 60, and one case each for the
# 8 without): about 50 s on this 2-core machine (120 each took 106 s, the suite's largest file;
# the seed is fixed, so the cases are the same on every run).
EXAMPLES = {GenerationMode.POSITIVE: 60, GenerationMode.NEGATIVE: 60}
CHECKS = [status_code_conformance, content_type_conformance, response_schema_conformance]


def cases() -> list[tuple[str, str, GenerationMode]]:
    """Every documented operation, read from the same OpenAPI the app serves: positive cases for
    each, negative ones where there is an input to get wrong."""
    doc = create_app(Settings()).openapi()
    return [
        (method.upper(), path, mode)
        for path, ops in doc["paths"].items()
        for method, op in ops.items()
        for mode in EXAMPLES
        if mode == GenerationMode.POSITIVE or op.get("parameters") or op.get("requestBody")
    ]


@pytest.fixture(scope="module")
def fuzz_client(tmp_path_factory: pytest.TempPathFactory) -> Iterator[TestClient]:
    # Small images keep each render cheap: a size past 64 is refused before it reaches the worker.
    app = create_app(make_settings(tmp_path_factory.mktemp("fuzz"), max_size=TINY))
    with TestClient(app, base_url=BASE_URL, headers=TOKEN, raise_server_exceptions=False) as client:
        yield client


@pytest.fixture(scope="module")
def api_schema(fuzz_client: TestClient):
    return schemathesis.openapi.from_dict(fuzz_client.get("/openapi.json").json())


def tame(case: Any) -> Any:
    """A positive render kept cheap, so that it reaches the worker instead of a 422: at most
    64 x 64 pixels, a built-in at low detail, a target that exists."""
    body = case.body
    if isinstance(body, dict):
        size = body.get("size", [TINY, TINY])  # the default, 512 x 512, is past the limit
        if isinstance(size, list) and len(size) == 2 and all(isinstance(v, int) for v in size):
            body["size"] = [min(v, TINY) for v in size]
        mesh = (
            (body.get("scene") or {}).get("mesh") if isinstance(body.get("scene"), dict) else None
        )
        if isinstance(mesh, dict) and isinstance(mesh.get("detail"), int):
            mesh["detail"] = min(mesh["detail"], 24)
    query = case.query
    if isinstance(query, dict) and query.get("target") not in (None, *TARGETS):
        query["target"] = TARGETS[len(str(query["target"])) % len(TARGETS)]
    return case


def send(client: TestClient, case: Any):
    kwargs = case.as_transport_kwargs(base_url=BASE_URL)
    body: dict[str, Any] = {}
    if "json" in kwargs:
        body["json"] = kwargs["json"]
    elif kwargs.get("data") is not None:
        data = kwargs["data"]
        body["content"] = data.encode() if isinstance(data, str) else data
    return client.request(
        kwargs["method"],
        kwargs["url"],
        params=kwargs.get("params"),
        headers=kwargs.get("headers"),
        **body,
    )


@pytest.mark.parametrize(("method", "path", "mode"), cases())
def test_no_server_error_and_the_openapi_is_true(fuzz_client, api_schema, method, path, mode):
    operation = api_schema[path][method]
    # Positive cases carry the token (a generated one only ever gets 403); negative ones do not.
    token = (
        {"X-Toonlab-Token": TOKEN["X-Toonlab-Token"]} if mode == GenerationMode.POSITIVE else None
    )
    strategy = operation.as_strategy(generation_mode=mode, headers=token)
    if mode == GenerationMode.POSITIVE and path == "/api/render":
        strategy = strategy.map(tame)

    @seed(7)
    @settings(
        max_examples=EXAMPLES[mode],
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=list(HealthCheck),
    )
    @given(case=strategy)
    def check(case: Any) -> None:
        response = send(fuzz_client, case)
        status = response.status_code
        assert status < 500 or status in (503, 504), f"{case.formatted_path}: {response.text[:500]}"
        case.validate_response(response, checks=CHECKS)

    check()
