"""The package's import graph, read from the source with ``ast`` (nothing is imported): no
cycles, few function-level imports of the package's own modules, and no private name imported
from another module. ``make lint`` runs this file beside ``lint-imports`` (the layer rules)."""

from __future__ import annotations

import ast
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent / "hltl_env"
PACKAGE = ROOT.name
# a function-level import of the package's own modules is for an optional heavy library
# (torch, sb3, rerun, ray, openai) behind it, or for the command line's start-up
MAX_FUNCTION_IMPORTS = 15
# the bound on function-level imports leaves out nl, whose reader is counted by its owners
NOT_COUNTED = (f"{PACKAGE}.nl",)


@dataclass(frozen=True)
class Import:
    module: str  # the importing module
    target: str  # the module imported (a submodule when ``from pkg import sub``)
    names: tuple[str, ...]  # the names taken from it (``from target import a, b``)
    line: int
    in_function: bool


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in sorted(ROOT.rglob("*.py"))}


def _resolve(module: str, is_package: bool, level: int, target: str | None) -> str:
    if level == 0:
        return target or ""
    base = module.split(".") if is_package else module.split(".")[:-1]
    base = base[: len(base) - (level - 1)]
    return ".".join([*base, target] if target else base)


def _type_checking(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (
        isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING")


def imports_of(module: str) -> list[Import]:
    """Every runtime import of an own module in ``module`` (not under ``TYPE_CHECKING``)."""
    path = MODULES[module]
    tree = ast.parse(path.read_text(), str(path))
    out: list[Import] = []

    def visit(node: ast.AST, in_function: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and _type_checking(child):
                for sub in child.orelse:
                    visit(sub, in_function)
                continue
            fn = in_function or isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef)
            if isinstance(child, ast.Import):
                out.extend(Import(module, a.name, (), child.lineno, in_function)
                           for a in child.names if a.name.split(".")[0] == PACKAGE)
            elif isinstance(child, ast.ImportFrom):
                target = _resolve(module, path.name == "__init__.py", child.level, child.module)
                if target.split(".")[0] != PACKAGE:
                    continue
                subs = [a.name for a in child.names if f"{target}.{a.name}" in MODULES]
                names = tuple(a.name for a in child.names if a.name not in subs)
                out.extend(Import(module, f"{target}.{s}", (), child.lineno, in_function)
                           for s in subs)
                if names:
                    out.append(Import(module, target, names, child.lineno, in_function))
            visit(child, fn)

    visit(tree, False)
    return out


IMPORTS = [i for m in MODULES for i in imports_of(m)]


def cycles() -> list[list[str]]:
    """The import graph's strongly connected components with more than one module (Tarjan)."""
    graph: dict[str, set[str]] = {m: set() for m in MODULES}
    for i in IMPORTS:
        if i.target in MODULES and i.target != i.module:
            graph[i.module].add(i.target)
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    found: list[list[str]] = []
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on.add(root)
        while work:
            v, it = work[-1]
            for w in it:
                if w not in index:
                    index[w] = low[w] = len(index)
                    stack.append(w)
                    on.add(w)
                    work.append((w, iter(sorted(graph[w]))))
                    break
                if w in on:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[v])
                if low[v] == index[v]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on.discard(w)
                        comp.append(w)
                        if w == v:
                            break
                    if len(comp) > 1:
                        found.append(sorted(comp))
    return found


def where(i: Import) -> str:
    return f"{MODULES[i.module].relative_to(ROOT.parent)}:{i.line}"


def test_no_module_imports_one_that_imports_it_back():
    found = cycles()
    assert not found, "import cycles:\n" + "\n".join(" <-> ".join(c) for c in found)


def test_few_function_level_imports_of_own_modules():
    inside = [i for i in IMPORTS if i.in_function and not i.module.startswith(NOT_COUNTED)]
    assert len(inside) <= MAX_FUNCTION_IMPORTS, (
        f"{len(inside)} function-level imports of {PACKAGE} modules (at most "
        f"{MAX_FUNCTION_IMPORTS}; move them to the top unless a heavy optional library is "
        "behind them):\n" + "\n".join(f"  {where(i)} {i.target}" for i in inside))


def test_no_private_name_is_imported_from_another_module():
    private = [(i, n) for i in IMPORTS for n in i.names
               if n.startswith("_") and not n.startswith("__")]
    assert not private, "private names imported across modules (make them public):\n" + \
        "\n".join(f"  {where(i)} {i.target}.{n}" for i, n in private)


@pytest.mark.parametrize("source, want", [
    ("from hltl_env.spec import model\n", ["hltl_env.spec.model"]),
    ("def f():\n    from hltl_env.logic import parse\n", ["hltl_env.logic"]),
])
def test_the_reader_resolves_submodules_and_names(tmp_path, source, want, monkeypatch):
    pkg = tmp_path / "hltl_env"
    (pkg / "spec").mkdir(parents=True)
    (pkg / "logic").mkdir()
    for f in ("__init__.py", "spec/__init__.py", "spec/model.py", "logic/__init__.py"):
        (pkg / f).write_text("")
    (pkg / "m.py").write_text(source)
    monkeypatch.setattr(__import__(__name__, fromlist=["x"]), "ROOT", pkg)
    monkeypatch.setattr(__import__(__name__, fromlist=["x"]), "MODULES",
                        {module_name(p): p for p in pkg.rglob("*.py")})
    assert [i.target for i in imports_of("hltl_env.m")] == want
