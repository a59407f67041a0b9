"""Talking to an LLM: any OpenAI-compatible chat endpoint, and cassettes for offline replay.

:class:`OpenAIChat` uses the ``openai`` SDK against any ``base_url`` (OpenAI, vLLM, Ollama,
llama.cpp server); the key comes from ``OPENAI_API_KEY`` (local servers accept any string). It asks
for JSON-schema structured output (``response_format={"type": "json_schema", ...}``) and, when a
server rejects that, falls back to plain text and parses the JSON out of the answer. ``timeout`` is
one deadline for the whole call, retries included: the SDK's own retries are off, and this client
retries 429, 5xx and dropped connections itself (honouring a sane ``Retry-After``, backing off
exponentially) only while the deadline allows. The deadline holds on the wire too: every connect,
read and write of the HTTP connection waits at most until it (``_DeadlineBackend``), so a server
that drips its headers or body a byte at a time is cut at the deadline, not at the SDK's
per-read timeout. Every failure -- timeout, refused connection, an HTTP error, a body that is not
a chat completion (no ``choices`` list, content that is not text) -- is one :class:`LLMError`
line that names the stage and the time really spent. ``message.content`` given as a list of
content parts (``[{"type": "text", "text": ...}]``, as some servers send) is read as the join of
its text parts.

A :class:`Cassette` stores exchanges keyed by a hash of the request (model + messages + schema).
``CassetteLLM(cassette, "replay")`` answers from it and fails loudly on a miss, naming the stage and
showing the start of the prompt; ``CassetteLLM(cassette, "record", inner)`` forwards to ``inner``
and saves every exchange.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import os
import re
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from hltl_env import schema
from hltl_env.errors import TranslationError
from hltl_env.files import write_text_atomic


class LLMError(TranslationError):
    """The endpoint could not be reached, timed out, or refused the request."""


class CassetteMiss(TranslationError):
    """A replayed request that the cassette does not hold."""


class CassetteError(TranslationError):
    """A cassette file that cannot be read or does not follow the cassette format."""


@dataclass(frozen=True)
class ChatRequest:
    """One call: which stage and target it serves, the messages, and the answer's JSON schema
    (``None``: free text)."""

    stage: str
    target: str
    messages: tuple[dict[str, str], ...]
    schema: dict | None = None
    schema_name: str = "answer"

    def key(self, model: str) -> str:
        blob = json.dumps({"model": model, "messages": list(self.messages), "schema": self.schema},
                          sort_keys=True, ensure_ascii=False)
        return hashlib.sha256(blob.encode()).hexdigest()[:32]

    @property
    def prompt_head(self) -> str:
        last = next((m["content"] for m in reversed(self.messages) if m["role"] == "user"), "")
        return last if len(last) <= 420 else f"{last[:240]} [...] {last[-160:]}"


class LLM(Protocol):
    """What the pipeline needs from a model: a name and one blocking chat call."""

    model: str

    def complete(self, request: ChatRequest) -> str: ...


def extract_json(text: str) -> Any:
    """The JSON value in a model's answer: the whole text, a ```json fence, or the first balanced
    ``{...}``. Raises ``ValueError`` (with the parser's reason) if there is none."""
    text = text.strip()
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        first_error = e
    for m in re.finditer(r"```(?:json)?\s*\n(.*?)```", text, re.DOTALL):
        try:
            return json.loads(m.group(1))
        except json.JSONDecodeError:
            continue
    start = text.find("{")
    while start != -1:
        depth, in_str, esc = 0, False, False
        for i in range(start, len(text)):
            ch = text[i]
            if in_str:
                esc = ch == "\\" and not esc
                if ch == '"' and not esc:
                    in_str = False
                continue
            if ch == '"':
                in_str = True
            elif ch == "{":
                depth += 1
            elif ch == "}":
                depth -= 1
                if depth == 0:
                    try:
                        return json.loads(text[start:i + 1])
                    except json.JSONDecodeError:
                        break
        start = text.find("{", start + 1)
    raise ValueError(f"no JSON object found ({first_error.msg} at line {first_error.lineno}, "
                     f"column {first_error.colno})")


class OpenAIChat:
    """An OpenAI-compatible chat endpoint through the ``openai`` SDK.

    ``timeout`` bounds a whole :meth:`complete` call (all attempts); ``max_retries`` is how many
    times a 429/5xx/dropped connection is tried again within it. ``structured``: ``True``
    always sends the JSON schema, ``False`` never, ``None`` (default) sends it and stops after
    the first time the server rejects it.
    """

    def __init__(self, model: str, base_url: str | None = None, api_key: str | None = None, *,
                 timeout: float = 120.0, max_retries: int = 3, temperature: float | None = 0.0,
                 structured: bool | None = None):
        import openai

        self.model = model
        self.base_url = base_url
        self.timeout = timeout
        self.max_retries = max_retries
        self.temperature = temperature
        self.structured = structured
        self._openai = openai
        self._backend = _DeadlineBackend()
        # max_retries=0: the SDK would otherwise retry on its own, past our deadline.
        self._client = openai.OpenAI(
            base_url=base_url, api_key=api_key or os.environ.get("OPENAI_API_KEY") or "not-needed",
            timeout=timeout, max_retries=0, http_client=_http_client(self._backend, timeout))

    def _call(self, request: ChatRequest, schema: bool, seconds: float) -> str:
        kwargs: dict[str, Any] = {"model": self.model, "messages": list(request.messages)}
        if self.temperature is not None:
            kwargs["temperature"] = self.temperature
        if schema and request.schema is not None:
            kwargs["response_format"] = {"type": "json_schema", "json_schema": {
                "name": request.schema_name, "schema": request.schema, "strict": True}}
        client = self._client.with_options(timeout=max(seconds, 0.001), max_retries=0)
        self._backend.deadline.at = time.monotonic() + max(seconds, 0.0)
        try:
            resp = client.chat.completions.create(**kwargs)
        finally:
            self._backend.deadline.at = None
        choices = _field(resp, "choices")
        if not isinstance(choices, list) or not choices:
            raise LLMError(f"{self._where(request)}: the server's reply is not a chat "
                           f"completion (no 'choices' list; got {_kind(choices)})")
        return message_text(_field(_field(choices[0], "message"), "content"),
                            self._where(request))

    def _where(self, request: ChatRequest) -> str:
        return f"{request.stage} {request.target} ({self.model} at {self.base_url or 'api.openai.com'})"

    def complete(self, request: ChatRequest) -> str:
        oa = self._openai
        start = time.monotonic()
        deadline = start + self.timeout
        attempt = 0

        def spent() -> str:
            tries = f", {attempt} attempts" if attempt > 1 else ""
            return f"{time.monotonic() - start:.1f} s{tries}"

        while True:
            attempt += 1
            use_schema = request.schema is not None and self.structured is not False
            try:
                try:
                    return self._call(request, use_schema, deadline - time.monotonic())
                except (oa.BadRequestError, oa.UnprocessableEntityError):
                    if not use_schema or self.structured is True:
                        raise
                    # The server does not do JSON-schema output: ask in words, parse the text.
                    self.structured = False
                    return self._call(request, False, deadline - time.monotonic())
            except oa.APITimeoutError:
                raise LLMError(f"{self._where(request)}: no answer within the {self.timeout:g} s "
                               f"deadline (waited {spent()}; raise --timeout, or check that the "
                               "server is up)") from None
            except (oa.APIConnectionError, oa.APIStatusError) as e:
                status = getattr(e, "status_code", None)
                retryable = status is None or status == 429 or status >= 500
                wait = _retry_after(e, attempt)
                if retryable and attempt <= self.max_retries and \
                        time.monotonic() + wait < deadline:
                    time.sleep(wait)
                    continue
                if status is None:
                    raise LLMError(f"{self._where(request)}: {_connection_failure(e)} "
                                   f"(after {spent()})") from None
                body = e.body.get("message") if isinstance(e.body, dict) else None
                again = f" after {spent()}" if retryable and attempt > 1 else ""
                raise LLMError(f"{self._where(request)}: HTTP {status}{again}: "
                               f"{_short(body or e.message)}") from None
            except (oa.APIResponseValidationError, ValueError, TypeError, AttributeError) as e:
                # json.JSONDecodeError is a ValueError: a body that is not a chat completion.
                raise LLMError(f"{self._where(request)}: the server's reply is not a chat "
                               f"completion ({type(e).__name__}: {_short(e, 120)}; after "
                               f"{spent()})") from None
            except oa.APIError as e:                 # anything else the SDK raises
                raise LLMError(f"{self._where(request)}: {type(e).__name__}: {_short(e, 200)} "
                               f"(after {spent()})") from None


def _retry_after(error: Any, attempt: int) -> float:
    """Seconds to wait before trying again: the server's Retry-After (seconds, at most 60), else
    0.5 s doubling. A negative, non-finite or unreadable value (an HTTP date, garbage) is
    ignored: it cannot make the client sleep a negative time or forever."""
    headers = getattr(getattr(error, "response", None), "headers", None) or {}
    for key, scale in (("retry-after-ms", 0.001), ("retry-after", 1.0)):
        try:
            wait = float(headers[key]) * scale
        except (KeyError, TypeError, ValueError, AttributeError):
            continue
        if math.isfinite(wait) and wait >= 0:
            return min(wait, 60.0)
    return min(0.5 * 2 ** (attempt - 1), 8.0)


def _connection_failure(error: BaseException) -> str:
    """What went wrong with the connection, from the transport error under the SDK's: a refused
    or unreachable server ("cannot connect"), or a connection that broke while the reply was
    read (a server that closed it mid-body)."""
    cause: BaseException | None = error
    seen = 0
    while cause is not None and seen < 10:
        name = type(cause).__name__
        if name in ("ConnectError", "ConnectTimeout"):
            return f"cannot connect: {_short(cause)}"
        if name in ("RemoteProtocolError", "ReadError", "WriteError"):
            return f"the connection broke during the exchange: {_short(cause)}"
        cause, seen = cause.__cause__ or cause.__context__, seen + 1
    return f"cannot connect: {_short(error)}"


def _field(obj: Any, name: str) -> Any:
    """``obj.name`` or ``obj[name]``: the SDK builds its reply objects without validating them,
    so a malformed body leaves plain dicts (or anything else) where objects were expected."""
    if isinstance(obj, dict):
        return obj.get(name)
    return getattr(obj, name, None)


def _kind(value: Any) -> str:
    return {dict: "an object", list: "a list", str: "a string", type(None): "nothing"}.get(
        type(value), f"{type(value).__name__} {_short(repr(value), 40)}")


def message_text(content: Any, where: str) -> str:
    """A chat message's content as text: a string, or a list of content parts whose ``text``
    parts are joined (image or refusal parts are skipped); anything else is an ``LLMError``."""
    if isinstance(content, str):
        return content
    if isinstance(content, list):
        texts = [_field(part, "text") for part in content
                 if _field(part, "type") in ("text", "output_text", None)]
        texts = [t for t in texts if isinstance(t, str)]
        if texts:
            return "".join(texts)
        raise LLMError(f"{where}: the server's message has {len(content)} content part(s) but "
                       "no text part")
    if content is None:
        raise LLMError(f"{where}: the server returned no message content")
    raise LLMError(f"{where}: the server's message content is {_kind(content)}, not text")


class _Deadline(threading.local):
    """The deadline of the call running in this thread (``time.monotonic()``), or None."""

    at: float | None = None


class _DeadlineStream:
    """A connection whose every read and write waits at most until the call's deadline."""

    def __init__(self, inner: Any, backend: _DeadlineBackend):
        self._inner, self._backend = inner, backend

    def read(self, max_bytes: int, timeout: float | None = None) -> bytes:
        return self._inner.read(max_bytes, self._backend.left(timeout, _core().ReadTimeout))

    def write(self, buffer: bytes, timeout: float | None = None) -> None:
        return self._inner.write(buffer, self._backend.left(timeout, _core().WriteTimeout))

    def close(self) -> None:
        self._inner.close()

    def start_tls(self, ssl_context: Any, server_hostname: str | None = None,
                  timeout: float | None = None) -> _DeadlineStream:
        return _DeadlineStream(self._inner.start_tls(
            ssl_context, server_hostname, self._backend.left(timeout, _core().ConnectTimeout)),
            self._backend)

    def get_extra_info(self, info: str) -> Any:
        return self._inner.get_extra_info(info)


class _DeadlineBackend:
    """httpcore's network backend with the call's deadline applied to connect, read and write
    (the SDK's ``timeout`` is per operation: a byte a second never trips it)."""

    def __init__(self) -> None:
        self._inner = _core().SyncBackend()
        self.deadline = _Deadline()

    def left(self, timeout: float | None, error: type[Exception]) -> float | None:
        at = self.deadline.at
        if at is None:
            return timeout
        rest = at - time.monotonic()
        if rest <= 0:
            raise error("the call's deadline has passed")
        return rest if timeout is None else min(timeout, rest)

    def connect_tcp(self, host: str, port: int, timeout: float | None = None,
                    local_address: str | None = None, socket_options: Any = None) -> Any:
        return _DeadlineStream(self._inner.connect_tcp(
            host, port, self.left(timeout, _core().ConnectTimeout), local_address,
            socket_options), self)

    def connect_unix_socket(self, path: str, timeout: float | None = None,
                            socket_options: Any = None) -> Any:
        return _DeadlineStream(self._inner.connect_unix_socket(
            path, self.left(timeout, _core().ConnectTimeout), socket_options), self)

    def sleep(self, seconds: float) -> None:
        time.sleep(seconds)


def _http_client(backend: _DeadlineBackend, timeout: float) -> Any:
    """The SDK's HTTP client on a connection pool that uses ``backend``; ``None`` (the SDK's own
    client, per-operation timeouts only) when the environment names a proxy, which needs the
    SDK's proxy transports."""
    import urllib.request

    if any(k in ("http", "https", "all") for k in urllib.request.getproxies()):
        return None
    httpx, httpcore = _transport_modules()

    class DeadlineTransport(httpx.HTTPTransport):
        def __init__(self) -> None:
            super().__init__()
            # HTTPTransport has no network_backend argument; its pool is the one to replace.
            self._pool = httpcore.ConnectionPool(ssl_context=httpx.create_ssl_context(),
                                                 network_backend=backend)

    return httpx.Client(transport=DeadlineTransport(), timeout=timeout, follow_redirects=True)


@functools.cache
def _transport_modules() -> tuple[Any, Any]:
    """The HTTP client and core the installed ``openai`` SDK uses: ``httpx2``/``httpcore2``
    (recent SDKs) or ``httpx``/``httpcore`` (the 1.x SDKs); the same API in both."""
    import importlib

    import openai  # noqa: F401 -- imports its transport

    for client, core in (("httpx2", "httpcore2"), ("httpx", "httpcore")):
        if client in sys.modules:
            return importlib.import_module(client), importlib.import_module(core)
    return importlib.import_module("httpx"), importlib.import_module("httpcore")


def _core() -> Any:
    return _transport_modules()[1]


def _short(text: str, n: int = 300) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= n else text[:n] + " ..."


@dataclass
class Cassette:
    """Recorded exchanges (a JSON file). Each entry: key, stage, target, model, messages, schema
    name, response, and ``source`` -- where the response text came from."""

    path: Path | None = None
    model: str | None = None
    entries: dict[str, dict] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def load(cls, path: str | Path) -> Cassette:
        """Read and validate a cassette file (``hltl_env/schemas/cassette.schema.json``): any
        mistake is one ``CassetteError`` naming the file, the exchange and the key."""
        p = Path(path)
        try:
            with p.open("rb") as fh:
                raw = fh.read(schema.MAX_JSON_BYTES + 1)
        except FileNotFoundError:
            raise CassetteError(f"{p}: no such cassette") from None
        except OSError as e:
            raise CassetteError(f"{p}: cannot read the cassette: {e.strerror or e}") from None
        data = schema.load_json(raw, p, CassetteError)
        exchanges = data.get("exchanges") if isinstance(data, dict) else None

        def where(key_path: tuple) -> str:
            if key_path[:1] == ("exchanges",) and len(key_path) > 1 and isinstance(
                    exchanges, list) and isinstance(exchanges[key_path[1]], dict):
                key = exchanges[key_path[1]].get("key")
                return f" (exchange {key_path[1]}, key {key})" if isinstance(key, str) else \
                    f" (exchange {key_path[1]})"
            return ""

        schema.check(data, "cassette", p, error=CassetteError, where=where)
        entries = {e["key"]: e for e in data["exchanges"]}
        meta = {k: v for k, v in data.items() if k not in ("exchanges", "model")}
        return cls(p, data.get("model"), entries, meta)

    def to_json(self) -> dict:
        rank = {"decompose": 0, "relations": 1, "grounding": 2}

        def order(e: dict) -> tuple:
            num = [int(x) for x in re.findall(r"\d{1,18}", str(e.get("target", "")))]
            return rank.get(e.get("stage"), 9), num, len(e.get("messages") or ())

        return {**self.meta, "model": self.model,
                "exchanges": sorted(self.entries.values(), key=order)}

    def save(self, path: str | Path | None = None) -> Path:
        return write_text_atomic(path or self.path,
                                 json.dumps(self.to_json(), indent=2, ensure_ascii=False) + "\n")


class CassetteLLM:
    """Replay from, or record to, a cassette."""

    def __init__(self, cassette: Cassette, mode: str = "replay", inner: LLM | None = None, *,
                 source: str | Callable[[ChatRequest], str] | None = None, autosave: bool = True):
        if mode not in ("replay", "record"):
            raise ValueError(f"mode must be 'replay' or 'record', not {mode!r}")
        if mode == "record" and inner is None:
            raise ValueError("recording needs the LLM to record from")
        self.cassette, self.mode, self.inner = cassette, mode, inner
        self.model = (inner.model if inner is not None else cassette.model) or "unknown"
        if mode == "record":
            cassette.model = cassette.model or self.model
        self.source = source
        self.autosave = autosave
        self._lock = threading.Lock()

    def complete(self, request: ChatRequest) -> str:
        key = request.key(self.model)
        if self.mode == "replay":
            entry = self.cassette.entries.get(key)
            if entry is None:
                where = self.cassette.path or "the cassette"
                raise CassetteMiss(
                    f"{where}: no recorded answer for stage '{request.stage}', {request.target} "
                    f"(model {self.model}, key {key}); the prompt starts:\n  "
                    + request.prompt_head.replace("\n", "\n  ")
                    + "\n(the prompt or model differs from the recording: record again with "
                    "--record)")
            return entry["response"]
        assert self.inner is not None
        text = self.inner.complete(request)
        src = self.source(request) if callable(self.source) else (
            self.source or f"recorded from {self.inner.model}")
        with self._lock:
            self.cassette.entries[key] = {
                "key": key, "stage": request.stage, "target": request.target,
                "model": self.model, "source": src, "schema": request.schema_name
                if request.schema else None, "messages": list(request.messages),
                "response": text}
            if self.autosave and self.cassette.path is not None:
                self.cassette.save()
        return text


class ScriptedLLM:
    """Answers from a table keyed by ``(stage, target)`` (a list: one answer per attempt) or a
    function of the request -- for tests, and for building cassettes from known answers."""

    def __init__(self, answers: dict[tuple[str, str], str | list[str]] | Callable[[ChatRequest], str],
                 model: str = "scripted"):
        self.model = model
        self.answers = answers
        self.calls: list[ChatRequest] = []
        self._lock = threading.Lock()

    def complete(self, request: ChatRequest) -> str:
        with self._lock:
            n = sum(1 for c in self.calls if (c.stage, c.target) == (request.stage, request.target))
            self.calls.append(request)
        if callable(self.answers):
            return self.answers(request)
        got = self.answers.get((request.stage, request.target))
        if got is None:
            raise LLMError(f"scripted model has no answer for {request.stage} {request.target}")
        return got if isinstance(got, str) else got[min(n, len(got) - 1)]


def rekey_cassette(path: str | Path, run: Callable[[LLM], Any]) -> Cassette:
    """Re-record a cassette after a prompt change: ``run(llm)`` repeats the translation while
    the answers come from the old cassette by stage and target (first attempt of each)."""
    old = Cassette.load(path)
    by_target: dict[tuple[str, str], dict] = {}
    for e in old.entries.values():
        k = (e["stage"], e["target"])
        if k not in by_target or len(e["messages"]) < len(by_target[k]["messages"]):
            by_target[k] = e
    inner = ScriptedLLM({k: e["response"] for k, e in by_target.items()}, model=old.model or "?")
    new = Cassette(Path(path), old.model, {}, old.meta)
    run(CassetteLLM(new, "record", inner,
                    source=lambda r: by_target[(r.stage, r.target)].get("source", ""),
                    autosave=False))
    new.save()
    return new
