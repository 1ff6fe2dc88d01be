"""The shape rules of docs/design.md, checked on the source: package boundaries, what may sit at
the package roots, no private imports across modules, no import cycles (imports inside functions
included), no submodule importing its own package's ``__init__``, module and function sizes."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("epso", "sim")
MAX_MODULE_LINES = 400
MAX_FUNCTION_LINES = 60
EPSO_GROUND_FLOOR = frozenset({"errors", "files", "geometry", "metrics", "palette", "params", "paths",
                               "plan_figure", "registry", "versions"})
"""The only modules at the root of epso/: what every room of epso shares (docs/design.md "Layout")."""


def _modules() -> dict[str, Path]:
    """Dotted module name -> file, for every module of the project's packages."""
    out: dict[str, Path] = {}
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = path
    return out


MODULES = _modules()


def _resolve(module: str, node: ast.ImportFrom) -> str:
    """The absolute module an ``ImportFrom`` names (relative imports resolved against ``module``)."""
    if not node.level:
        return node.module or ""
    is_pkg = MODULES[module].name == "__init__.py"
    base = module.split(".") if is_pkg else module.split(".")[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join([*base, node.module] if node.module else base)


def _imports(module: str, top_level_only: bool) -> list[tuple[str, list[str], int]]:
    """(imported module, names taken from it, line) for each import statement of ``module``."""
    tree = ast.parse(MODULES[module].read_text())
    nodes = list(ast.walk(tree))
    if top_level_only:  # what runs at import: top-level statements, not functions or `if TYPE_CHECKING:`
        nodes = [n for stmt in tree.body if not _deferred(stmt) for n in ast.walk(stmt)]
    out = []
    for node in nodes:
        if isinstance(node, ast.Import):
            out.extend((alias.name, [], node.lineno) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            out.append((_resolve(module, node), [a.name for a in node.names], node.lineno))
    return out


def _deferred(stmt: ast.stmt) -> bool:
    """A top-level statement whose imports do not run at import time (functions, type-checking blocks)."""
    if isinstance(stmt, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
        return True
    return isinstance(stmt, ast.If) and "TYPE_CHECKING" in ast.unparse(stmt.test)


def _project(name: str) -> bool:
    return name.split(".")[0] in PACKAGES


def test_the_module_list_is_real() -> None:
    assert "epso.scenario" in MODULES and "sim.scene" in MODULES and len(MODULES) > 20


def test_epso_never_imports_mujoco_rerun_or_sim() -> None:
    bad = []
    for module in MODULES:
        if not module.startswith("epso"):
            continue
        for target, _names, line in _imports(module, top_level_only=False):
            if target.split(".")[0] in ("mujoco", "rerun", "sim"):
                bad.append(f"{module}:{line} imports {target}")
    assert not bad, "\n".join(bad)


def test_importing_all_of_epso_loads_no_mujoco_or_rerun() -> None:
    names = [m for m in MODULES if m.startswith("epso")]
    code = (f"import sys, importlib\nfor m in {names!r}: importlib.import_module(m)\n"
            "bad = [m for m in ('mujoco', 'rerun', 'sim') if m in sys.modules]\n"
            "sys.exit(', '.join(bad) if bad else 0)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr


def test_no_module_imports_a_private_name_from_another_module() -> None:
    bad = []
    for module in MODULES:
        for target, names, line in _imports(module, top_level_only=False):
            if not _project(target) or target == module:
                continue
            private = [n for n in names if n.startswith("_") and not n.startswith("__")]
            private_module = [p for p in target.split(".") if p.startswith("_") and not p.startswith("__")]
            if private or private_module:
                bad.append(f"{module}:{line} imports {private or target} from {target}")
    assert not bad, "\n".join(bad)


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of ``graph`` as a list of modules, or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state and (found := visit(node)):
            return found
    return None


def _module_of(target: str, names: list[str]) -> set[str]:
    """The project modules an import statement loads (``from pkg import mod`` names a module)."""
    out = {target} if target in MODULES else set()
    out |= {f"{target}.{n}" for n in names if f"{target}.{n}" in MODULES}
    return out


def _graph() -> dict[str, set[str]]:
    """Module -> the project modules it imports anywhere (top level, functions, type-checking blocks)."""
    graph: dict[str, set[str]] = {}
    for module in MODULES:
        deps: set[str] = set()
        for target, names, _line in _imports(module, top_level_only=False):
            if _project(target):
                deps |= _module_of(target, names)
        graph[module] = deps - {module}
    return graph


def test_no_import_cycles_counting_imports_inside_functions() -> None:
    """An import deferred into a function still ties two modules both ways: no circle of any kind."""
    cycle = _cycle(_graph())
    assert cycle is None, " -> ".join(cycle or [])


def _room(module: str) -> str:
    """The package a module belongs to (``sim.trial``, ``epso.maps``; a ground-floor module is its own)."""
    return ".".join(module.split(".")[:2])


def test_no_two_packages_import_each_other() -> None:
    """Packages form floors: sim.sweep may use sim.trial, never the reverse (nor sweep <-> report)."""
    rooms: dict[str, set[str]] = {}
    for module, deps in _graph().items():
        rooms.setdefault(_room(module), set()).update(_room(d) for d in deps if _room(d) != _room(module))
    both = sorted({tuple(sorted((a, b))) for a, bs in rooms.items() for b in bs if a in rooms.get(b, ())})
    assert not both, f"packages importing each other: {both}"


def test_no_submodule_imports_its_own_package_init() -> None:
    """A package's __init__ re-exports its submodules; a submodule importing it back is a circle."""
    bad = []
    for module, path in MODULES.items():
        if path.name == "__main__.py":  # ``python -m sim.cli`` runs after the package: its entry point
            continue
        for target, _names, line in _imports(module, top_level_only=False):
            if target in MODULES and MODULES[target].name == "__init__.py" and module.startswith(target + "."):
                bad.append(f"{module}:{line} imports its package {target}")
    assert not bad, "\n".join(bad)


def test_no_module_at_the_root_of_sim() -> None:
    """Every stage of sim is a package (scene, control, avoidance, trial, viz, ...)."""
    loose = sorted(p.name for p in (ROOT / "sim").glob("*.py") if p.name != "__init__.py")
    assert not loose, f"modules at the root of sim/: {loose}"


def test_only_the_ground_floor_at_the_root_of_epso() -> None:
    loose = sorted(p.stem for p in (ROOT / "epso").glob("*.py") if p.stem not in EPSO_GROUND_FLOOR | {"__init__"})
    assert not loose, f"modules at the root of epso/ beyond its ground floor: {loose}"


def test_cycle_finder_finds_a_planted_cycle() -> None:
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_the_graph_sees_imports_inside_functions() -> None:
    """The render <-> annotate circle hid behind an import in a function: the graph must hold such edges.
    sim.trial.coordination imports epso.coordination inside ``check_coordination`` only."""
    inside = {t for t, _n, _l in _imports("sim.trial.coordination", top_level_only=False)}
    top = {t for t, _n, _l in _imports("sim.trial.coordination", top_level_only=True)}
    assert "epso.coordination" in inside - top
    assert "epso.coordination" in _graph()["sim.trial.coordination"]


SCRIPTS = {str(p.relative_to(ROOT)): p for p in sorted((ROOT / "scripts").rglob("*.py"))}
"""The scripts (studies, tools, fixture recorders): held to the same sizes as the packages' modules."""


@pytest.mark.parametrize("module", sorted(MODULES) + sorted(SCRIPTS))
def test_module_and_function_sizes(module: str) -> None:
    src = (MODULES.get(module) or SCRIPTS[module]).read_text()
    lines = src.count("\n")
    assert lines <= MAX_MODULE_LINES, f"{module}: {lines} lines (max {MAX_MODULE_LINES})"
    functions = [n for n in ast.walk(ast.parse(src)) if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))]
    long = [f"{n.name} ({n.end_lineno - n.lineno + 1} lines)" for n in functions
            if n.end_lineno - n.lineno + 1 > MAX_FUNCTION_LINES]
    assert not long, f"{module}: functions over {MAX_FUNCTION_LINES} lines: {', '.join(long)}"
