"""The user docs stay a front door: a short README, every file they name exists, every link and
anchor resolves, every command they show exists, and no lab-notebook talk."""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import pytest

from hltl_env.cli import build_parser

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
DOCS = sorted((ROOT / "docs").rglob("*.md"))
USER_DOCS = [README, ROOT / "CHANGELOG.md", *DOCS]
#: Top-level entries a repo path may start with; other paths in backticks (`out/x.rrd`,
#: `runs/...`, `path/to/store.yaml`) are outputs or examples, not files of the repo.
REPO_DIRS = {"hltl_env", "docs", "specs", "maps", "scripts", "tests", "tests_rllib", ".ci"}
CHATTER = re.compile(r"DESIGN\.md|\.\./shared|this session|previous session|\bissues? \d+",
                     re.IGNORECASE)
MAX_README_LINES = 300


def rel(path: Path) -> str:
    return str(path.relative_to(ROOT))


def backticked(text: str) -> list[str]:
    """Inline code spans (fenced blocks excluded)."""
    text = re.sub(r"^```.*?^```", "", text, flags=re.MULTILINE | re.DOTALL)
    return re.findall(r"`([^`\n]+)`", text)


def named_paths(text: str) -> list[str]:
    """The repo paths a doc names in backticks: tokens whose first part is a repo directory."""
    out = []
    for span in backticked(text):
        for token in span.split():
            token = token.strip(".,;:()'\"")
            token = re.sub(r":\d+$", "", token)  # file:line
            if "/" not in token or re.search(r"[<>{}*\[\]|$]", token):
                continue
            if token.split("/")[0] in REPO_DIRS:
                out.append(token.rstrip("/"))
    return out


def links(text: str) -> list[str]:
    """Markdown link and image targets that are not web addresses."""
    targets = re.findall(r"\]\(([^)\s]+)\)", text)
    return [t for t in targets if not re.match(r"[a-z]+://|mailto:", t)]


def slug(heading: str) -> str:
    """GitHub's anchor for a heading: lower case, punctuation dropped, spaces to dashes."""
    text = re.sub(r"[`*_]", "", heading.strip().lower())
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(path: Path) -> set[str]:
    text = re.sub(r"^```.*?^```", "", path.read_text(encoding="utf-8"),
                  flags=re.MULTILINE | re.DOTALL)
    return {slug(h) for h in re.findall(r"^#+\s+(.*)$", text, flags=re.MULTILINE)}


def test_readme_is_short():
    lines = README.read_text(encoding="utf-8").count("\n")
    assert lines <= MAX_README_LINES, (
        f"README.md has {lines} lines (at most {MAX_README_LINES}): move detail into docs/")


def test_the_named_parts_are_checked():
    # the checks below would pass vacuously if the helpers found nothing
    text = README.read_text(encoding="utf-8")
    assert "specs/opp_task2.yaml" in named_paths(text)
    assert "docs/semantics.md" in links(text)
    assert "the-environment-hltlmarket-v0" in anchors(README)


@pytest.mark.parametrize("doc", USER_DOCS, ids=rel)
def test_every_named_path_exists(doc):
    missing = [p for p in named_paths(doc.read_text(encoding="utf-8"))
               if not (ROOT / p).exists() and not (ROOT / "hltl_env" / p).exists()]
    assert not missing, f"{rel(doc)} names files that do not exist: {missing}"


@pytest.mark.parametrize("doc", USER_DOCS, ids=rel)
def test_every_link_resolves(doc):
    broken = []
    for target in links(doc.read_text(encoding="utf-8")):
        file, _, anchor = target.partition("#")
        path = (doc.parent / file).resolve() if file else doc
        if not path.exists() or (anchor and path.suffix == ".md"
                                 and anchor not in anchors(path)):
            broken.append(target)
    assert not broken, f"{rel(doc)} has links that do not resolve: {broken}"


def test_the_readme_links_every_topic_page():
    linked = {(ROOT / t.partition("#")[0]).resolve()
              for t in links(README.read_text(encoding="utf-8"))}
    topics = [p for p in (ROOT / "docs").glob("*.md") if p.stem not in
              {"rl_results", "rl_throughput", "multitask_results"}]  # generated tables
    assert topics and not [rel(p) for p in topics if p.resolve() not in linked]


def test_commands_shown_exist():
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    readme = README.read_text(encoding="utf-8")
    targets = set(re.findall(r"^([a-z][\w-]*):", (ROOT / "Makefile").read_text(), re.MULTILINE))
    for doc in USER_DOCS:
        text = doc.read_text(encoding="utf-8")
        for command in re.findall(r"(?:^|[`$ ] ?)hltl ([a-z][a-z-]+)", text, re.MULTILINE):
            assert command in sub.choices, f"{rel(doc)} shows 'hltl {command}', which is not a command"
        for target in re.findall(r"(?:^|`)make ([a-z][\w-]*)", text, re.MULTILINE):
            assert target in targets, f"{rel(doc)} shows 'make {target}', not a Makefile target"
    assert "make demo" in readme and "make test" in readme


def chatter(text: str) -> list[str]:
    return sorted({m.group(0) for m in CHATTER.finditer(text)})


@pytest.mark.parametrize("doc", USER_DOCS, ids=rel)
def test_no_notebook_talk_in_user_docs(doc):
    found = chatter(doc.read_text(encoding="utf-8"))
    assert not found, f"{rel(doc)} talks about sessions, issues or unshipped files: {found}"


def test_no_notebook_talk_in_the_package():
    shipped = [*sorted((ROOT / "hltl_env").rglob("*.py")), *sorted((ROOT / "maps").glob("*.yaml")),
               *sorted((ROOT / "specs").rglob("*.yaml"))]
    found = {rel(p): chatter(p.read_text(encoding="utf-8")) for p in shipped}
    assert not {k: v for k, v in found.items() if v}
