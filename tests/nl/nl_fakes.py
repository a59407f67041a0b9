"""Test helpers: a fake OpenAI-compatible server on 127.0.0.1 (real HTTP through the real
``openai`` client) and scripted answers."""

from __future__ import annotations

import json
import re
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

from hltl_env.nl.cassettes import resolve_cassette
from hltl_env.nl.client import Cassette


@dataclass
class Reply:
    content: str | None = None
    status: int = 200
    delay: float = 0.0
    headers: dict[str, str] = field(default_factory=dict)
    error: str = "error"
    raw: bytes | None = None        # send these bytes as the body instead of a completion


@dataclass
class FakeServer:
    """Serves ``/v1/chat/completions`` with ``responder(body) -> Reply``; keeps every body."""

    responder: Callable[[dict], Reply]
    requests: list[dict] = field(default_factory=list)

    def start(self) -> FakeServer:
        server = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *a):  # keep test output clean
                pass

            def do_POST(self):
                n = int(self.headers.get("content-length", 0))
                body = json.loads(self.rfile.read(n))
                server.requests.append(body)
                reply = server.responder(body)
                if reply.delay:
                    time.sleep(reply.delay)
                if reply.status == 200:
                    payload = {"id": "x", "object": "chat.completion", "created": 0,
                               "model": body.get("model", "fake"),
                               "choices": [{"index": 0, "finish_reason": "stop",
                                            "message": {"role": "assistant",
                                                        "content": reply.content}}]}
                else:
                    payload = {"error": {"message": reply.error, "type": "x", "code": None}}
                data = reply.raw if reply.raw is not None else json.dumps(payload).encode()
                try:
                    self.send_response(reply.status)
                    self.send_header("content-type", "application/json")
                    self.send_header("content-length", str(len(data)))
                    for k, v in reply.headers.items():
                        self.send_header(k, v)
                    self.end_headers()
                    self.wfile.write(data)
                except (BrokenPipeError, ConnectionResetError):
                    pass

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.httpd.daemon_threads = True
        self.thread = threading.Thread(target=self.httpd.serve_forever, args=(0.02,), daemon=True)
        self.thread.start()
        return self

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"

    def stop(self) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()


def classify(body: dict) -> tuple[str, str, int]:
    """(stage, target, attempt) of a request our prompts built."""
    msgs = body["messages"]
    first = msgs[1]["content"]
    attempt = 1 + sum(1 for m in msgs if m["role"] == "assistant")
    if first.startswith("Rewrite the task description"):
        return "decompose", "Task_1", attempt
    if first.startswith("Below is one task"):
        m = re.search(r"- (Task_[\d.]+):", first)
        return "relations", m.group(1), attempt
    m = re.search(r"Tasks to write: (Task_[\d.]+)", first)
    num = m.group(1)[5:]
    parent = num.rsplit(".", 1)[0] if "." in num else num
    return "grounding", f"Task_{parent}", attempt


def paper_answers(name: str) -> dict[tuple[str, str], str]:
    """The shipped cassette's answers by (stage, target)."""
    cas = Cassette.load(resolve_cassette(name))
    return {(e["stage"], e["target"]): e["response"] for e in cas.entries.values()}


def scripted(answers: dict[tuple[str, str], str],
             bad: dict[tuple[str, str], list[str]] | None = None) -> Callable[[dict], Reply]:
    """Good answers, with ``bad[(stage, target)]`` served first (one per attempt)."""
    bad = bad or {}

    def respond(body: dict) -> Reply:
        stage, target, attempt = classify(body)
        wrong = bad.get((stage, target), [])
        if attempt <= len(wrong):
            return Reply(wrong[attempt - 1])
        return Reply(answers[(stage, target)])

    return respond
