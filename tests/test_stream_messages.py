"""Whatever a page sends on the stream, the session goes on: each unusable message gets the
stream's error frame, and the next valid state still gets its frame. A seeded fuzzer sends
random JSON values of every kind and states with a wrong value in each field."""

from __future__ import annotations

import json
import random
from collections.abc import Iterator
from typing import Any

import pytest
from fastapi.testclient import TestClient

from .streamutil import ERROR_FIELDS, ORIGIN, URL, next_message, receive_frame, state, stream_app

FIVE_THOUSAND_DIGITS = "9" * 5000


@pytest.fixture(scope="module")
def stream_client(tmp_path_factory) -> Iterator[TestClient]:
    with stream_app(tmp_path_factory.mktemp("stream-messages")) as c:
        yield c


class Raw:
    """JSON text to put into a message as it is: what json.dumps cannot or will not write
    (integers past Python's digit limit, NaN, nesting deeper than it recurses)."""

    def __init__(self, text: str) -> None:
        self.text = text


def dump(value: Any) -> str:
    if isinstance(value, Raw):
        return value.text
    if isinstance(value, dict):
        return "{" + ",".join(f"{json.dumps(k)}:{dump(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list):
        return "[" + ",".join(dump(v) for v in value) + "]"
    return json.dumps(value)


def state_text(seq: int, **replace: Any) -> str:
    return dump({**state(seq), **replace})


MALFORMED = [
    "[1]",
    "1",
    '"x"',
    "null",
    "true",
    "[]",
    "1.5",
    "",
    "   ",
    "NaN",
    "-Infinity",
    "1e999",
    "{",
    "\x00",
    FIVE_THOUSAND_DIGITS,
    "[" * 100_000 + "]" * 100_000,
    # States that cannot be parsed, so their seq cannot be read either.
    state_text(1, preset=Raw('{"size": [' + FIVE_THOUSAND_DIGITS + ", 48]}")),
    state_text(1, time=Raw(FIVE_THOUSAND_DIGITS)),
    '{"type": "state", "seq": ' + FIVE_THOUSAND_DIGITS + "}",
    state_text(1, time=Raw("NaN")),
    state_text(1, time=Raw("1e400")),
    state_text(1, preset=Raw("[" * 5000 + "]" * 5000)),
]


def assert_error(message: dict, seq: Any, text: str) -> None:
    assert message["type"] == "error", (text[:80], message)
    assert set(message) == ERROR_FIELDS, message
    assert message["seq"] == seq, (text[:80], message)
    # Never a 500: what a page sends is a 4xx, or the documented 503/504 of the worker.
    assert 400 <= message["status"] < 500 or message["status"] in (503, 504), (text[:80], message)


def test_each_malformed_message_gets_an_error_frame_and_the_session_goes_on(stream_client):
    with stream_client.websocket_connect(URL, headers=ORIGIN) as ws:
        ws.receive_text()  # hello
        for text in MALFORMED:
            ws.send_text(text)
            err = next_message(ws)
            assert_error(err, None, text)
            assert err["status"] == 400 and isinstance(err["detail"], str)
            assert len(err["detail"]) < 300  # the message is not echoed whole
        ws.send_text(json.dumps(state(7)))
        meta, _ = receive_frame(ws)
        assert meta["seq"] == 7


def test_a_number_past_the_digit_limit_is_named_as_such(stream_client):
    with stream_client.websocket_connect(URL, headers=ORIGIN) as ws:
        ws.receive_text()
        ws.send_text(state_text(1, time=Raw(FIVE_THOUSAND_DIGITS)))
        err = next_message(ws)
        assert "more than 4300 digits" in err["detail"]
        ws.send_text(json.dumps([1]))
        assert "not an array" in next_message(ws)["detail"]


def test_each_state_field_of_the_wrong_type_is_a_422_naming_it(stream_client):
    with stream_client.websocket_connect(URL, headers=ORIGIN) as ws:
        ws.receive_text()
        for seq, (field, value) in enumerate(
            [("target", 1), ("target", ["final"]), ("time", "1"), ("time", True), ("time", -1)]
            + [("time", [0]), ("draft", "yes"), ("draft", 1), ("preset", [1]), ("preset", "x")],
            start=1,
        ):
            ws.send_text(json.dumps({**state(seq), field: value}))
            err = next_message(ws)
            assert_error(err, seq, field)
            assert err["status"] == 422 and err["detail"][0]["loc"][0] == field, (field, err)
        ws.send_text(json.dumps({**state(99), "target": None, "time": None, "draft": None}))
        meta, _ = receive_frame(ws)  # null is the default, as if the field were left out
        assert (meta["seq"], meta["target"], meta["time"], meta["draft"]) == (99, "final", 0, False)


# -- the fuzzer ------------------------------------------------------------------------------

STRINGS = ["", "x", "final", "normal", "state", "ack", "#fff", "builtin:sphere", "\x00", "\n"]
STRINGS += ["é", "cel/cel.frag", "../../etc/passwd", "a" * 5000, "{}", "1e309"]


def random_value(rng: random.Random, depth: int = 0) -> Any:
    """A JSON value of any kind, numbers at their edges, containers nested or deep."""
    kinds = ["null", "bool", "int", "float", "edge", "str"]
    if depth < 3:
        kinds += ["list", "dict"]
    kind = rng.choice(kinds + ["deep", "big"])
    if kind == "null":
        return None
    if kind == "bool":
        return rng.random() < 0.5
    if kind == "int":
        return rng.choice([0, 1, -1, 2, 3, 7, 255, 256, 4096, 2**31, -(2**63), 10**18])
    if kind == "float":
        return rng.choice([0.5, -0.0, 1e-300, 5e-324, 1e308, -1e308, 3.14159, 1e6 + 1])
    if kind == "edge":  # numbers json.dumps will not write
        return Raw(rng.choice(["NaN", "Infinity", "-Infinity", "1e309", "-1e999", "1e-999"]))
    if kind == "big":  # integers around Python's 4300-digit limit
        return Raw(rng.choice(["-", ""]) + "1" * rng.choice([19, 400, 4299, 4300, 4301, 5000]))
    if kind == "str":
        return rng.choice(STRINGS)
    if kind == "deep":
        n = rng.choice([50, 500, 990, 1000, 3000, 20_000])
        return Raw(rng.choice(["[" * n + "]" * n, '{"a":' * n + "1" + "}" * n]))
    if kind == "list":
        return [random_value(rng, depth + 1) for _ in range(rng.randint(0, 4))]
    keys = ["type", "seq", "preset", "size", "x", ""]
    return {rng.choice(keys): random_value(rng, depth + 1) for _ in range(rng.randint(0, 4))}


def paths(value: Any, prefix: tuple = ()) -> Iterator[tuple]:
    """Every place in a JSON document, container or leaf."""
    yield prefix
    if isinstance(value, dict):
        for k, v in value.items():
            yield from paths(v, (*prefix, k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from paths(v, (*prefix, i))


def replaced(doc: Any, path: tuple, value: Any) -> Any:
    if not path:
        return value
    head, rest = path[0], path[1:]
    if isinstance(doc, dict):
        return {**doc, head: replaced(doc[head], rest, value)}
    return [replaced(v, rest, value) if i == head else v for i, v in enumerate(doc)]


# One value of each JSON type: for each field, every one but its own type is a wrong type.
ONE_OF_EACH = [None, True, 3, 0.25, "x", [1], {"x": 1}]


def same_json_type(a: Any, b: Any) -> bool:
    def kind(v: Any) -> str:
        return (
            "number" if isinstance(v, int | float) and not isinstance(v, bool) else type(v).__name__
        )

    return kind(a) == kind(b)


def fuzz_cases(rng: random.Random) -> Iterator[Any]:
    """Messages (Python values, Raw text inside): wrong types for every field of a state, a
    random value in a random field, and random whole messages. A seq is never Raw text: one
    that parses as an int could not be told from one that does not."""
    for message in _fuzz_cases(rng):
        if isinstance(message, dict) and isinstance(message.get("seq"), Raw):
            message = {**message, "seq": None}
        yield message


def _fuzz_cases(rng: random.Random) -> Iterator[Any]:
    base = state(0)
    for path in paths(base):
        if path in ((), ("seq",)):
            continue  # the whole message and its seq: covered below and by test_stream
        here = base
        for key in path:
            here = here[key]
        for value in ONE_OF_EACH:
            if not same_json_type(value, here):
                yield replaced(base, path, value)
    every = [p for p in paths(base) if p]
    for _ in range(150):
        yield replaced(base, rng.choice(every), random_value(rng))
    for _ in range(150):
        yield random_value(rng)
    fields = ["seq", "preset", "target", "time", "draft", "frame"]
    for _ in range(100):  # a state or an ack whose own fields are random
        kind = rng.choice(["state", "ack"])
        chosen = rng.sample(fields, rng.randint(1, len(fields)))
        yield {"type": kind, **{field: random_value(rng) for field in chosen}}


def has_raw(value: Any) -> bool:
    if isinstance(value, Raw):
        return True
    if isinstance(value, dict):
        return any(has_raw(v) for v in value.values())
    if isinstance(value, list):
        return any(has_raw(v) for v in value)
    return False


def read_answer(ws) -> dict:  # noqa: ANN001
    """The next frame or error; a frame's PNG is read and the frame acked, as a page does."""
    message = next_message(ws)
    if message["type"] == "frame":
        ws.receive_bytes()
        ws.send_text(json.dumps({"type": "ack", "seq": message["seq"], "frame": message["frame"]}))
    return message


def test_fuzzed_messages_never_end_the_session_nor_give_a_500(stream_client):
    """After each message a probe (an unknown type, answered at once by the receive loop)
    marks where that message's immediate answers end; a state's frame or error may come
    after it (rendering takes a while). Python values are known to parse; a message with Raw
    text in it may not, and then its answer is a 400 with no seq."""
    rng = random.Random(20261213)
    answered = frames = 0
    with stream_client.websocket_connect(URL, headers=ORIGIN) as ws:
        ws.receive_text()
        for n, message in enumerate(fuzz_cases(rng), start=1):
            kind = message.get("type") if isinstance(message, dict) else None
            is_state = kind == "state" and isinstance(message.get("seq"), int)
            if is_state and not isinstance(message["seq"], bool):
                message = {**message, "seq": n}  # to match the answer to its state
            else:
                is_state = False
            text = dump(message)
            probe = -(10**9) - n
            ws.send_text(text)
            ws.send_text(json.dumps({"type": "probe", "seq": probe}))
            answers = []
            while (answer := read_answer(ws)).get("seq") != probe:
                answers.append(answer)
            if is_state and not answers:
                answers.append(read_answer(ws))
            if has_raw(message):
                assert len(answers) == 1 if is_state else len(answers) <= 1, (text[:200], answers)
            else:
                assert len(answers) == (0 if kind == "ack" else 1), (text[:200], answers)
            for answer in answers:
                answered += 1
                if answer["type"] == "frame":
                    assert is_state and answer["seq"] == n, (text[:200], answer)
                    frames += 1
                else:
                    expected = n if is_state else None
                    if kind not in ("state", "ack") and _int_seq(message):
                        expected = message["seq"]  # an unknown type: its seq is echoed
                    if answer["seq"] is None and has_raw(message):
                        expected = None  # it did not parse: no seq to read
                    assert_error(answer, expected, text)
        ws.send_text(json.dumps(state(10**6)))
        meta, _ = receive_frame(ws)
        assert meta["seq"] == 10**6
    # The fuzzer reached both the refusals and the renders.
    assert answered > 500 and frames > 10, (answered, frames)


def _int_seq(message: Any) -> bool:
    if not isinstance(message, dict):
        return False
    seq = message.get("seq")
    return isinstance(seq, int) and not isinstance(seq, bool)
