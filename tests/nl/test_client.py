"""The OpenAI-compatible client against a loopback server, JSON extraction, and cassettes."""

from __future__ import annotations

import json
import time

import pytest
from nl_fakes import Reply

from hltl_env.nl.client import (
    Cassette,
    CassetteLLM,
    CassetteMiss,
    ChatRequest,
    LLMError,
    OpenAIChat,
    ScriptedLLM,
    extract_json,
)

REQ = ChatRequest("relations", "Task_1", ({"role": "user", "content": "relate please"},),
                  {"type": "object", "properties": {}, "required": [],
                   "additionalProperties": False}, "relations")


def test_structured_output_is_requested_with_the_schema(fake_server):
    srv = fake_server(lambda body: Reply('{"ok": true}'))
    llm = OpenAIChat("m", srv.url, api_key="dummy", max_retries=0)
    assert llm.complete(REQ) == '{"ok": true}'
    rf = srv.requests[0]["response_format"]
    assert rf["type"] == "json_schema" and rf["json_schema"]["name"] == "relations"
    assert rf["json_schema"]["schema"] == REQ.schema


def test_falls_back_to_plain_json_when_schema_is_rejected(fake_server):
    def respond(body):
        if "response_format" in body:
            return Reply(status=400, error="response_format json_schema is not supported")
        return Reply('Sure:\n```json\n{"ok": 1}\n```')

    srv = fake_server(respond)
    llm = OpenAIChat("m", srv.url, api_key="dummy", max_retries=0)
    assert extract_json(llm.complete(REQ)) == {"ok": 1}
    assert llm.structured is False
    llm.complete(REQ)                      # later calls do not try the schema again
    assert ["response_format" in b for b in srv.requests] == [True, False, False]


@pytest.mark.parametrize("status", [429, 500, 503])
def test_429_and_5xx_are_retried(fake_server, status):
    def respond(body):
        if len(srv.requests) <= 2:
            return Reply(status=status, headers={"retry-after-ms": "5"}, error="busy")
        return Reply('{"ok": 2}')

    srv = fake_server(respond)
    llm = OpenAIChat("m", srv.url, api_key="dummy", max_retries=3)
    assert llm.complete(REQ) == '{"ok": 2}'
    assert len(srv.requests) == 3


def test_retries_exhausted_is_a_clear_error(fake_server):
    srv = fake_server(lambda body: Reply(status=500, headers={"retry-after-ms": "1"},
                                         error="overloaded"))
    llm = OpenAIChat("m", srv.url, api_key="dummy", max_retries=2)
    with pytest.raises(LLMError, match=r"relations Task_1 .*HTTP 500 after 0.\d s, 3 attempts: overloaded"):
        llm.complete(REQ)
    assert len(srv.requests) == 3


def test_timeout_is_reported(fake_server):
    srv = fake_server(lambda body: Reply('{"late": 1}', delay=1.0))
    llm = OpenAIChat("m", srv.url, api_key="dummy", timeout=0.2, max_retries=0)
    with pytest.raises(LLMError, match=r"no answer within the 0.2 s deadline"):
        llm.complete(REQ)


def test_one_deadline_covers_the_retries(fake_server):
    srv = fake_server(lambda body: Reply('{"late": 1}', delay=0.6))
    llm = OpenAIChat("m", srv.url, api_key="dummy", timeout=0.3, max_retries=5)
    t0 = time.monotonic()
    with pytest.raises(LLMError, match=r"no answer within the 0.3 s deadline \(waited \d+\.\d s"):
        llm.complete(REQ)
    assert time.monotonic() - t0 < 1.2 and len(srv.requests) == 1       # not retried 5 times


def test_retries_stop_at_the_deadline(fake_server):
    srv = fake_server(lambda body: Reply(status=503, headers={"retry-after": "0.2"}, error="busy"))
    llm = OpenAIChat("m", srv.url, api_key="dummy", timeout=0.5, max_retries=10)
    t0 = time.monotonic()
    with pytest.raises(LLMError, match=r"HTTP 503 after 0.\d s, \d attempts: busy"):
        llm.complete(REQ)
    assert time.monotonic() - t0 < 1.5 and 2 <= len(srv.requests) <= 3


@pytest.mark.parametrize("raw", [b"{not json", b"<html>502 Bad Gateway</html>", b'{"choices": 3}'])
def test_malformed_body_is_one_line(fake_server, raw):
    srv = fake_server(lambda body: Reply(raw=raw))
    llm = OpenAIChat("m", srv.url, api_key="dummy", max_retries=0)
    with pytest.raises(LLMError, match=r"relations Task_1 .*reply is not a chat completion") as e:
        llm.complete(REQ)
    assert "\n" not in str(e.value)


def test_unreachable_server_is_reported():
    llm = OpenAIChat("m", "http://127.0.0.1:9/v1", api_key="dummy", max_retries=0, timeout=2)
    with pytest.raises(LLMError, match="cannot connect"):
        llm.complete(REQ)


@pytest.mark.parametrize("text, value", [
    ('{"a": 1}', {"a": 1}),
    ('Here it is:\n```json\n{"a": [1, 2]}\n```\nDone.', {"a": [1, 2]}),
    ('Answer: {"a": "x}y", "b": {"c": 2}} thanks', {"a": "x}y", "b": {"c": 2}}),
])
def test_extract_json(text, value):
    assert extract_json(text) == value


def test_extract_json_rejects_prose():
    with pytest.raises(ValueError, match="no JSON object"):
        extract_json("I think Task_1.1 comes first.")


def test_cassette_records_and_replays(tmp_path):
    path = tmp_path / "c.json"
    inner = ScriptedLLM({("relations", "Task_1"): '{"x": 1}'}, model="m1")
    rec = CassetteLLM(Cassette(path), "record", inner, source="unit test")
    assert rec.complete(REQ) == '{"x": 1}'
    saved = json.loads(path.read_text())
    assert saved["model"] == "m1" and saved["exchanges"][0]["source"] == "unit test"
    rep = CassetteLLM(Cassette.load(path), "replay")
    assert rep.complete(REQ) == '{"x": 1}'
    assert len(inner.calls) == 1


def test_replay_miss_names_stage_and_prompt(tmp_path):
    path = tmp_path / "c.json"
    Cassette(path, "m1").save()
    rep = CassetteLLM(Cassette.load(path), "replay")
    other = ChatRequest("grounding", "Task_1.2", ({"role": "user", "content": "Write each leaf"},))
    with pytest.raises(CassetteMiss, match=r"stage 'grounding', Task_1.2(.|\n)*Write each leaf"):
        rep.complete(other)


def test_cassette_key_depends_on_model_messages_and_schema():
    k = REQ.key("m")
    assert k != REQ.key("n")
    assert k != ChatRequest(REQ.stage, REQ.target, REQ.messages, None).key("m")
    assert k == ChatRequest("other", "labels", REQ.messages, REQ.schema).key("m")


# ---- wire-level deadline, odd headers and bodies (fuzz round 2) ---------------------------------

@pytest.mark.parametrize("value", ["-1", "nan", "inf", "-inf", "abc", "", "1e400",
                                   "Wed, 21 Oct 2015 07:28:00 GMT"])
def test_a_bad_retry_after_falls_back_to_the_backoff(fake_server, value):
    def respond(body):
        if len(srv.requests) == 1:
            return Reply(status=429, headers={"retry-after": value}, error="slow down")
        return Reply('{"ok": 3}')

    srv = fake_server(respond)
    llm = OpenAIChat("m", srv.url, api_key="dummy", max_retries=1, timeout=10)
    assert llm.complete(REQ) == '{"ok": 3}'
    assert len(srv.requests) == 2


def _completion(content) -> bytes:
    return json.dumps({"id": "x", "object": "chat.completion", "created": 0, "model": "m",
                       "choices": [{"index": 0, "finish_reason": "stop",
                                    "message": {"role": "assistant", "content": content}}]}
                      ).encode()


def test_content_parts_are_joined(fake_server):
    parts = [{"type": "text", "text": '{"ok": '}, {"type": "image_url", "image_url": {}},
             {"type": "text", "text": "4}"}]
    srv = fake_server(lambda body: Reply(raw=_completion(parts)))
    assert OpenAIChat("m", srv.url, api_key="d", max_retries=0).complete(REQ) == '{"ok": 4}'


@pytest.mark.parametrize("raw, message", [
    (_completion(5), "content is an integer|content is int"),
    (_completion([{"type": "image_url"}]), "no text part"),
    (_completion(None), "no message content"),
    (json.dumps({"choices": {"0": {"message": {"content": "x"}}}}).encode(), "no 'choices' list"),
    (json.dumps({"choices": []}).encode(), "no 'choices' list"),
    (json.dumps({"choices": [5]}).encode(), "no message content"),
])
def test_a_reply_without_text_is_one_llm_error(fake_server, raw, message):
    srv = fake_server(lambda body: Reply(raw=raw))
    with pytest.raises(LLMError, match=message) as e:
        OpenAIChat("m", srv.url, api_key="d", max_retries=0).complete(REQ)
    assert "\n" not in str(e.value)


class _Drip:
    """A server that sends its reply one byte at a time, headers or body (counts the bytes)."""

    def __init__(self, headers: bool):
        import socket
        import threading

        self.sent = 0
        self.sock = socket.create_server(("127.0.0.1", 0))
        body = _completion('{"ok": 5}')
        head = (f"HTTP/1.1 200 OK\r\ncontent-type: application/json\r\n"
                f"content-length: {len(body)}\r\n\r\n").encode()
        self.total = len(head) + len(body)

        def serve():
            conn, _ = self.sock.accept()
            conn.recv(65536)
            if not headers:
                conn.sendall(head)
                self.sent += len(head)
            try:
                for b in (head if headers else b"") + body:
                    conn.sendall(bytes([b]))
                    self.sent += 1
                    time.sleep(0.05)
            except OSError:
                pass
            conn.close()

        threading.Thread(target=serve, daemon=True).start()
        self.url = f"http://127.0.0.1:{self.sock.getsockname()[1]}/v1"


@pytest.mark.parametrize("headers", [True, False], ids=["headers", "body"])
def test_a_dripping_server_is_cut_at_the_deadline(headers):
    srv = _Drip(headers)
    llm = OpenAIChat("m", srv.url, api_key="d", timeout=0.5, max_retries=0)
    with pytest.raises(LLMError, match=r"no answer within the 0.5 s deadline"):
        llm.complete(REQ)
    # the per-read timeout alone would wait for all of it (each byte comes within 0.05 s)
    assert srv.sent < srv.total / 2


def test_any_reply_body_is_text_or_one_llm_error(fake_server):
    """Random JSON (and random bytes) as the server's reply body: complete() returns a string
    or raises LLMError, never AttributeError / KeyError / TypeError from the SDK's objects."""
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st

    leaf = st.none() | st.booleans() | st.integers() | st.text(max_size=5)
    value = st.recursive(leaf, lambda k: st.lists(k, max_size=3)
                         | st.dictionaries(st.sampled_from(["choices", "message", "content",
                                                            "text", "type", "0", "x"]), k,
                                           max_size=3), max_leaves=12)
    body = st.one_of(
        value.map(lambda v: json.dumps(v).encode()),
        st.binary(max_size=40),
        st.builds(lambda c: _completion(c), value),
        st.builds(lambda ch: json.dumps({"choices": ch}).encode(), value))
    box: dict[str, bytes] = {}
    srv = fake_server(lambda req: Reply(raw=box["raw"]))
    llm = OpenAIChat("m", srv.url, api_key="d", max_retries=0, timeout=5)

    @settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
    @given(body)
    def check(raw):
        box["raw"] = raw
        try:
            assert isinstance(llm.complete(REQ), str)
        except LLMError as e:
            assert "\n" not in str(e)

    check()


def test_a_connection_closed_mid_body_is_not_called_unreachable():
    import socket
    import threading

    sock = socket.create_server(("127.0.0.1", 0))
    body = _completion("x")

    def serve():
        conn, _ = sock.accept()
        conn.recv(65536)
        conn.sendall(f"HTTP/1.1 200 OK\r\ncontent-length: {len(body) + 50}\r\n\r\n".encode()
                     + body[:20])
        conn.shutdown(socket.SHUT_RDWR)
        conn.close()

    threading.Thread(target=serve, daemon=True).start()
    llm = OpenAIChat("m", f"http://127.0.0.1:{sock.getsockname()[1]}/v1", api_key="d",
                     max_retries=0, timeout=5)
    with pytest.raises(LLMError, match="the connection broke during the exchange") as e:
        llm.complete(REQ)
    assert "cannot connect" not in str(e.value)
