"""The numba cache folder's key: the compiled code's source, not its docstrings or the Python beside it."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from coopik._core import numba_cache

PACKAGE = Path(numba_cache.__file__).resolve().parents[1]


@pytest.fixture
def package(tmp_path: Path) -> Path:
    """A copy of the ``coopik`` folder that a test may edit."""
    copy = tmp_path / "coopik"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    return copy


def _edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert text.count(old) == 1, f"{old!r} is not once in {path.name}"
    path.write_text(text.replace(old, new))


def test_editing_docstrings_comments_and_pure_python_in_lm_keeps_the_key(package: Path):
    before = numba_cache.fingerprint(package)
    lm = package / "solvers" / "lm.py"
    _edit(lm, '"""``lm``: the compiled,', '"""``lm``: the (edited) compiled,')
    _edit(lm, "def _seed(rng) -> int:\n", "def _seed(rng) -> int:\n    rng = rng  # an edit of pure Python\n")
    kernels = package / "solvers" / "lm_kernels.py"
    _edit(
        kernels, '"""Whether the solve of ``state`` has ended', '"""Whether (edited) the solve of ``state`` has ended'
    )
    _edit(kernels, "    reals[_BEST_MAXE] = np.inf\n", "    reals[_BEST_MAXE] = np.inf  # an added comment\n\n")
    loops = package / "solvers" / "lm_loops.py"
    loops.write_text(loops.read_text() + "\n\ndef unused_helper(a: int) -> int:\n    return a + 1\n")
    assert numba_cache.fingerprint(package) == before


@pytest.mark.parametrize(
    ("file", "old", "new"),
    [
        ("solvers/lm_kernels.py", "reals[_MU] = max(1.0, reals[_MU] * 0.1)", "reals[_MU] = max(1.0, reals[_MU] * 0.2)"),
        ("solvers/lm_kernels.py", "_MU_MAX = 1e10", "_MU_MAX = 1e11"),  # a constant a kernel freezes in
        ("solvers/lm_loops.py", "from coopik.model.kinematics.jacobian import frame_jacobian", "frame_jacobian = None"),
        ("model/kinematics/jacobian.py", "def frame_jacobian(", "def frame_jacobian_renamed("),
        ("_core/registry.py", "class Registry", "class Registry2"),  # what the compiled loop looks algorithms up in
    ],
    ids=["kernel body", "kernel constant", "kernel import", "callee in another file", "compile-time registry"],
)
def test_editing_compiled_code_changes_the_key(package: Path, file: str, old: str, new: str):
    before = numba_cache.fingerprint(package)
    _edit(package / file, old, new)
    assert numba_cache.fingerprint(package) != before


def test_a_pure_python_function_an_overload_calls_while_typing_is_part_of_the_key(package: Path):
    # objective.py's @overload bodies call _registered(kernel) to choose what compiles
    before = numba_cache.fingerprint(package)
    _edit(
        package / "optimizers" / "objective.py", "def _registered(", "def _registered(*_args):\n    pass\n\n\ndef _old("
    )
    assert numba_cache.fingerprint(package) != before


def test_the_remembered_key_follows_an_edit(package: Path, tmp_path: Path):
    base = tmp_path / "cache"
    first = numba_cache._remembered_fingerprint(package, base)
    assert first == numba_cache.fingerprint(package)
    assert numba_cache._remembered_fingerprint(package, base) == first  # read back from base
    _edit(package / "solvers" / "lm_kernels.py", "_MU_MAX = 1e10", "_MU_MAX = 1e100")
    assert numba_cache._remembered_fingerprint(package, base) == numba_cache.fingerprint(package) != first


def _add_one(x):
    return x + 1


@pytest.fixture
def cache_dir(tmp_path: Path, monkeypatch) -> Path:
    """numba's cache folder pointed at an empty one, as ``NUMBA_CACHE_DIR`` would."""
    import numba

    folder = tmp_path / "numba"
    folder.mkdir()
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(folder))
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(folder))
    return folder


def test_indexed_says_whether_a_compiled_function_is_in_the_cache(cache_dir: Path):
    from numba import njit

    compiled = njit(cache=True)(_add_one)  # decorated now: its cache lives in cache_dir
    assert not numba_cache.indexed([compiled])
    assert compiled(1) == 2
    assert numba_cache.indexed([compiled])
    assert not numba_cache.indexed([compiled, _add_one])  # a plain function has no cache


def test_a_remembered_compile_is_recorded_with_its_time(cache_dir: Path):
    assert not numba_cache.recorded("hybrid") and numba_cache.compile_record("hybrid") is None
    numba_cache.remember_compile("hybrid", 41.26)
    numba_cache.remember_compile("hybrid+collision", None)  # compiled, but not timed
    assert numba_cache.recorded("hybrid") and numba_cache.recorded("hybrid+collision")
    assert not numba_cache.recorded("lm")
    assert numba_cache.compile_record("hybrid") == 41.3
    assert numba_cache.compile_record("hybrid+collision") is None
    assert sorted(p.name for p in cache_dir.iterdir()) == ["compile-times.json", "compiled.json"]


_LOAD_DOT = """
import numpy as np
import coopik.model.collision.vectors as v
assert v.__file__.startswith({root!r}), v.__file__
assert v.dot(np.ones(3), np.ones(3)) == 3.0
print(sum(v.dot.stats.cache_hits.values()), sum(v.dot.stats.cache_misses.values()))
"""


def _hits_and_misses(package: Path, cwd: Path, xdg: Path) -> list[str]:
    """Load ``vectors.dot`` of the copy ``package`` in a fresh interpreter: its cache hits and misses."""
    import os
    import subprocess
    import sys

    env = dict(os.environ, PYTHONPATH=str(package.parent), XDG_CACHE_HOME=str(xdg))
    env.pop("NUMBA_CACHE_DIR", None)
    env.pop("NUMBA_CACHE_LOCATOR_CLASSES", None)
    run = subprocess.run(  # from cwd: the copy, not the checkout, is the coopik imported
        [sys.executable, "-c", _LOAD_DOT.format(root=str(package))],
        env=env,
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr
    return run.stdout.split()


@pytest.mark.slow
def test_a_kernel_files_docstring_and_line_shifts_keep_its_cached_code(package: Path, tmp_path: Path):
    def hits_and_misses() -> list[str]:
        return _hits_and_misses(package, tmp_path, tmp_path / "xdg")

    assert hits_and_misses() == ["0", "1"]  # compiled
    assert hits_and_misses() == ["1", "0"]  # loaded
    vectors = package / "model" / "collision" / "vectors.py"
    # numba alone stamps the file's bytes and names the cache after the line: both change here
    _edit(
        vectors,
        '"""``a . b``."""',
        '"""``a . b``, the dot product\n\n    (an edited docstring, two lines more).\n    """',
    )
    assert hits_and_misses() == ["1", "0"]  # loaded from the cache
    _edit(vectors, "return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]", "return b[0] * a[0] + a[1] * b[1] + a[2] * b[2]")
    assert hits_and_misses() == ["0", "1"]  # a kernel edit: compiled again


@pytest.mark.slow
def test_a_clone_of_the_same_code_elsewhere_loads_the_kernels_another_one_compiled(package: Path, tmp_path: Path):
    other = tmp_path / "elsewhere" / "coopik"
    shutil.copytree(package, other)
    xdg = tmp_path / "xdg"
    assert _hits_and_misses(package, tmp_path, xdg) == ["0", "1"]  # compiled
    assert _hits_and_misses(other, other.parent, xdg) == ["1", "0"]  # another folder, the same code: loaded
