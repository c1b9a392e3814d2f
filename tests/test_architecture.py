"""The layout DESIGN.md draws: layers that import only downwards, no import circle, and
no source file over 400 lines.

The import graph is read from the source with `ast`, never by importing it. The graph
(and the circle test) holds the module-level imports (also those under a module-level
``if`` or ``try``). Imports inside functions run when the function does; they too must
go downwards (`lazy_imports`), except in the one documented exception, `Robot`'s facade
methods (`FACADE`). Imports under ``if TYPE_CHECKING:`` never run and are left out.
"""

from __future__ import annotations

import ast
import warnings
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"

#: DESIGN.md's layers, bottom to top: a module imports only from its own layer or a
#: lower one. A name is the first component below ``dharm`` (a package or a module).
#: `_repr`, `_version` and `_views` (the table of views `viz` registers for lower layers'
#: results) are private helpers beside `errors`; `todh` (a Robot's DH
#: description) takes a Robot, so it sits above `robot`, beside `diagnostics`.
#: `parallel` (the chunked map on an executor) is not in DESIGN.md: singularity's scan and
#: catalogue and learn's data sets use it, so it sits below them, not in `distributed`.
LAYERS: tuple[tuple[str, ...], ...] = (
    ("kernels",),
    ("errors", "_repr", "_version", "_views"),
    ("checks",),
    ("parallel",),
    ("se3",),
    ("dh",),
    ("robot",),
    ("diagnostics", "todh"),
    ("models",),
    ("io",),
    ("ik",),
    ("singularity",),
    ("motion",),
    ("calibrate",),
    ("bringup",),
    ("learn",),
    ("distributed",),
    ("viz",),
    ("app",),
    ("cli",),
)
#: The package root (the public facade) and ``python -m dharm`` stand above every layer.
TOP = ("dharm", "dharm.__main__")


# ----------------------------------------------------------------------------- the graph
def modules(src: Path, package: str = "dharm") -> dict[str, tuple[Path, bool]]:
    """Return {dotted module name: (file, is a package __init__)} below src/package."""
    out = {}
    for path in sorted((src / package).rglob("*.py")):
        parts = list(path.relative_to(src).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        if is_package:
            parts = parts[:-1]
        out[".".join(parts)] = (path, is_package)
    return out


def _module_level(tree: ast.Module):
    # Import statements that run when the module is imported: the top level, and the
    # bodies of module-level if/try blocks; not functions or classes, not TYPE_CHECKING.
    todo = list(tree.body)
    while todo:
        node = todo.pop(0)
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        elif isinstance(node, ast.If):
            if "TYPE_CHECKING" in ast.unparse(node.test):
                todo[:0] = node.orelse
            else:
                todo[:0] = node.body + node.orelse
        elif isinstance(node, ast.Try):
            handlers = [s for h in node.handlers for s in h.body]
            todo[:0] = node.body + handlers + node.orelse + node.finalbody


def _targets(name: str, is_package: bool, node, known, package: str) -> list[str]:
    # The modules of `package` an import statement loads: `from a import b` loads a.b
    # when that is a module, else a itself.
    if isinstance(node, ast.Import):
        return [a.name for a in node.names if a.name.split(".")[0] == package]
    if node.level:
        base = name.split(".") if is_package else name.split(".")[:-1]
        base = base[: len(base) - (node.level - 1)]
        origin = ".".join(base + ([node.module] if node.module else []))
    else:
        origin = node.module or ""
        if origin.split(".")[0] != package:
            return []
    return [f"{origin}.{a.name}" if f"{origin}.{a.name}" in known else origin for a in node.names]


def import_graph(src: Path, package: str = "dharm") -> dict[str, dict[str, int]]:
    """Return {module: {imported module: line}} for the module-level imports of `package`."""
    known = modules(src, package)
    graph: dict[str, dict[str, int]] = {}
    for name, (path, is_package) in known.items():
        edges: dict[str, int] = {}
        for node in _module_level(ast.parse(path.read_text(encoding="utf-8"))):
            for target in _targets(name, is_package, node, known, package):
                if target != name:
                    edges.setdefault(target, node.lineno)
        graph[name] = edges
    return graph


def circles(graph: dict[str, dict[str, int]]) -> list[list[str]]:
    """Return one closed import path for each group of modules that import each other."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    groups: list[list[str]] = []

    def visit(v: str) -> None:  # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, {}):
            if w not in graph:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                groups.append(group)

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return [_closed_path(graph, sorted(g)) for g in groups]


def _closed_path(graph, group: list[str]) -> list[str]:
    # A shortest way from the group's first module back to itself, inside the group.
    start, members = group[0], set(group)
    paths, seen = [[start]], {start}
    while paths:
        path = paths.pop(0)
        for w in sorted(graph[path[-1]]):
            if w == start:
                return [*path, start]
            if w in members and w not in seen:
                seen.add(w)
                paths.append([*path, w])
    return group


def layer(name: str) -> int:
    """Return the index in LAYERS of a dotted module name (TOP ones above all)."""
    if name in TOP:
        return len(LAYERS)
    first = name.split(".")[1]
    for i, names in enumerate(LAYERS):
        if first in names:
            return i
    raise KeyError(name)


def upward(graph: dict[str, dict[str, int]], known, src: Path = SRC) -> list[str]:
    """Return 'file:line: a imports b, a higher layer' for every import up the layers."""
    out = []
    for a, edges in sorted(graph.items()):
        for b, line in sorted(edges.items()):
            if layer(b) > layer(a):
                path = known[a][0].relative_to(src)
                out.append(f"{path}:{line}: {a} imports {b}, a higher layer")
    return out


#: DESIGN.md's one exception to the layers: `Robot`'s facade methods import lazily from
#: the layers above the model. DESIGN.md names `ik`, `from_urdf`, `parallel_index` and
#: `check`; the other methods of its public API on `Robot` that reach up the same way are
#: `ik_solver`, `ik_all`, `ik_path` (the IK front end), `to_dh` (`todh`) and the
#: `watched` property (the pairs found from the geometry, `singularity.watched`).
FACADE: dict[str, tuple[str, ...]] = {
    "dharm.robot.model": (
        "Robot.from_urdf",
        "Robot.ik",
        "Robot.ik_solver",
        "Robot.ik_all",
        "Robot.ik_path",
        "Robot.parallel_index",
        "Robot.to_dh",
        "Robot.check",
        "Robot.watched",
    ),
}


def _nested_imports(tree: ast.Module):
    # (qualified name of the function, import) for every import inside a function or a
    # class body, outside TYPE_CHECKING blocks: what runs later than the module's import.
    def walk(node, scope):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
                for s in child.orelse:
                    yield from walk_one(s, scope)
                continue
            yield from walk_one(child, scope)

    def walk_one(node, scope):
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            if scope:
                yield ".".join(scope), node
            return
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            yield from walk(node, [*scope, node.name])
        else:
            yield from walk(node, scope)

    yield from walk(tree, [])


def lazy_imports(src: Path, package: str = "dharm") -> list[tuple[str, str, str, int]]:
    """Return (module, function, imported module, line) for every function-level import."""
    known = modules(src, package)
    out = []
    for name, (path, is_package) in known.items():
        for scope, node in _nested_imports(ast.parse(path.read_text(encoding="utf-8"))):
            for target in _targets(name, is_package, node, known, package):
                if target != name:
                    out.append((name, scope, target, node.lineno))
    return out


def lazy_upward(found, known, src: Path = SRC, facade=None) -> list[str]:
    """Return 'file:line: a.f imports b, a higher layer' for each upward function-level import.

    The `facade` functions ({module: qualified names}, default `FACADE`) are exempt.
    """
    facade = FACADE if facade is None else facade
    out = []
    for a, scope, b, line in sorted(found):
        if layer(b) > layer(a) and scope not in facade.get(a, ()):
            path = known[a][0].relative_to(src)
            out.append(f"{path}:{line}: {a}.{scope} imports {b}, a higher layer")
    return out


# ----------------------------------------------------------------------------- the tests
GRAPH = import_graph(SRC)
KNOWN = modules(SRC)


def test_every_module_has_a_layer():
    unplaced = []
    for name in KNOWN:
        try:
            layer(name)
        except KeyError:
            unplaced.append(name)
    assert not unplaced, f"place these in LAYERS (as DESIGN.md does): {unplaced}"


def test_no_import_circle():
    found = circles(GRAPH)
    assert not found, "import circles: " + "; ".join(" → ".join(c) for c in found)


def test_layers_import_only_downwards():
    found = upward(GRAPH, KNOWN)
    assert not found, "upward imports:\n" + "\n".join(found)


def test_function_level_imports_go_downwards_too():
    # A lazy import is still a dependency: only Robot's facade methods may reach up.
    found = lazy_upward(lazy_imports(SRC), KNOWN)
    assert not found, "upward imports inside functions:\n" + "\n".join(found)


def test_the_facade_exception_lists_only_functions_that_exist():
    # A renamed or removed facade method must leave FACADE too (no stale exemption).
    scopes = {(a, scope) for a, scope, _, _ in lazy_imports(SRC)}
    stale = [(m, f) for m, names in FACADE.items() for f in names if (m, f) not in scopes]
    assert not stale, f"FACADE names functions with no lazy import: {stale}"


def test_the_graph_sees_the_imports_it_should():
    # The graph reads relative, absolute and `from package import module` forms.
    assert "dharm.robot" in GRAPH["dharm"]
    assert "dharm.kernels._jit" in GRAPH["dharm.kernels.chain"]
    assert all(t.startswith("dharm") for edges in GRAPH.values() for t in edges)


@pytest.fixture
def toy(tmp_path):
    # A package with a circle motion ↔ viz (one import relative, under try), an
    # upward import from kernels, lazy upward imports inside a function and a method, and
    # TYPE_CHECKING imports.
    pkg = tmp_path / "dharm"
    (pkg / "kernels").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "kernels" / "__init__.py").write_text("")
    (pkg / "kernels" / "k.py").write_text("from dharm.robot import Robot\n")
    (pkg / "robot.py").write_text(
        "from typing import TYPE_CHECKING\n"
        "if TYPE_CHECKING:\n    from dharm.cli import app\n"
        "def f():\n    from dharm.viz import plot\n"
        "class Robot:\n"
        "    def ik(self):\n        from . import motion\n"
        "    def g(self):\n        if TYPE_CHECKING:\n            import dharm.cli\n"
    )
    (pkg / "motion.py").write_text("try:\n    from . import viz\nexcept ImportError:\n    pass\n")
    (pkg / "viz.py").write_text("import dharm.motion\n")
    return tmp_path


def test_a_circle_and_an_upward_import_are_found(toy):
    graph = import_graph(toy)
    assert circles(graph) == [["dharm.motion", "dharm.viz", "dharm.motion"]]
    assert graph["dharm.kernels.k"] == {"dharm.robot": 1}
    assert graph["dharm.robot"] == {}  # lazy and TYPE_CHECKING imports do not count
    assert upward(graph, modules(toy), toy) == [
        "dharm/kernels/k.py:1: dharm.kernels.k imports dharm.robot, a higher layer",
        "dharm/motion.py:2: dharm.motion imports dharm.viz, a higher layer",
    ]


def test_an_upward_import_inside_a_function_is_found(toy):
    found = lazy_imports(toy)
    assert sorted(found) == [
        ("dharm.robot", "Robot.ik", "dharm.motion", 8),
        ("dharm.robot", "f", "dharm.viz", 5),
    ]
    known = modules(toy)
    assert lazy_upward(found, known, toy, facade={}) == [
        "dharm/robot.py:8: dharm.robot.Robot.ik imports dharm.motion, a higher layer",
        "dharm/robot.py:5: dharm.robot.f imports dharm.viz, a higher layer",
    ]
    # A facade method is the documented exception; a plain function is not.
    assert lazy_upward(found, known, toy, facade={"dharm.robot": ("Robot.ik",)}) == [
        "dharm/robot.py:5: dharm.robot.f imports dharm.viz, a higher layer",
    ]


# ----------------------------------------------------------------------------- file size
#: No source file over this many lines (STYLE.md: one concept per module).
MAX_LINES = 400

#: ALLOW-LIST, for the lead to see: files still over MAX_LINES when this test landed
#: (21 Dec, 13:30 UTC), each with the helper that was splitting it. It is not a skip: a
#: file over the limit that is not listed fails, and a listed file that has come under
#: the limit is reported (a warning) so that its line is removed.
OVER_LIMIT: dict[str, str] = {}


def _line_counts(src: Path = SRC) -> dict[str, int]:
    return {
        str(path.relative_to(src)): len(path.read_text(encoding="utf-8").splitlines())
        for path in sorted((src / "dharm").rglob("*.py"))
    }


def test_no_source_file_over_the_limit():
    counts = _line_counts()
    over = {name: n for name, n in counts.items() if n > MAX_LINES and name not in OVER_LIMIT}
    assert not over, f"files over {MAX_LINES} lines (split them by concept): {over}"
    done = sorted(name for name in OVER_LIMIT if counts.get(name, 0) <= MAX_LINES)
    if done:
        warnings.warn(f"now within {MAX_LINES} lines, remove from OVER_LIMIT: {done}", stacklevel=1)


def test_the_line_count_sees_a_long_file(tmp_path):
    (tmp_path / "dharm").mkdir()
    (tmp_path / "dharm" / "long.py").write_text("x = 1\n" * (MAX_LINES + 1))
    (tmp_path / "dharm" / "short.py").write_text("x = 1\n" * MAX_LINES)
    assert _line_counts(tmp_path) == {"dharm/long.py": MAX_LINES + 1, "dharm/short.py": MAX_LINES}
