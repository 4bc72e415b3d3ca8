"""Every page's code runs: the ```python blocks of README.md and docs/*.md, page by page.

A page's blocks run in order, as one script (a later block uses what an earlier one defined),
in a fresh process whose working directory is a new temporary folder, with this checkout's
coopik first on the path and a time limit. The folder holds a link to the checkout's
``examples/``, so a page may name ``examples/tasks/...`` as from the repository root; anything
a page writes (``results/...``) lands in the temporary folder. Blocks in other languages
(```bash, ```yaml, ```text) are not run: they show commands and files.

Each page's process is forked from one interpreter per test process that has imported the
third-party libraries the pages use (numpy, Pinocchio, numba, matplotlib, ...: 1.5 s of CPU
that every page paid again) and no module of coopik: the page imports coopik itself, as
``python page.py`` would, and runs as ``__main__`` from its own file (``runpy``), so the
worker processes Dask spawns import it again as they would the user's script.
"""

from __future__ import annotations

import json
import os
import re
import select
import signal
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
PAGES = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
TIMEOUT = 900  # [s] per page, numba's first compile included
FENCE = re.compile(r"^```python[ \t]*\n(.*?)^```[ \t]*$", re.MULTILINE | re.DOTALL)


def python_blocks(text: str) -> list[str]:
    """The ```python blocks of a markdown text, in order."""
    return [m.group(1) for m in FENCE.finditer(text)]


def test_python_blocks_are_found_in_order_and_other_languages_are_left_out():
    text = "intro\n```python\na = 1\n```\n```bash\nls\n```\n```python\nb = a + 1\n```\n"
    assert python_blocks(text) == ["a = 1\n", "b = a + 1\n"]


PAGES_WITH_CODE = [p for p in PAGES if python_blocks(p.read_text())]


# Libraries the pages import (through coopik or themselves), loaded once in the forking interpreter:
# packages, not their modules that only a page or coopik imports (a page naming one it did not
# import would pass here and fail on its own)
PRELOAD = (
    "numpy",
    "pinocchio",
    "numba",
    "matplotlib",
    "pydantic",
    "yaml",
    "xacro",
    "meshcat",
    "toppra",
    "tqdm",
    "trimesh",
)

# Imports PRELOAD, then for each job read from stdin forks a child that runs the job's page as
# `python page.py` would in the job's folder (stdout and stderr to its files); answers each job
# with the child's pid, then its exit status.
FORKER = r"""
import importlib, json, os, sys
for name in json.loads(sys.argv[1]):
    try:
        importlib.import_module(name)
    except ImportError:
        pass
assert not [m for m in sys.modules if m == "coopik" or m.startswith("coopik.")], "coopik is the page's to import"
for line in sys.stdin:
    job = json.loads(line)
    pid = os.fork()
    if pid == 0:
        os.chdir(job["cwd"])
        os.dup2(os.open(os.devnull, os.O_RDONLY), 0)
        for fd, name in ((1, "stdout"), (2, "stderr")):
            os.dup2(os.open(job[name], os.O_WRONLY | os.O_CREAT | os.O_TRUNC), fd)
        sys.argv[:] = [job["page"]]
        sys.path[0] = job["cwd"]  # the script's folder, as for python page.py
        import runpy
        runpy.run_path(job["page"], run_name="__main__")  # an exception: a traceback and status 1
        sys.exit(0)
    print(json.dumps({"pid": pid}), flush=True)
    print(json.dumps({"status": os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1])}), flush=True)
"""


@pytest.fixture(scope="module")
def forker():
    """The forking interpreter, with this checkout's coopik first on its path and plots off screen."""
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep),
    }
    env["MPLBACKEND"] = "Agg"  # a page that plots must not open a window
    proc = subprocess.Popen(
        [sys.executable, "-c", FORKER, json.dumps(PRELOAD)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        env=env,
        text=True,
        cwd=REPO,
    )
    yield proc
    proc.stdin.close()
    proc.wait(timeout=60)


def run_page(forker, script: Path) -> tuple[int, str]:
    """(exit status, stderr) of ``script`` run as ``python script`` in its folder, within TIMEOUT."""
    folder = script.parent
    job = {"page": str(script), "cwd": str(folder), "stdout": str(folder / "stdout"), "stderr": str(folder / "stderr")}
    forker.stdin.write(json.dumps(job) + "\n")
    forker.stdin.flush()
    pid = json.loads(forker.stdout.readline())["pid"]
    if not select.select([forker.stdout], [], [], TIMEOUT)[0]:
        os.kill(pid, signal.SIGKILL)
        forker.stdout.readline()  # its status, so that the next page reads its own
        raise AssertionError(f"{script} did not finish within {TIMEOUT} s")
    status = json.loads(forker.stdout.readline())["status"]
    return status, (folder / "stderr").read_text()


def test_a_page_runs_as_its_own_main_script_and_its_failure_is_its_status(forker, tmp_path):
    script = tmp_path / "page.py"
    script.write_text(
        "import sys, pathlib\n"
        "assert __name__ == '__main__' and sys.argv == [__file__] and sys.path[0] == str(pathlib.Path.cwd())\n"
        "assert 'coopik' not in sys.modules\n"
        "import coopik\n"
        "open('ran', 'w').write(__file__)\n"
        "raise ValueError('the page is broken')\n"
    )
    status, err = run_page(forker, script)
    assert (tmp_path / "ran").read_text() == str(script)
    assert status == 1 and "ValueError: the page is broken" in err, err
    script.write_text("import sys\nsys.exit(3)\n")
    assert run_page(forker, script)[0] == 3


@pytest.mark.slow
@pytest.mark.parametrize("page", PAGES_WITH_CODE, ids=[p.relative_to(REPO).as_posix() for p in PAGES_WITH_CODE])
def test_the_python_blocks_of_a_page_run_in_order(page, tmp_path, forker):
    blocks = python_blocks(page.read_text())
    script = "\n".join(f"# --- block {i + 1} of {page.name}\n{block}" for i, block in enumerate(blocks))
    (tmp_path / "page.py").write_text(script)
    (tmp_path / "examples").symlink_to(REPO / "examples")
    status, err = run_page(forker, tmp_path / "page.py")
    assert status == 0, f"{page.name}: its code failed:\n{err[-4000:]}"
