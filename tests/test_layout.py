"""The package layout: no import cycle anywhere, the planner independent of MuJoCo, Rerun
and the sweep and cluster libraries (statically and at run time), a docstring on every
package, and a public API whose names all exist."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest
from support import ROOT

PACKAGES = [p for p in ("planner", "validate", "cli", "sweep") if (ROOT / p).is_dir()]
#: What the planner may never import (the layers above it and their libraries).
FORBIDDEN_IN_PLANNER = (
    "mujoco",
    "rerun",
    "trimesh",
    "ray",
    "pyarrow",
    "matplotlib",
    "validate",
    "cli",
    "sweep",
)


def _modules() -> dict[str, Path]:
    out = {}
    for pkg in PACKAGES:
        for f in (ROOT / pkg).rglob("*.py"):
            name = ".".join(f.relative_to(ROOT).with_suffix("").parts)
            out[name.removesuffix(".__init__")] = f
    return out


MODULES = _modules()


def _imports(name: str, path: Path) -> set[str]:
    """Every module ``name`` imports, anywhere in its file (functions included), with
    relative imports resolved; ``from a import b`` counts ``a`` and ``a.b``."""
    here = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = here.split(".")
                parts = parts[: len(parts) - node.level + 1]
                base = ".".join(parts + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            out.add(base)
            out.update(f"{base}.{a.name}" for a in node.names)
    return out


def _graph() -> dict[str, set[str]]:
    """Edges between the project's own modules (a package's own submodules excepted: a
    package importing its parts is not a cycle through them)."""
    graph = {}
    for name, path in MODULES.items():
        deps = {d for d in _imports(name, path) if d in MODULES and d != name}
        graph[name] = {d for d in deps if not name.startswith(d + ".")}
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_the_walk_sees_every_package_and_a_known_edge():
    graph = _graph()
    assert {"planner", "validate", "cli"} <= set(PACKAGES)
    assert len(MODULES) > 50
    # A known edge, so an empty graph cannot pass the cycle test.
    assert "planner.model.arm" in graph["planner.model.dynamics"]


def test_a_planted_cycle_is_found():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_no_import_cycle():
    assert _cycles(_graph()) == []


def test_the_planner_imports_nothing_from_the_layers_above():
    bad = {
        (name, dep)
        for name, path in MODULES.items()
        if name.split(".")[0] == "planner"
        for dep in _imports(name, path)
        if dep.split(".")[0] in FORBIDDEN_IN_PLANNER
    }
    assert not bad


def test_planning_loads_none_of_them_at_run_time():
    code = (
        "import sys, planner\n"
        "planner.plan(planner.load_scenario('scenarios/paper_point_to_point.toml'))\n"
        f"bad = [m for m in {FORBIDDEN_IN_PLANNER!r} if m in sys.modules]\n"
        "print(bad)\n"
        "sys.exit(1 if bad else 0)\n"
    )
    r = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert r.returncode == 0, r.stdout + r.stderr


@pytest.mark.parametrize("name", sorted(n for n, p in MODULES.items() if p.name == "__init__.py"))
def test_every_package_says_what_it_holds(name):
    doc = ast.get_docstring(ast.parse(MODULES[name].read_text()))
    assert doc and len(doc.split()) >= 12, f"{name} needs a docstring placing it in the flow"


@pytest.mark.parametrize("package", ["planner", "validate"])
def test_the_public_api_names_exist(package):
    module = __import__(package)
    missing = [n for n in module.__all__ if not hasattr(module, n)]
    assert not missing
    assert len(module.__all__) == len(set(module.__all__))
