"""Every module of the package imports on its own, first, in a fresh interpreter: no import cycles.

A cycle shows only when a module of it is the first one imported (``import coopik`` alone, or
a test that has imported half the package already, can hide one), so each module is imported
first in an interpreter that holds no module of the package. The module list comes from
``pkgutil.walk_packages``: a new module, or a module split into a package, is checked without
an edit here.

Starting ~80 interpreters that each load numba, Pinocchio and matplotlib would cost a minute
of both cores, so one interpreter loads the third-party modules the package uses (found by a
first interpreter that imports the whole package) and then forks one child per module, a few
at a time. Each child is that interpreter with no module of the package loaded yet: an import
cycle inside the package fails there exactly as it would in ``python -c "import <module>"``.
"""

from __future__ import annotations

import json
import os
import pkgutil
import subprocess
import sys

import coopik

# Prints the modules (besides the package's own) that importing every module of the package loads.
DEPENDENCIES = r"""
import importlib, json, sys
package, modules = json.load(sys.stdin)
for name in modules:
    try:
        importlib.import_module(name)
    except BaseException:
        pass  # the forked children report it
own = lambda m: m == package or m.startswith(package + ".")
print(json.dumps([m for m in sys.modules if not own(m) and m != "__main__"]))
"""

# Loads the dependencies, then imports each module first in a forked child; prints the failures.
FORKER = r"""
import importlib, json, os, sys, traceback
job = json.load(sys.stdin)
for name in job["preload"]:
    try:
        importlib.import_module(name)
    except BaseException:
        pass
assert not any(m == job["package"] or m.startswith(job["package"] + ".") for m in sys.modules)

def child(name):
    quiet = os.open(os.devnull, os.O_WRONLY)
    os.dup2(quiet, 1)
    os.dup2(quiet, 2)
    try:
        importlib.import_module(name)
    except BaseException:
        with open(os.path.join(job["errors"], name), "w") as out:
            traceback.print_exc(file=out)
        os._exit(1)
    os._exit(0)

running, failed = {}, []

def reap():
    pid, status = os.wait()
    name = running.pop(pid)
    if os.waitstatus_to_exitcode(status) != 0:
        failed.append(name)

for name in job["modules"]:
    while len(running) >= job["jobs"]:
        reap()
    pid = os.fork()
    if pid == 0:
        child(name)
    running[pid] = name
while running:
    reap()
print(json.dumps(sorted(failed)))
"""


def all_modules(package) -> list[str]:
    """Every module and subpackage below ``package`` (dotted names); an import error is raised, not skipped."""

    def fail(name: str) -> None:
        raise ImportError(f"walk_packages could not import {name}") from sys.exc_info()[1]

    return sorted(info.name for info in pkgutil.walk_packages(package.__path__, package.__name__ + ".", onerror=fail))


def _python(code: str, stdin: object, env: dict | None) -> object:
    done = subprocess.run(
        [sys.executable, "-c", code], input=json.dumps(stdin), capture_output=True, text=True, timeout=600, env=env
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def failures(package: str, modules: list[str], errors, env: dict | None = None) -> dict[str, str]:
    """Module -> the end of its traceback, for each module of ``modules`` that fails to import first."""
    preload = _python(DEPENDENCIES, [package, modules], env)
    jobs = os.cpu_count() or 2
    job = {"package": package, "modules": modules, "preload": preload, "errors": str(errors), "jobs": jobs}
    failed = _python(FORKER, job, env)
    return {name: "\n".join((errors / name).read_text().strip().splitlines()[-3:]) for name in failed}


def test_every_module_of_the_package_imports_on_its_own_in_a_fresh_interpreter(tmp_path):
    modules = all_modules(coopik)
    assert {"coopik.exceptions", "coopik.model.kinematics.tree", "coopik.cli.commands"} <= set(
        modules
    )  # the walk went deep
    broken = failures("coopik", modules, tmp_path)
    assert not broken, "modules that fail to import first, alone:\n" + "\n".join(
        f"--- {name}\n{err}" for name, err in broken.items()
    )


def test_the_check_catches_an_import_cycle(tmp_path):
    pkg = tmp_path / "cyclic"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("from .b import B\n\nA = 1\n")
    (pkg / "b.py").write_text("from .a import A\n\nB = A + 1\n")
    (pkg / "c.py").write_text("import json\n\nC = 3\n")
    errors = tmp_path / "errors"
    errors.mkdir()
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")])}
    broken = failures("cyclic", ["cyclic", "cyclic.a", "cyclic.b", "cyclic.c"], errors, env)
    assert set(broken) == {"cyclic.a", "cyclic.b"}
    assert "partially initialized module" in broken["cyclic.a"]
