"""The shape of the tree (issue 15): imports run down the stage order, no cycles, small files.

The stage table and the size exceptions live in ``docs/architecture.md``; this
test reads them from there, so the doc and the check cannot drift.  Imports
are read with :mod:`ast` (module level and inside functions; imports under
``if TYPE_CHECKING:`` are excluded, they never run).
"""

from __future__ import annotations

import ast
import re
from functools import lru_cache
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PKG = ROOT / "postproc"
DOC = ROOT / "docs" / "architecture.md"

#: upward imports (source module, target module) inside rooms another engineer is
#: rebuilding this session; each names why and where it goes.  The lead removes them.
KNOWN_EXCEPTIONS: dict[tuple[str, str], str] = {
    ("postproc.parse.gcode", "postproc.dialects"):
        "resolve_dialect: a Dialect holds its read rules beside its write rules (the parent "
        "plus its differences, both directions), and --input-dialect auto detects one among "
        "every registered dialect from the file's head; a caller-passed rules object is the "
        "fix (every read_program/read_text caller above stage 8), not done (issue 15)",
}


# -- reading the doc -------------------------------------------------------------------------

def _doc_section(title: str) -> str:
    text = DOC.read_text(encoding="utf-8")
    m = re.search(rf"^## {re.escape(title)}\s*$(.*?)(?=^## |\Z)", text, re.M | re.S)
    assert m, f"docs/architecture.md has no '## {title}' section"
    return m.group(1)


def _table_rows(section: str) -> list[list[str]]:
    rows = []
    for line in section.splitlines():
        if line.startswith("|") and not re.match(r"^\|\s*-", line):
            rows.append([c.strip() for c in line.strip().strip("|").split("|")])
    return rows[1:]                                # drop the header


def stage_table() -> dict[str, int]:
    """module prefix -> rank, from the ``## Stages`` table (rank, stage, modules)."""
    out = {}
    for rank, _stage, modules, *_ in _table_rows(_doc_section("Stages")):
        for mod in re.findall(r"`([\w.]+)`", modules):
            assert mod not in out, f"{mod} listed twice in the stage table"
            out[mod] = int(rank)
    return out


def size_exceptions() -> dict[str, str]:
    """``path`` or ``path::function`` -> reason, from ``## Size exceptions``."""
    out = {}
    for what, reason, *_ in _table_rows(_doc_section("Size exceptions")):
        out[what.strip("`")] = reason
    return out


# -- reading the code ------------------------------------------------------------------------

@lru_cache(maxsize=1)
def modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PKG.rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _type_checking_nodes(tree: ast.AST) -> set[int]:
    skip = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If):
            t = node.test
            if (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or \
                    (isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING"):
                for sub in node.body:
                    skip.update(id(n) for n in ast.walk(sub))
    return skip


def _targets(mod: str, path: Path, node, known: dict[str, Path]) -> list[str]:
    if isinstance(node, ast.Import):
        names = [a.name for a in node.names]
    else:
        if node.level:
            pkg = mod.split(".") if path.name == "__init__.py" else mod.split(".")[:-1]
            pkg = pkg[:len(pkg) - (node.level - 1)]
            base = ".".join(pkg + ([node.module] if node.module else []))
        else:
            base = node.module or ""
        names = [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base
                 for a in node.names]
    out = []
    for name in names:
        while name and name not in known:
            name = name.rpartition(".")[0]
        if name and name != mod:
            out.append(name)
    return out


@lru_cache(maxsize=1)
def import_graph() -> dict[str, dict[str, int]]:
    """module -> {imported postproc module: first line}."""
    known = modules()
    graph: dict[str, dict[str, int]] = {m: {} for m in known}
    for mod, path in known.items():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        skip = _type_checking_nodes(tree)
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)) and id(node) not in skip:
                for target in _targets(mod, path, node, known):
                    graph[mod].setdefault(target, node.lineno)
    return graph


def rank_of(mod: str, table: dict[str, int]) -> int | None:
    """The stage of the longest listed prefix of ``mod`` (``postproc`` itself matches only
    the package's ``__init__``, so a new top-level module must get a row)."""
    if mod == "postproc":
        return table.get(mod)
    while "." in mod:
        if mod in table:
            return table[mod]
        mod = mod.rpartition(".")[0]
    return None


def cycles(graph: dict[str, dict[str, int]]) -> list[list[str]]:
    """Strongly connected components of more than one node (Tarjan, iterative)."""
    index, low, on, stack, out, counter = {}, {}, set(), [], [], [0]
    for start in graph:
        if start in index:
            continue
        work = [(start, iter(graph[start]))]
        index[start] = low[start] = counter[0]
        counter[0] += 1
        stack.append(start)
        on.add(start)
        while work:
            node, it = work[-1]
            for nxt in it:
                if nxt not in index:
                    index[nxt] = low[nxt] = counter[0]
                    counter[0] += 1
                    stack.append(nxt)
                    on.add(nxt)
                    work.append((nxt, iter(graph.get(nxt, ()))))
                    break
                if nxt in on:
                    low[node] = min(low[node], index[nxt])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    comp = []
                    while True:
                        n = stack.pop()
                        on.discard(n)
                        comp.append(n)
                        if n == node:
                            break
                    if len(comp) > 1:
                        out.append(sorted(comp))
    return out


def _unit(mod: str, known: dict[str, Path]) -> str:
    """The package (``postproc.emit``) or top-level module (``postproc.pipeline``) of ``mod``."""
    parts = mod.split(".")
    return ".".join(parts[:2])


# -- the checks ------------------------------------------------------------------------------

def test_every_module_has_a_stage():
    table = stage_table()
    missing = [m for m in modules() if rank_of(m, table) is None]
    assert not missing, f"modules with no row in docs/architecture.md ## Stages: {missing}"


def upward_imports(graph, table) -> list[str]:
    bad = []
    for mod, targets in graph.items():
        for target, line in targets.items():
            if (mod, target) in KNOWN_EXCEPTIONS:
                continue
            if rank_of(mod, table) is None or rank_of(target, table) is None:
                continue                   # test_every_module_has_a_stage names them
            if rank_of(target, table) > rank_of(mod, table):
                bad.append(f"{modules()[mod].relative_to(ROOT)}:{line}: {mod} "
                           f"(stage {rank_of(mod, table)}) imports {target} "
                           f"(stage {rank_of(target, table)})")
    return bad


def test_imports_run_down_the_stages():
    bad = upward_imports(import_graph(), stage_table())
    assert not bad, "imports against the stage order:\n" + "\n".join(bad)


def test_known_exceptions_are_still_needed():
    graph = import_graph()
    stale = [k for k in KNOWN_EXCEPTIONS if k[1] not in graph.get(k[0], {})]
    assert not stale, f"remove these from KNOWN_EXCEPTIONS, the import is gone: {stale}"


def _without_exceptions(graph):
    return {m: {t: n for t, n in ts.items() if (m, t) not in KNOWN_EXCEPTIONS}
            for m, ts in graph.items()}


def test_no_circular_imports_between_modules():
    found = cycles(_without_exceptions(import_graph()))
    assert not found, f"circular imports: {found}"


def test_no_circular_imports_between_packages():
    known = modules()
    graph: dict[str, dict[str, int]] = {}
    for mod, targets in _without_exceptions(import_graph()).items():
        unit = _unit(mod, known)
        graph.setdefault(unit, {})
        for target in targets:
            if _unit(target, known) != unit:
                graph[unit].setdefault(_unit(target, known), 1)
    found = cycles(graph)
    assert not found, f"circular imports between packages: {found}"


def test_the_checker_sees_an_upward_and_a_circular_import():
    """The checks can fail: a made-up graph with one upward edge and one cycle."""
    table = {"postproc.model": 0, "postproc.cli": 9}
    assert rank_of("postproc.cli.sub", table) == 9
    assert cycles({"a": {"b": 1}, "b": {"a": 1}, "c": {"a": 1}}) == [["a", "b"]]
    assert cycles({"a": {"b": 1}, "b": {}}) == []


# -- sizes -----------------------------------------------------------------------------------

MAX_MODULE_LINES = 600
MAX_FUNCTION_LINES = 80


def _functions(tree: ast.AST, prefix: str = ""):
    """``(qualified name, lines)`` of every function, methods and nested ones included."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            name = prefix + node.name
            yield name, node.end_lineno - node.lineno + 1
            yield from _functions(node, name + ".")
        elif isinstance(node, ast.ClassDef):
            yield from _functions(node, prefix + node.name + ".")
        else:
            yield from _functions(node, prefix)


def oversized() -> list[str]:
    """``path`` (modules) and ``path::function`` over the limits."""
    out = []
    for path in modules().values():
        rel = path.relative_to(ROOT).as_posix()
        text = path.read_text(encoding="utf-8")
        if len(text.splitlines()) > MAX_MODULE_LINES:
            out.append(rel)
        out += [f"{rel}::{name}" for name, n in _functions(ast.parse(text))
                if n > MAX_FUNCTION_LINES]
    return out


def test_no_module_or_function_over_the_limits_but_those_the_doc_explains():
    allowed = size_exceptions()
    bad = [w for w in oversized() if w not in allowed]
    assert not bad, (f"over {MAX_MODULE_LINES} lines (module) or {MAX_FUNCTION_LINES} "
                     f"(function), not in docs/architecture.md ## Size exceptions: {bad}")


def test_size_exceptions_are_still_needed():
    stale = set(size_exceptions()) - set(oversized())
    assert not stale, f"remove from docs/architecture.md ## Size exceptions: {sorted(stale)}"


def test_the_size_check_counts_nested_functions_and_methods():
    tree = ast.parse("class A:\n    def f(self):\n        def g():\n            pass\n")
    assert dict(_functions(tree)) == {"A.f": 3, "A.f.g": 2}
