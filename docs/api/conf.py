"""Sphinx configuration of coopik's API reference (autodoc + napoleon, Google-style docstrings).

The module pages are not kept in git: each build writes one page per public module of the
package, found with ``pkgutil.walk_packages``, so a new module or a module split into a package
appears without an edit here. Build with ``sphinx-build -W docs/api docs/_build``.
"""

from __future__ import annotations

import importlib
import pkgutil
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
PAGES = HERE / "reference"  # generated, in .gitignore
PACKAGE = "coopik"

sys.path.insert(0, str(ROOT))  # the checkout's coopik, installed or not

project = "coopik"
author = "coopik developers"
copyright = "coopik developers"

extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon"]
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_attr_annotations = True
autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_typehints = "signature"
html_theme = "furo"
html_title = "coopik API reference"
exclude_patterns = ["_build"]


def public_modules(package: str = PACKAGE) -> list[tuple[str, bool]]:
    """Every public module of ``package`` as (dotted name, is a package), in name order.

    A module whose own name, or whose package's name, starts with ``_`` is private. An import
    error is raised, not skipped, so that a broken module fails the build instead of vanishing
    from the reference.
    """

    def fail(name: str) -> None:
        raise ImportError(f"cannot import {name} to list its modules") from sys.exc_info()[1]

    root = importlib.import_module(package)
    found = [(package, True)]
    for info in pkgutil.walk_packages(root.__path__, package + ".", onerror=fail):
        if not any(part.startswith("_") for part in info.name.split(".")):
            found.append((info.name, info.ispkg))
    return sorted(found)


def _page(name: str, is_package: bool, children: list[str]) -> str:
    lines = [name, "=" * len(name), "", f".. automodule:: {name}"]
    if is_package:
        # A package's __init__ re-exports names that its modules' pages already document.
        lines.append("   :ignore-module-all:")
    if children:
        lines += ["", ".. toctree::", "   :maxdepth: 1", ""] + [f"   {child}" for child in children]
    return "\n".join(lines) + "\n"


def write_pages(app=None) -> None:
    """Write one page per public module into ``reference/``, dropping the pages of gone modules."""
    modules = public_modules()
    names = [name for name, _ in modules]
    PAGES.mkdir(exist_ok=True)
    wanted = {}
    for name, is_package in modules:
        children = [n for n in names if n.rpartition(".")[0] == name]
        wanted[PAGES / f"{name}.rst"] = _page(name, is_package, children)
    for stale in set(PAGES.glob("*.rst")) - set(wanted):
        stale.unlink()
    for path, text in wanted.items():
        # rewrite only what changed, so that an incremental build stays incremental
        if not path.exists() or path.read_text() != text:
            path.write_text(text)


def setup(app) -> dict:
    """Generate the module pages before Sphinx reads the sources."""
    app.connect("builder-inited", write_pages)
    return {"parallel_read_safe": True}
