"""The house rules of docs/architecture.md, checked on the source itself.

- imports run one way between layers (core < vibration, walking < fitting < uncertainty < plots
  < report, demo < cli), the two domains never import each other, and no import circle exists;
  the one exception: an analysis module may import a plot function lazily, inside a function
  (a result's ``.plot()``);
- a plot module never imports an analysis module (only the core: results, model, io, errors);
- no module over 800 lines, no function body (docstring excluded) over 100 lines;
- every dotted ``biodyn.…`` name quoted in the README and the docs is reachable after
  ``import biodyn`` by attribute access, as written.
"""

from __future__ import annotations

import ast
import importlib
import re
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
PACKAGE = SRC / "biodyn"

MAX_MODULE_LINES = 800
MAX_FUNCTION_LINES = 100

#: layer of each top-level part of the package (lower imports nothing higher)
LAYERS: dict[str, int] = {
    "errors": 0,
    "_validation": 0,
    "_progress": 0,
    "_malloc": 0,
    "_version": 0,
    "results": 0,
    "executors": 0,
    "data": 0,
    "io": 0,
    "kernels": 0,
    "model": 0,
    "models": 0,
    "vibration": 1,
    "walking": 1,
    "fitting": 2,
    "uncertainty": 3,
    "plots": 4,
    "report": 5,
    "report_sections": 5,
    "report_exposure": 5,
    "demo": 5,
    "cli": 6,
    "__main__": 7,
}
#: the two domains are siblings: neither imports the other
SIBLINGS = {frozenset({"vibration", "walking"})}


@dataclass(frozen=True)
class Edge:
    source: str
    target: str
    lazy: bool
    line: int


def _modules() -> dict[str, Path]:
    out = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(SRC).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


MODULES = _modules()


def _is_type_checking(node: ast.AST) -> bool:
    test = getattr(node, "test", None)
    return isinstance(node, ast.If) and (
        (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING")
        or (isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")
    )


def _edges(module: str, path: Path) -> list[Edge]:
    is_pkg = path.name == "__init__.py"
    edges: list[Edge] = []

    def resolve(node: ast.ImportFrom) -> str:
        if node.level == 0:
            return node.module or ""
        base = module.split(".") if is_pkg else module.split(".")[:-1]
        base = base[: len(base) - (node.level - 1)]
        return ".".join(base + ([node.module] if node.module else []))

    def visit(node: ast.AST, lazy: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if _is_type_checking(child):
                continue
            inner = lazy or isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef)
            if isinstance(child, ast.ImportFrom):
                target = resolve(child)
                if target.split(".")[0] == "biodyn":
                    for alias in child.names:
                        sub = f"{target}.{alias.name}"
                        name = sub if sub in MODULES else target
                        edges.append(Edge(module, name, inner, child.lineno))
            elif isinstance(child, ast.Import):
                for alias in child.names:
                    if alias.name.split(".")[0] == "biodyn":
                        edges.append(Edge(module, alias.name, inner, child.lineno))
            visit(child, inner)

    visit(ast.parse(path.read_text(encoding="utf-8")), False)
    return [e for e in edges if e.target != module]


EDGES = [e for m, p in sorted(MODULES.items()) for e in _edges(m, p)]


def _part(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def _allowed_lazy_plot(edge: Edge) -> bool:
    """A result's ``.plot()``: a lazy import of a plot module from below the plots layer."""
    return edge.lazy and _part(edge.target) == "plots" and LAYERS[_part(edge.source)] < 4


def test_every_module_has_a_layer():
    unknown = sorted({_part(m) for m in MODULES if m != "biodyn"} - LAYERS.keys())
    assert unknown == [], f"modules outside the layers of docs/architecture.md: {unknown}"


def test_imports_run_one_way_between_layers():
    bad = []
    for e in EDGES:
        if e.target == "biodyn":
            bad.append(f"{e.source}:{e.line} imports the package root (use the module itself)")
            continue
        src, dst = _part(e.source), _part(e.target)
        if e.source == "biodyn" or _allowed_lazy_plot(e):
            continue
        if LAYERS[dst] > LAYERS[src]:
            bad.append(f"{e.source}:{e.line} ({src}, layer {LAYERS[src]}) -> {e.target} ({dst})")
        if frozenset({src, dst}) in SIBLINGS:
            bad.append(f"{e.source}:{e.line} -> {e.target}: the domains are siblings")
    assert bad == [], "\n".join(bad)


def test_plot_modules_import_no_analysis():
    bad = [
        f"{e.source}:{e.line} -> {e.target}"
        for e in EDGES
        if _part(e.source) == "plots" and LAYERS[_part(e.target)] in (1, 2, 3)
    ]
    assert bad == [], "\n".join(bad)


def _cycle(edges: list[Edge]) -> list[str] | None:
    graph: dict[str, set[str]] = {}
    for e in edges:
        graph.setdefault(e.source, set()).add(e.target)
    state: dict[str, int] = {}
    stack: list[str] = []

    def dfs(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return [*stack[stack.index(nxt) :], nxt]
            if state.get(nxt) is None and (found := dfs(nxt)):
                return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if state.get(node) is None and (found := dfs(node)):
            return found
    return None


def test_no_import_circle():
    # every import counts, lazy ones too, except a result's lazy import of its plot function
    edges = [e for e in EDGES if not _allowed_lazy_plot(e) and e.source != "biodyn"]
    cycle = _cycle(edges)
    assert cycle is None, " -> ".join(cycle or [])


def test_the_cycle_check_finds_a_circle():
    edges = [Edge("a", "b", True, 1), Edge("b", "c", False, 1), Edge("c", "a", True, 1)]
    assert _cycle(edges) == ["a", "b", "c", "a"]
    assert _cycle(edges[:2]) is None


def test_module_sizes():
    big = {
        m: n
        for m, p in MODULES.items()
        if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_MODULE_LINES
    }
    assert big == {}, f"modules over {MAX_MODULE_LINES} lines: {big}"


def _body_lines(fn: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    body = fn.body
    first = body[0]
    if (
        isinstance(first, ast.Expr)
        and isinstance(first.value, ast.Constant)
        and isinstance(first.value.value, str)
    ):
        if len(body) == 1:
            return 0
        first = body[1]
    return (fn.end_lineno or fn.lineno) - first.lineno + 1


def test_function_sizes():
    long = []
    for m, p in MODULES.items():
        for node in ast.walk(ast.parse(p.read_text(encoding="utf-8"))):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                if (n := _body_lines(node)) > MAX_FUNCTION_LINES:
                    long.append(f"{m}:{node.lineno} {node.name} ({n} lines)")
    assert long == [], f"function bodies over {MAX_FUNCTION_LINES} lines:\n" + "\n".join(long)


def test_body_lines_skip_the_docstring():
    fn = ast.parse('def f():\n    """doc\n\n    more"""\n    a = 1\n    return a\n').body[0]
    assert isinstance(fn, ast.FunctionDef)
    assert _body_lines(fn) == 2


# ------------------------------------------------------------- names the docs quote
_DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md")), ROOT / "docs" / "tutorial.py"]
_NAME = re.compile(r"(?<![\w./-])biodyn(?:\.[A-Za-z_]\w*)+")
#: not Python names: a command's name in prose, files
_NOT_NAMES = re.compile(r"\.(toml|csv|md|py|html|json|npz|txt|mot|c3d)$|__mutmut_|\u01c1")


def _quoted_names() -> dict[str, str]:
    names: dict[str, str] = {}
    for doc in _DOCS:
        text = doc.read_text(encoding="utf-8")
        for match in _NAME.finditer(text):
            name = match.group(0)
            if text.startswith("*", match.end()):  # a glob of mutmut's mutant names
                continue
            if not _NOT_NAMES.search(name):
                names.setdefault(name, doc.relative_to(ROOT).as_posix())
    return names


QUOTED = _quoted_names()


def _reachable(name: str) -> bool:
    obj = importlib.import_module("biodyn")
    for attr in name.split(".")[1:]:
        if not hasattr(obj, attr):
            return False
        obj = getattr(obj, attr)
    return True


def test_docs_quote_names():
    # the check below has something to check: the README alone quotes a dozen names
    assert len(QUOTED) > 40


@pytest.mark.parametrize("name", sorted(QUOTED))
def test_quoted_name_is_reachable_after_import_biodyn(name):
    assert _reachable(name), f"{QUOTED[name]} quotes {name}, which `import biodyn` does not reach"


def test_reachability_check_can_fail():
    assert _reachable("biodyn.vibration.exposure.foot_acceleration")
    assert not _reachable("biodyn.exposure.foot_acceleration")  # the function, not the module
