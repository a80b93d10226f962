"""The import graph of the package has no cycle: every ``import`` statement (module level or
inside a function) is parsed with ``ast`` and resolved to the postproc module it names."""

from __future__ import annotations

import ast
from pathlib import Path

import postproc

PACKAGE = Path(postproc.__file__).resolve().parent


def _modules() -> dict[str, Path]:
    """Module name → file, for every .py file of the package."""
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        found[".".join(parts)] = path
    return found


def import_graph() -> dict[str, set[str]]:
    """Module → the postproc modules it imports (a package's ``__init__`` counts as the package)."""
    modules = _modules()
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            targets = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")
                    base = base[: len(base) - (node.level - 1)]
                    source = ".".join(base + ([node.module] if node.module else []))
                else:
                    source = node.module or ""
                for alias in node.names:
                    submodule = f"{source}.{alias.name}"
                    targets.append(submodule if submodule in modules else source)
            for target in targets:
                while target and target not in modules:  # "postproc.x.attr" -> "postproc.x"
                    target = target.rpartition(".")[0]
                if target and target != name:
                    graph[name].add(target)
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` as a list of modules (first == last), or None."""
    state: dict[str, int] = {}  # 1 on the stack, 2 done
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt) :] + [nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state:
            found = visit(node)
            if found:
                return found
    return None


def test_the_graph_is_parsed():
    graph = import_graph()
    assert "postproc.pipeline" in graph and "postproc.writers.html" in graph
    assert "postproc.errors" in graph["postproc.pipeline"]
    # a relative "from . import x" names the submodule x
    assert "postproc.writers.gcode" in graph["postproc.writers.blocks"]


def test_cycle_finder_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set(), "c": {"a", "b"}}) is None


def test_postproc_imports_have_no_cycle():
    assert _cycle(import_graph()) is None


def test_writers_do_not_import_the_pipeline():
    graph = import_graph()
    for name, targets in graph.items():
        if name.startswith("postproc.writers"):
            assert "postproc.pipeline" not in targets, name


def test_only_the_plan_records_touch_the_plan_cache():
    for path in sorted(PACKAGE.rglob("*.py")):
        if path.name == "records.py" or "__pycache__" in path.parts:
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        touched = [n.lineno for n in ast.walk(tree) if isinstance(n, ast.Attribute) and n.attr == "_cache"]
        assert not touched, f"{path.relative_to(PACKAGE)}:{touched[0]} uses another module's _cache"
