"""How much of the public interface is annotated, measured from the source with ``ast``.

Counted: every public function of a public module (no part of the module's dotted name starts
with ``_``; a package's ``__init__`` counts as the package), module-level or a method of a
public class defined at module level. A function is public when its name does not start with
``_`` (so ``__init__`` and other dunders are not counted). Each such function counts one slot
per parameter (``self`` and ``cls`` of methods excluded; ``*args`` and ``**kwargs`` included)
and one for its return. Functions nested inside functions are not interface and are skipped.

Numba kernels are left out: a function decorated with ``njit``, ``jit``, ``overload``,
``generated_jit`` or ``intrinsic`` (bare, called, or through a module such as ``numba.njit``)
is compiled from its Python source, where annotations would be ignored by numba and only
mislead. So are the stubs that ``@overload(stub)`` implements (``run_loop``,
``objective_evaluate``, ...): numba's strict overload compares the stub's signature with the
implementation's, annotations included, so annotating a stub alone breaks compilation.

The 95 % floor holds for the whole package. :data:`PENDING` names modules left out while
another branch edits them (so that merges stay easy); each entry must still lack an
annotation, so an entry fails the test once its module is annotated. It is empty on main.

Run ``python tests/test_typing.py`` for the figures and the least annotated modules.
"""

from __future__ import annotations

import ast
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "coopik"
THRESHOLD = 0.95
NUMBA_DECORATORS = {"njit", "jit", "overload", "generated_jit", "intrinsic"}

# Modules another branch is editing, left out of the floor until it merges (see the docstring).
PENDING: set[str] = set()


@dataclass
class Slot:
    """One parameter or return of a public function."""

    module: str
    function: str  # "name" or "Class.name"
    name: str  # the parameter's name, or "return"
    annotated: bool


def module_name(path: Path, package: Path = PACKAGE) -> str:
    parts = list(path.relative_to(package.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def is_public_module(name: str) -> bool:
    return not any(part.startswith("_") for part in name.split("."))


def _decorator_name(node: ast.expr) -> str:
    if isinstance(node, ast.Call):
        node = node.func
    if isinstance(node, ast.Attribute):
        return node.attr
    if isinstance(node, ast.Name):
        return node.id
    return ""


def is_numba_kernel(fn: ast.FunctionDef | ast.AsyncFunctionDef) -> bool:
    return any(_decorator_name(d) in NUMBA_DECORATORS for d in fn.decorator_list)


def overload_stubs(tree: ast.Module) -> set[str]:
    """The names of a module's functions given to ``@overload(...)`` as the function to implement."""
    return {
        d.args[0].id
        for node in tree.body
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
        for d in node.decorator_list
        if isinstance(d, ast.Call) and _decorator_name(d) == "overload" and d.args and isinstance(d.args[0], ast.Name)
    }


def function_slots(module: str, qualname: str, fn: ast.FunctionDef | ast.AsyncFunctionDef, method: bool) -> list[Slot]:
    args = fn.args
    positional = [*args.posonlyargs, *args.args]
    static = any(_decorator_name(d) == "staticmethod" for d in fn.decorator_list)
    if method and not static and positional:
        positional = positional[1:]  # self or cls
    params = [*positional, *args.kwonlyargs]
    params += [a for a in (args.vararg, args.kwarg) if a is not None]
    slots = [Slot(module, qualname, a.arg, a.annotation is not None) for a in params]
    slots.append(Slot(module, qualname, "return", fn.returns is not None))
    return slots


def module_slots(path: Path, package: Path = PACKAGE) -> list[Slot]:
    name = module_name(path, package)
    tree = ast.parse(path.read_text(), str(path))
    stubs = overload_stubs(tree)
    slots: list[Slot] = []
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            if not node.name.startswith("_") and not is_numba_kernel(node) and node.name not in stubs:
                slots += function_slots(name, node.name, node, method=False)
        elif isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
            for item in node.body:
                if isinstance(item, (ast.FunctionDef, ast.AsyncFunctionDef)) and not item.name.startswith("_"):
                    if not is_numba_kernel(item):
                        slots += function_slots(name, f"{node.name}.{item.name}", item, method=True)
    return slots


def package_slots(package: Path = PACKAGE) -> list[Slot]:
    slots: list[Slot] = []
    for path in sorted(package.rglob("*.py")):
        if is_public_module(module_name(path, package)):
            slots += module_slots(path, package)
    return slots


def coverage(slots: list[Slot]) -> float:
    return sum(s.annotated for s in slots) / len(slots)


def test_the_slot_count_sees_parameters_returns_and_skips_self_private_nested_and_numba_kernels(tmp_path):
    source = """
from numba import njit
import numba

def typed(a: int, *args: int, b: int = 0, **kw: int) -> int:
    def nested(z): return z
    return a

def untyped(a, b): pass

def _private(a): pass

@njit(cache=True)
def kernel(a, b): pass

@numba.njit
def kernel2(a): pass

def stub(a): pass

@overload(stub, jit_options={"cache": True})
def _stub(a): pass

class Public:
    def method(self, x) -> None: pass
    @classmethod
    def build(cls, y: int): pass
    @staticmethod
    def helper(z): pass
    def __init__(self, w): pass

class _Hidden:
    def method(self, x): pass
"""
    root = tmp_path / "coopik"
    (root / "sub").mkdir(parents=True)
    (root / "sub" / "mod.py").write_text(source)
    (root / "_private_mod.py").write_text(source)
    slots = package_slots(root)
    got = {(s.function, s.name): s.annotated for s in slots}
    assert got == {
        ("typed", "a"): True,
        ("typed", "args"): True,
        ("typed", "b"): True,
        ("typed", "kw"): True,
        ("typed", "return"): True,
        ("untyped", "a"): False,
        ("untyped", "b"): False,
        ("untyped", "return"): False,
        ("Public.method", "x"): False,
        ("Public.method", "return"): True,
        ("Public.build", "y"): True,
        ("Public.build", "return"): False,
        ("Public.helper", "z"): False,
        ("Public.helper", "return"): False,
    }
    assert {s.module for s in slots} == {"coopik.sub.mod"}
    assert coverage(slots) == 7 / 14


def test_at_least_95_percent_of_the_public_parameters_and_returns_are_annotated():
    slots = package_slots()
    counted = [s for s in slots if s.module not in PENDING]
    share = coverage(counted)
    print(
        f"typing coverage: {share:.1%} of {len(counted)} public parameters and returns annotated "
        f"({len(PENDING)} pending modules left out); whole package: {coverage(slots):.1%} of {len(slots)}"
    )
    missing = [f"{s.module}.{s.function}: {s.name}" for s in counted if not s.annotated]
    assert share >= THRESHOLD, f"{share:.1%} < {THRESHOLD:.0%}; unannotated:\n" + "\n".join(missing)


def test_every_pending_module_exists_and_still_lacks_an_annotation():
    unannotated = {s.module for s in package_slots() if not s.annotated}
    stale = sorted(PENDING - unannotated)
    assert not stale, f"annotated (or gone) now: remove from PENDING: {stale}"


def test_the_package_ships_its_py_typed_marker_so_type_checkers_read_its_annotations():
    tomllib = pytest.importorskip("tomllib")  # Python 3.11+
    assert (PACKAGE / "py.typed").is_file()
    project = tomllib.loads((PACKAGE.parent / "pyproject.toml").read_text())
    assert "py.typed" in project["tool"]["setuptools"]["package-data"]["coopik"]


def _report() -> None:
    slots = package_slots()
    by_module: dict[str, list[Slot]] = {}
    for s in slots:
        by_module.setdefault(s.module, []).append(s)
    counted = [s for s in slots if s.module not in PENDING]
    print(
        f"typing coverage: {coverage(counted):.1%} of {len(counted)} public parameters and returns, pending modules left out"
    )
    print(f"whole package:   {coverage(slots):.1%} of {len(slots)}")
    worst = sorted(by_module.items(), key=lambda kv: -sum(not s.annotated for s in kv[1]))
    for module, items in worst:
        missing = [s for s in items if not s.annotated]
        if missing:
            print(f"  {len(missing):4d} / {len(items):4d}  {module}{'  (pending)' if module in PENDING else ''}")
    names: dict[str, int] = {}
    for s in slots:
        if not s.annotated:
            names[s.name] = names.get(s.name, 0) + 1
    print(
        "most often unannotated:", ", ".join(f"{n} ({c})" for n, c in sorted(names.items(), key=lambda kv: -kv[1])[:12])
    )


if __name__ == "__main__":
    _report()
    sys.exit(0)
