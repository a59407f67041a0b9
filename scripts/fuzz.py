"""Hostile-input probes against the API and the CLI, each in its own process with a timeout.

    python scripts/fuzz.py                 # every probe kind (a few minutes on 2 cores)
    python scripts/fuzz.py llm cassette    # only these kinds
    python scripts/fuzz.py --list          # the probes, one line each

A probe is a short snippet (or a command line) fed an input a careless or hostile user could
give: misbehaving local LLM servers, corrupt cassettes, huge numbers in files, odd argument
types, names that shadow others, signals during writes, over-budget work. Each runs in a fresh
``python`` process (inputs in a temporary folder, servers on 127.0.0.1) and ends in one of:

- ``project error``: an ``HLTLError`` (the CLI: exit 1 or 2 with an ``error`` line, no
  traceback) -- what bad input must give;
- ``correct``: the snippet's own checks passed (valid input handled right, nothing left behind);
- ``wrong``: it ran to the end but a check failed, or it should have failed and did not (a silent
  wrong result, a stray file);
- ``raw exception``: any other exception or a traceback;
- ``hang``: it overran its timeout.

The table counts them per kind; the exit status is 1 when any probe is wrong, raw or a hang.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import textwrap
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

from rich.console import Console
from rich.table import Table

PRE = '''
import json, os, sys, warnings
warnings.simplefilter("ignore")
TMP = os.environ["FUZZ_TMP"]
def W(name, data):
    p = os.path.join(TMP, name)
    os.makedirs(os.path.dirname(p), exist_ok=True)
    with open(p, "wb" if isinstance(data, bytes) else "w") as fh:
        fh.write(data)
    return p
def CHECK(ok, what):
    if not ok:
        raise AssertionError(what)
'''

SERVER = r'''
import threading, time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
def completion(content):
    return {"id": "x", "object": "chat.completion", "created": 0, "model": "m",
            "choices": [{"index": 0, "finish_reason": "stop",
                         "message": {"role": "assistant", "content": content}}]}
def serve(body=None, status=200, headers=(), drip=0.0):
    class H(BaseHTTPRequestHandler):
        protocol_version = "HTTP/1.1"
        def log_message(self, *a): pass
        def do_POST(self):
            self.rfile.read(int(self.headers.get("Content-Length", 0)))
            data = body if isinstance(body, bytes) else json.dumps(body).encode()
            self.send_response(status)
            self.send_header("Content-Length", str(len(data)))
            for k, v in headers:
                self.send_header(k, v)
            self.end_headers()
            try:
                if drip:
                    for b in data:
                        self.wfile.write(bytes([b])); self.wfile.flush(); time.sleep(drip)
                else:
                    self.wfile.write(data)
            except OSError:
                pass
    srv = ThreadingHTTPServer(("127.0.0.1", 0), H)
    srv.daemon_threads = True
    threading.Thread(target=srv.serve_forever, daemon=True).start()
    return f"http://127.0.0.1:{srv.server_address[1]}/v1"
def ask(url, timeout=3.0, retries=0):
    from hltl_env.nl.client import ChatRequest, OpenAIChat
    return OpenAIChat("m", url, api_key="x", timeout=timeout, max_retries=retries).complete(
        ChatRequest("decompose", "Task_1", ({"role": "user", "content": "hi"},)))
'''

WRAP = '''
try:
{body}
    print("@@ok", flush=True)
except AssertionError as e:
    print("@@wrong", str(e)[:200], flush=True)
except BaseException as e:
    from hltl_env.errors import HLTLError
    kind = "project" if isinstance(e, HLTLError) else "raw"
    msg = (str(e).strip().splitlines() or [""])[0]
    print(f"@@{{kind}}", type(e).__name__ + ": " + msg[:200], flush=True)
'''


@dataclass
class Probe:
    kind: str
    label: str
    code: str = ""                   # a Python snippet (the API) ...
    argv: tuple[str, ...] = ()       # ... or a command line (hltl ARGS)
    expect: str = "error"            # "error": must be a project error; "ok": must succeed
    timeout: float = 120.0
    server: bool = False


def probes() -> list[Probe]:
    out: list[Probe] = []
    add = out.append
    # -- LLM client against misbehaving servers --------------------------------------------
    for v in ("-1", "nan", "inf", "abc", "", "1e400", "Wed, 21 Oct 2015 07:28:00 GMT"):
        add(Probe("llm", f"429 with Retry-After {v!r}", server=True, code=f'''
            url = serve({{"error": {{"message": "slow"}}}}, 429, [("Retry-After", {v!r})])
            ask(url, timeout=3, retries=2)'''))
    for label, content in (("content parts", [{"type": "text", "text": "1. a"}]),
                           ("content a number", 5), ("content null", None),
                           ("content parts without text", [{"type": "image_url"}]),
                           ("content an object", {"a": 1})):
        expect = "ok" if label == "content parts" else "error"
        add(Probe("llm", label, server=True, expect=expect, code=f'''
            r = ask(serve(completion({content!r})))
            CHECK(r == "1. a", "content parts not joined: %r" % (r,))'''))
    for label, body in (("choices an object", {"choices": {"0": {}}}),
                        ("choices empty", {"choices": []}), ("choices [5]", {"choices": [5]}),
                        ("body not JSON", b"<html>502</html>"), ("body a list", [1, 2]),
                        ("body truncated", b'{"choices": [')):
        add(Probe("llm", label, server=True, code=f"ask(serve({body!r}))"))
    add(Probe("llm", "server drips its body (deadline 2 s)", server=True, timeout=120, code='''
            from hltl_env.nl.client import ChatRequest, OpenAIChat
            llm = OpenAIChat("m", serve(completion("1. Robot_1 goes to the dock"), drip=0.5),
                             api_key="x", timeout=2, max_retries=0)
            t = time.monotonic()
            try:
                llm.complete(ChatRequest("decompose", "Task_1", ({"role": "user", "content": "hi"},)))
            finally:
                CHECK(time.monotonic() - t < 2 * 2.5, "the deadline did not hold: %.1f s" % (time.monotonic() - t))'''))
    # -- cassettes (hltl translate --replay) ------------------------------------------------
    good = "json.load(open(os.path.join(os.environ['FUZZ_ROOT'], 'specs/cassettes/opp_task2.json')))"
    edits = {
        "a JSON list": "[1, 2, 3]", "exchanges an object": "{**d, 'exchanges': {'a': 1}}",
        "an exchange without key": "{**d, 'exchanges': [{k: v for k, v in e.items() if k != 'key'} for e in d['exchanges']]}",
        "an exchange without response": "{**d, 'exchanges': [{k: v for k, v in e.items() if k != 'response'} for e in d['exchanges']]}",
        "null responses": "{**d, 'exchanges': [{**e, 'response': None} for e in d['exchanges']]}",
        "args a string": "{**d, 'args': 'abc'}", "args.instruction 5": "{**d, 'args': {**d['args'], 'instruction': 5}}",
        "args.propositions a list": "{**d, 'args': {**d['args'], 'propositions': [1]}}",
        "args.agents a list": "{**d, 'args': {**d['args'], 'agents': ['r1']}}",
        "messages a string": "{**d, 'exchanges': [{**e, 'messages': 'hi'} for e in d['exchanges']]}",
        "an exchange a number": "{**d, 'exchanges': [7]}",
    }
    for label, expr in edits.items():
        add(Probe("cassette", label, code=f'''
            d = {good}
            from hltl_env.cli import main
            rc = main(["translate", "--replay", W("c.json", json.dumps({expr})), "--no-plan"])
            if rc != 0:  # the CLI printed its one error line
                from hltl_env.errors import HLTLError
                raise HLTLError(f"hltl translate exit {{rc}}")'''))
    for label, raw in (("not UTF-8", "json.dumps(d).encode().replace(b'Robot_1', b'Robot_\\xff', 1)"),
                       ("a 5000-digit integer", "json.dumps(d)[:-1] + ', \"n\": ' + '9' * 5000 + '}'"),
                       ("NaN", "json.dumps(d)[:-1] + ', \"n\": NaN}'"), ("empty", "b''")):
        add(Probe("cassette", label, code=f'''
            d = {good}
            from hltl_env.nl.client import Cassette
            Cassette.load(W("c.json", {raw}))'''))
    # -- numbers and names in spec, map and propositions files --------------------------------
    big = "9" * 5000
    spec_texts = {
        "spec: a 5000-digit node": f"map: supermarket\\nagents: {{r1: {{}}}}\\nroot: t1\\nnodes: {{t1: {big}}}\\n",
        "spec: node named like a map atom": "map: supermarket\\nagents: {r1: {start: dock}}\\nroot: t1\\nnodes: {t1: F dock_r1, dock_r1: F pet_r1}\\n",
        "spec: proposition named like a map atom": "map: supermarket\\nagents: {r1: {start: dock}}\\nroot: t1\\nnodes: {t1: F dock_r1}\\npropositions: {dock_r1: {region: pet}}\\n",
        "spec: a float formula": "root: t1\\nnodes: {t1: 1.5}\\n",
        "spec: agents a list": "root: t1\\nnodes: {t1: F a}\\nagents: [r1]\\npropositions: {a: {}}\\n",
    }
    for label, text in spec_texts.items():
        add(Probe("files", label, code=f'''
            from hltl_env.spec import load_spec
            load_spec(W("s.yaml", "{text}"))'''))
    map_tail = "\\nedges: [[a, b]]\\nregions: {dock: {nodes: [a]}, pet: {nodes: [b]}}\\n"
    for label, head in (("map: a 5000-digit position", f"nodes: {{a: [{big}, 0], b: [1, 0]}}"),
                        ("map: capacity 2**70", "nodes: {a: [0, 0], b: [1, 0]}\\ncapacity: 1180591620717411303424"),
                        ("map: a 1e39 position", "nodes: {a: [1.0e+39, 0], b: [0, 0]}"),
                        ("map: a NaN position", "nodes: {a: [.nan, 0], b: [0, 0]}")):
        add(Probe("files", label, code=f'''
            from hltl_env.world import load_map
            load_map(W("m.yaml", "{head}{map_tail}"))'''))
    # -- argument types and ranges at the public API ------------------------------------------
    api = {
        "plan budget '5'": "from hltl_env.planning import plan; plan('opp_task2', budget='5')",
        "plan budget nan": "from hltl_env.planning import plan; plan('opp_task1', planner='exact', budget=float('nan'))",
        "plan seed -1": "from hltl_env.planning import plan; plan('opp_task2', seed=-1)",
        "plan starts [0]": "from hltl_env.planning import plan; plan('opp_task2', starts=[0])",
        "plan starts unknown agent": "from hltl_env.planning import plan; plan('opp_task2', starts={'r9': 0})",
        "SpecSampler agents {'r1': 5}": "from hltl_env.planning import SpecSampler; SpecSampler(agents={'r1': 5})",
        "SpecSampler().sample(None)": "from hltl_env.planning import SpecSampler; SpecSampler().sample(None)",
        "SpecSampler().draw(-1)": "from hltl_env.planning import SpecSampler; SpecSampler().draw(-1)",
        "evaluate(F a, [5])": "from hltl_env.logic import evaluate, parse; evaluate(parse('F a'), [5])",
        "evaluate(F a, 'ab')": "from hltl_env.logic import evaluate, parse; evaluate(parse('F a'), 'ab')",
        "observation_space('r9')": "from hltl_env.envs import parallel_env; parallel_env().observation_space('r9')",
        "observe('r9')": "from hltl_env.envs import env; a = env(); a.reset(seed=0); a.observe('r9')",
        "Monitor.reset([-1])": "from hltl_env.spec import Monitor; from hltl_env.world import load_map; Monitor('opp_task2', load_map('supermarket')).reset([-1])",
        "Monitor.step_label before reset": "from hltl_env.spec import Monitor; Monitor('dishwasher').step_label({'plates_lower'})",
        "vector env num_envs=2**20, graph obs": "import gymnasium as gym, hltl_env; from hltl_env.planning import SpecSampler; gym.make_vec('HLTLMarket-v0', num_envs=2**20, vectorization_mode='vector_entry_point', spec=SpecSampler('supermarket_regions'), observation_mode='graph', action_mode='option').reset(seed=0)",
        "translate(and_f(24))": "from hltl_env.logic import parse, translate; from hltl_env.logic.families import and_f; translate(parse(and_f(24)))",
    }
    for label, code in api.items():
        add(Probe("api", label, code=code, timeout=180))
    add(Probe("api", "vector env: first reset with a partial reset_mask", expect="ok", timeout=240, code='''
            import gymnasium as gym, hltl_env, numpy as np
            mk = lambda: gym.make_vec("HLTLMarket-v0", num_envs=2, vectorization_mode="vector_entry_point", spec="opp_task1")
            a, b = mk(), mk()
            a.reset(seed=3, options={"reset_mask": np.array([True, False])}); b.reset(seed=3)
            CHECK(a.unwrapped.positions.tolist() == b.unwrapped.positions.tolist(), "sub-env 1 not reset")'''))
    # -- budgets ------------------------------------------------------------------------------
    add(Probe("budget", "plan(<10,000-node chain>, budget=2)", timeout=180, code='''
            import time
            from hltl_env.planning import plan
            nodes = {f"t{i}": f"F t{i+1}" for i in range(1, 10000)}; nodes["t10000"] = "F dock_r1"
            t = time.monotonic()
            try:
                plan({"map": "supermarket", "agents": {"r1": {"start": "dock"}}, "root": "t1", "nodes": nodes}, budget=2)
            finally:
                CHECK(time.monotonic() - t < 2.5 * 2, "overran: %.1f s" % (time.monotonic() - t))'''))
    # -- files: signals during a write, outputs ------------------------------------------------
    for sig in ("SIGTERM", "SIGINT", "SIGHUP"):
        add(Probe("files", f"{sig} during an atomic write", expect="ok", code=f'''
            import signal, subprocess
            d = os.path.join(TMP, "sig"); os.makedirs(d, exist_ok=True)
            child = ("from hltl_env.files import open_atomic\\nimport time\\n"
                     "with open_atomic(%r) as fh:\\n fh.write(b'x' * 1000)\\n print('w', flush=True)\\n time.sleep(60)\\n"
                     % os.path.join(d, "plan.json"))
            def defaults():  # a background job starts with SIGINT and SIGHUP ignored
                signal.signal(signal.SIGINT, signal.SIG_DFL); signal.signal(signal.SIGHUP, signal.SIG_DFL)
            p = subprocess.Popen([sys.executable, "-c", child], stdout=subprocess.PIPE, text=True,
                                 preexec_fn=defaults)
            p.stdout.readline(); p.send_signal(signal.{sig}); p.wait(60)
            CHECK(os.listdir(d) == [], "left behind: %s" % os.listdir(d))'''))
    # -- the command line ---------------------------------------------------------------------
    for label, argv in (("--agents '\u00b2'", ("translate", "go to the dock", "--map", "supermarket", "--agents", "\u00b2")),
                        ("--agents 5000-digit count", ("translate", "go to the dock", "--map", "supermarket", "--agents", "9" * 5000)),
                        ("plan a directory", ("plan", tempfile.gettempdir())),
                        ("run --seed -1", ("run", "opp_task2", "--seed", "-1")),
                        ("plan --budget nan", ("plan", "opp_task2", "--budget", "nan")),
                        ("translate --timeout 1e999", ("translate", "x", "--timeout", "1e999")),
                        ("check-spec a binary file", ("check-spec", sys.executable))):
        add(Probe("cli", label, argv=argv))
    return out


def run(p: Probe, root: str, tmp: str) -> tuple[str, str, float]:
    env = {**os.environ, "FUZZ_TMP": tempfile.mkdtemp(dir=tmp), "FUZZ_ROOT": root}
    t0 = time.monotonic()
    try:
        if p.argv:
            r = subprocess.run([sys.executable, "-m", "hltl_env.cli", *p.argv], cwd=root, env=env,
                               capture_output=True, text=True, timeout=p.timeout)
            lines = [x for x in r.stderr.splitlines() if x.strip()]
            if "Traceback (most recent call last)" in r.stderr:
                return "raw", lines[-1][:200] if lines else "", time.monotonic() - t0
            said = next((x for x in lines if "error" in x.lower()), "")
            if r.returncode in (1, 2) and said:
                return "project", said.strip()[:200], time.monotonic() - t0
            ok = r.returncode == 0 and p.expect == "ok"
            return ("ok" if ok else "wrong", f"exit {r.returncode}, stderr {said[:120]!r}",
                    time.monotonic() - t0)
        body = textwrap.indent(textwrap.dedent(p.code).strip("\n"), "    ")
        src = PRE + (SERVER if p.server else "") + WRAP.format(body=body)
        r = subprocess.run([sys.executable, "-c", src], cwd=root, env=env, capture_output=True,
                           text=True, timeout=p.timeout)
    except subprocess.TimeoutExpired:
        return "hang", f"after {p.timeout:g} s", time.monotonic() - t0
    marks = [x for x in r.stdout.splitlines() if x.startswith("@@")]
    if not marks:
        tail = [x for x in r.stderr.splitlines() if x.strip()]
        return "raw", f"died (exit {r.returncode}): {tail[-1][:160] if tail else ''}", \
            time.monotonic() - t0
    kind, _, detail = marks[-1][2:].partition(" ")
    if kind == "ok" and p.expect == "error":
        kind, detail = "wrong", "accepted without an error"
    if kind == "project" and p.expect == "ok":
        kind = "wrong"
    return kind, detail, time.monotonic() - t0


COLUMNS = (("project", "project errors"), ("ok", "correct"), ("wrong", "wrong"),
           ("raw", "raw exceptions"), ("hang", "hangs"))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("kinds", nargs="*", help="probe kinds to run (default: all)")
    ap.add_argument("--list", action="store_true", help="list the probes and exit")
    ap.add_argument("--jobs", type=int, default=2, help="probes run at once (2)")
    ap.add_argument("--json", help="write every probe's outcome to this file")
    args = ap.parse_args(argv)
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    todo = [p for p in probes() if not args.kinds or p.kind in args.kinds]
    if args.list:
        for p in todo:
            print(f"{p.kind:9} {p.expect:5} {p.label}")
        return 0
    console = Console(stderr=True)
    t0 = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="hltl_fuzz_") as tmp, \
            ThreadPoolExecutor(max(1, args.jobs)) as pool:
        results = list(pool.map(lambda p: (p, *run(p, root, tmp)), todo))
    bad = [(p, k, d) for p, k, d, _ in results if k in ("wrong", "raw", "hang")]
    for p, k, d in bad:
        console.print(f"[red]{k}[/] {p.kind}: {p.label} -> {d}", highlight=False)
    table = Table(title=f"fuzz probes ({len(todo)} in {time.monotonic() - t0:.0f} s, each in its "
                        "own process)")
    table.add_column("probe kind")
    table.add_column("cases", justify="right")
    for _, name in COLUMNS:
        table.add_column(name, justify="right")
    kinds = list(dict.fromkeys(p.kind for p in todo))
    for kind in [*kinds, "all"]:
        rows = [k for p, k, _, _ in results if kind in ("all", p.kind)]
        table.add_row(kind, str(len(rows)), *(str(rows.count(c)) for c, _ in COLUMNS))
    Console().print(table)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump([{"kind": p.kind, "label": p.label, "outcome": k, "detail": d,
                        "seconds": round(s, 2)} for p, k, d, s in results], fh, indent=1)
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
