"""Every page's code runs: the ```python blocks of README.md and docs/*.md, page by page.

A page's blocks run in order, as one script (a later block uses what an earlier one defined),
in a fresh interpreter whose working directory is a new temporary folder, with this checkout's
coopik first on the path and a time limit. The folder holds a link to the checkout's
``examples/``, so a page may name ``examples/tasks/...`` as from the repository root; anything
a page writes (``results/...``) lands in the temporary folder. Blocks in other languages
(```bash, ```yaml, ```text) are not run: they show commands and files.
"""

from __future__ import annotations

import os
import re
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


@pytest.mark.slow
@pytest.mark.parametrize("page", PAGES_WITH_CODE, ids=[p.relative_to(REPO).as_posix() for p in PAGES_WITH_CODE])
def test_the_python_blocks_of_a_page_run_in_order(page, tmp_path):
    blocks = python_blocks(page.read_text())
    script = "\n".join(f"# --- block {i + 1} of {page.name}\n{block}" for i, block in enumerate(blocks))
    (tmp_path / "page.py").write_text(script)
    (tmp_path / "examples").symlink_to(REPO / "examples")
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep),
    }
    env["MPLBACKEND"] = "Agg"  # a page that plots must not open a window
    done = subprocess.run(
        [sys.executable, "page.py"], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=TIMEOUT
    )
    assert done.returncode == 0, f"{page.name}: its code failed:\n{done.stderr[-4000:]}"
