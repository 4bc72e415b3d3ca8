"""The package's import graph, built from the source: no cycles, deferred imports included; layers point one way.

Every ``import``/``from ... import`` statement that runs counts, wherever it stands (at the
top or inside a function): a cycle hidden behind a deferred import is still a cycle of the
design. Imports under ``if TYPE_CHECKING:`` never run and name types only; they are left out. An edge goes to the module that is named, or to the submodule
when a ``from package import name`` names one.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import coopik

PACKAGE = Path(coopik.__file__).resolve().parent

# Layers, lowest first: a module may import its own layer and those below it, never above.
# (coopik/__init__.py, the public face, may name anything; it does so lazily.)
LAYERS = [
    ["coopik.exceptions", "coopik._core"],
    ["coopik.paths", "coopik.poses"],
    ["coopik.optimizers"],
    ["coopik.model"],
    ["coopik.goals"],
    ["coopik.problem", "coopik.paper"],
    ["coopik.solvers"],
    ["coopik.run"],
    ["coopik.motion"],
    ["coopik.report", "coopik.viz"],
    ["coopik.task", "coopik.study"],
    ["coopik.cli", "coopik.__main__"],
]


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


MODULES = {_module_name(p): p for p in PACKAGE.rglob("*.py")}


def _imports(name: str, path: Path) -> set[str]:
    """The package's modules that ``name`` imports, anywhere in its source."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    tree = ast.parse(path.read_text(), str(path))
    type_only = {
        id(inner)
        for node in ast.walk(tree)
        if isinstance(node, ast.If) and ast.unparse(node.test) in ("TYPE_CHECKING", "typing.TYPE_CHECKING")
        for statement in node.body
        for inner in ast.walk(statement)
    }
    for node in ast.walk(tree):
        if id(node) in type_only:
            continue
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            targets = [
                f"{module}.{alias.name}" if f"{module}.{alias.name}" in MODULES else module for alias in node.names
            ]
        else:
            continue
        found.update(t for t in targets if t in MODULES and t != name)
    return found


GRAPH = {name: _imports(name, path) for name, path in MODULES.items()}


def _layer(name: str) -> int | None:
    for index, layer in enumerate(LAYERS):
        if any(name == top or name.startswith(top + ".") for top in layer):
            return index
    return None


def test_every_module_of_the_package_has_a_layer():
    assert [name for name in MODULES if name != "coopik" and _layer(name) is None] == []


def test_the_import_graph_has_no_cycle_counting_imports_inside_functions():
    # Tarjan's strongly connected components: any component of more than one module is a cycle
    index, low, stack, on_stack, cycles = {}, {}, [], set(), []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in GRAPH[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                cycles.append(sorted(component))

    for v in sorted(GRAPH):
        if v not in index:
            visit(v)
    assert cycles == []


@pytest.mark.parametrize("name", sorted(n for n in MODULES if n != "coopik"))
def test_a_module_imports_only_its_own_layer_and_those_below(name):
    upward = sorted(t for t in GRAPH[name] if t != "coopik" and _layer(t) > _layer(name))
    assert upward == [], f"{name} imports from higher layers: {upward}"


def test_reading_a_results_folder_needs_neither_numba_nor_pinocchio():
    import subprocess
    import sys

    code = (
        "import sys; import coopik.run.result, coopik.run.result_files; "
        "bad = [m for m in ('numba', 'pinocchio') if m in sys.modules]; print(bad); sys.exit(bool(bad))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
