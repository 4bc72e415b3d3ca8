"""Where numba caches coopik's compiled kernels.

numba invalidates a cached function only when the function's own file changes, but coopik's
compiled drivers call kernels from other files (the objective, the FK). So the cache lives in
a folder named after a hash of the compiled code's source in every file that holds kernels
(:func:`fingerprint`): any edit to a kernel starts a new cache, and a stale kernel can never be
loaded, while an edit to a docstring, a comment or the pure-Python code beside the kernels
keeps it. ``NUMBA_CACHE_DIR``, if set, is respected.

Importing this module configures numba (:func:`configure`), so a kernel package imports it
before it defines any kernel.
"""

from __future__ import annotations

import ast
import hashlib
import json
import os
import tempfile
from collections.abc import Callable, Iterable
from pathlib import Path

__all__ = [
    "configure",
    "fingerprint",
    "cache_folder",
    "indexed",
    "recorded",
    "compile_record",
    "remember_compile",
    "on_compile",
    "announce_compile",
]


# the files that may hold compiled kernels (those without any are left out of the hash)
_KERNEL_SOURCES = (
    "model/kinematics/*.py",
    "problem/*.py",
    "optimizers/*.py",
    "solvers/*.py",
    "model/collision/*.py",
)
# pure Python that decides what compiles, run while numba types a driver (the compiled loop finds
# an algorithm's functions through the registries): hashed whole, but for docstrings
_COMPILE_TIME_SOURCES = ("_core/registry.py", "optimizers/registry.py")

# decorators that make a function compiled code, or code that runs while numba compiles
_KERNEL_DECORATORS = frozenset(
    {
        "njit",
        "jit",
        "generated_jit",
        "overload",
        "overload_method",
        "overload_attribute",
        "intrinsic",
        "register_jitable",
        "vectorize",
        "guvectorize",
        "cfunc",
        "lower_builtin",
    }
)
_DEFINITIONS = (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)


def _decorator_name(node: ast.expr) -> str:
    if isinstance(node, ast.Call):
        node = node.func
    if isinstance(node, ast.Attribute):
        return node.attr
    return node.id if isinstance(node, ast.Name) else ""


def _is_kernel(statement: ast.stmt) -> bool:
    return isinstance(statement, (ast.FunctionDef, ast.AsyncFunctionDef)) and any(
        _decorator_name(d) in _KERNEL_DECORATORS for d in statement.decorator_list
    )


def _is_layout(statement: ast.stmt) -> bool:
    """A NamedTuple class: the kernels read its fields by position and type."""
    return isinstance(statement, ast.ClassDef) and any(_decorator_name(b) == "NamedTuple" for b in statement.bases)


def _is_all(statement: ast.stmt) -> bool:
    return isinstance(statement, ast.Assign) and any(
        isinstance(t, ast.Name) and t.id == "__all__" for t in statement.targets
    )


def _strip_docstrings(tree: ast.AST) -> ast.AST:
    """``tree`` without its string statements (docstrings, in every body); it is modified."""
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if not isinstance(body, list):
            continue
        kept = [s for s in body if not (isinstance(s, ast.Expr) and isinstance(s.value, ast.Constant))]
        node.body = kept or [ast.Pass()]  # type: ignore[attr-defined]  # every node with a list body
    return tree


def _names(statements: list[ast.stmt]) -> set[str]:
    return {n.id for s in statements for n in ast.walk(s) if isinstance(n, ast.Name)}


def _compiled_part(tree: ast.Module) -> list[ast.stmt]:
    """The statements of a module that compiled code depends on; none when it holds no kernel.

    The kernels, the NamedTuple layouts and every module-level statement but a definition (the
    imports, the constants the kernels freeze in, the registrations), then, transitively, each
    function or class of the module they name (such as pure Python an ``@overload`` runs while
    typing). A function or class nothing of that names is pure Python, left out.
    """
    body = tree.body
    if not any(_is_kernel(s) for s in body):
        return []
    definitions = {s.name: s for s in body if isinstance(s, _DEFINITIONS)}
    kept = {
        i
        for i, s in enumerate(body)
        if not _is_all(s) and (not isinstance(s, _DEFINITIONS) or _is_kernel(s) or _is_layout(s))
    }
    index = {id(s): i for i, s in enumerate(body)}
    names = _names([body[i] for i in kept])
    while True:
        more = {index[id(definitions[n])] for n in names if n in definitions} - kept
        if not more:
            break
        kept |= more
        names |= _names([body[i] for i in more])
    return [body[i] for i in sorted(kept)]


def _sources(package: Path) -> tuple[list[Path], list[Path]]:
    """(the files that may hold kernels, the compile-time files) of ``package``."""
    kernel_files = sorted({p for pattern in _KERNEL_SOURCES for p in package.glob(pattern)})
    return kernel_files, [package / name for name in _COMPILE_TIME_SOURCES]


def fingerprint(package: Path) -> str:
    """A hash of the compiled code's source in the kernel files of ``package`` (the ``coopik`` folder).

    Each file's AST without docstrings (comments and layout never reach it): its kernels, the
    NamedTuple layouts they read, its module-level statements, and the functions and classes
    those name; the compile-time registries whole.
    """
    digest = hashlib.sha256()
    kernel_files, compile_time = _sources(package)
    for path in kernel_files + compile_time:
        tree = _strip_docstrings(ast.parse(path.read_bytes(), filename=str(path)))
        assert isinstance(tree, ast.Module)  # what ast.parse gives, docstrings stripped
        statements = tree.body if path in compile_time else _compiled_part(tree)
        if not statements:
            continue
        digest.update(path.relative_to(package).as_posix().encode())
        for statement in statements:
            digest.update(ast.dump(statement).encode())
    return digest.hexdigest()[:16]


def _remembered_fingerprint(package: Path, base: Path) -> str:
    """:func:`fingerprint`, remembered in ``base`` for the files' sizes and modification times.

    Parsing the files costs a few hundred milliseconds, every run; their ``stat`` costs none.
    """
    stamp = hashlib.sha256()
    for path in sum(_sources(package), []):
        info = path.stat()
        stamp.update(f"{path}:{info.st_mtime_ns}:{info.st_size};".encode())
    memo = base / "fingerprints" / stamp.hexdigest()[:32]
    try:
        return memo.read_text()
    except OSError:
        pass
    value = fingerprint(package)
    try:
        memo.parent.mkdir(parents=True, exist_ok=True)
        partial = memo.with_suffix(f".{os.getpid()}")  # renamed into place: a concurrent run never reads half
        partial.write_text(value)
        os.replace(partial, memo)
    except OSError:
        pass
    return value


def cache_folder() -> Path:
    """The folder numba caches coopik's kernels in (``NUMBA_CACHE_DIR`` if set)."""
    import numba

    if not _configured:
        configure()
    return Path(numba.config.CACHE_DIR)  # type: ignore[attr-defined]  # numba.config sets its names at import


def indexed(dispatchers: Iterable) -> bool:
    """Whether the cache holds an index file for each of the compiled functions ``dispatchers``.

    Cheap (a ``stat`` each), so that a command can say before it starts that it will compile.
    """
    for dispatcher in dispatchers:
        index = getattr(getattr(getattr(dispatcher, "_cache", None), "_cache_file", None), "_index_path", None)
        if index is None or not os.path.exists(index):
            return False
    return True


_LISTENERS: list[Callable[[str], None]] = []  # who is told of a compile that starts mid-run (the CLI prints it)


def on_compile(listener: Callable[[str], None]) -> Callable[[], None]:
    """Tell ``listener(what)`` when a kernel a run needs later compiles (:func:`announce_compile`).

    Returns:
        A function that stops telling it.
    """
    _LISTENERS.append(listener)
    return lambda: _LISTENERS.remove(listener) if listener in _LISTENERS else None


def announce_compile(what: str, dispatchers: Iterable) -> None:
    """Tell the listeners that ``what`` is about to compile, when ``dispatchers`` are not all in numba's cache.

    For what compiles only when a run first needs it (hybrid's global search at its first miss):
    the caller compiles it next, and a listener can say so while the run seems to stand still.
    """
    if _LISTENERS and not indexed(dispatchers):
        for listener in list(_LISTENERS):
            listener(what)


def recorded(run: str) -> bool:
    """Whether :func:`remember_compile` recorded ``run`` in this cache folder.

    ``run`` names a set of specialisations (such as ``"hybrid+collision"``): an index file does
    not say which of its function's specialisations it holds.
    """
    return run in _records().get("compiled", [])


def compile_record(run: str) -> float | None:
    """The seconds the last compile of ``run`` took on this machine (under any cache key), or None."""
    seconds = _records(shared=True).get("seconds", {}).get(run)
    return float(seconds) if isinstance(seconds, (int, float)) else None


def remember_compile(run: str, seconds: float | None) -> None:
    """Record that ``run`` is compiled in the cache, and how long its compile took [s] (None: not timed)."""
    here = _records()
    here["compiled"] = sorted(set(here.get("compiled", [])) | {run})
    _write_records(here)
    if seconds is not None:
        shared = _records(shared=True)
        shared.setdefault("seconds", {})[run] = round(float(seconds), 1)
        _write_records(shared, shared=True)


def _records_path(shared: bool = False) -> Path:
    """The record of this cache folder, or (``shared``) the one beside every cache key's folder."""
    folder = cache_folder()
    if shared and not os.environ.get("NUMBA_CACHE_DIR"):  # a folder of the user's own: keep to it
        folder = folder.parent
    return folder / ("compile-times.json" if shared else "compiled.json")


def _records(shared: bool = False) -> dict:
    try:
        data = json.loads(_records_path(shared).read_text())
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def _write_records(data: dict, shared: bool = False) -> None:
    path = _records_path(shared)
    try:
        partial = path.with_suffix(f".{os.getpid()}")
        partial.write_text(json.dumps(data, indent=1, sort_keys=True))
        os.replace(partial, path)
    except OSError:  # a read-only cache: the message is then only less precise
        pass


_key: str | None = None  # the cache folder's key, once configured
_kernel_files: frozenset[str] = frozenset()  # the files it covers
_package: Path = Path(__file__).resolve().parents[1]  # where they are


def _locator_class():
    """The numba cache locator of coopik's kernel files, whose source stamp is the folder's key.

    numba stamps a cached function with a hash of its own file's bytes, so a docstring edit in
    a kernel file would recompile that file's functions; the key covers every kernel's code
    instead, across files. Other files keep numba's own locators.
    """
    from numba.core.caching import UserProvidedCacheLocator

    class KeyedCacheLocator(UserProvidedCacheLocator):
        def get_source_stamp(self):
            return _key

        @classmethod
        def get_suitable_cache_subpath(cls, py_file):
            # numba names the folder after a hash of the file's absolute path; the key covers every
            # kernel's code, so clones and installs of the same code share one cache instead
            return "_".join(Path(py_file).resolve().parent.relative_to(_package).parts) or "coopik"

        def get_disambiguator(self):
            # numba names the index file after the function's line too: an edit above it would
            # lose its cache; its qualified name is unique in its file, and the key covers the rest
            return "k"

        @classmethod
        def from_function(cls, py_func, py_file):
            if _key is None or str(Path(py_file).resolve()) not in _kernel_files:
                return None
            return super().from_function(py_func, py_file)

    return KeyedCacheLocator


KeyedCacheLocator = None  # the class, set by configure() (numba imports it by this name)

_NUMBA_LOCATORS = "UserProvidedCacheLocator,InTreeCacheLocator,UserWideCacheLocator,IPythonCacheLocator,ZipCacheLocator"

_configured = False


def _use_keyed_locator(package: Path, key: str) -> None:
    """Stamp coopik's cached kernels with ``key`` (unless ``NUMBA_CACHE_LOCATOR_CLASSES`` says otherwise)."""
    global _key, _kernel_files, KeyedCacheLocator
    import numba

    if getattr(numba.config, "CACHE_LOCATOR_CLASSES", "x"):  # set by the user, or a numba without it
        return
    _key = key
    _kernel_files = frozenset(str(p.resolve()) for p in _sources(package)[0])
    KeyedCacheLocator = _locator_class()
    numba.config.CACHE_LOCATOR_CLASSES = f"{__name__}.KeyedCacheLocator,{_NUMBA_LOCATORS}"  # type: ignore[attr-defined]  # as CACHE_DIR


def configure() -> None:
    """Point numba's cache at a folder keyed by coopik's kernels (before any kernel is defined; once)."""
    global _configured
    if _configured:
        return
    _configured = True
    package = Path(__file__).resolve().parents[1]
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "coopik" / "numba"
    key = _remembered_fingerprint(package, base)
    _use_keyed_locator(package, key)
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    folder = base / key
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        folder = Path(tempfile.gettempdir()) / "coopik-numba" / folder.name
        folder.mkdir(parents=True, exist_ok=True)
    import numba

    numba.config.CACHE_DIR = str(folder)  # type: ignore[attr-defined]  # numba.config makes its options at run time


configure()
