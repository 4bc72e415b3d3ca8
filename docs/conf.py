"""Sphinx configuration of coopik's user guide and API reference (MyST, autodoc, napoleon).

The guide is the markdown pages of this folder, grouped by what users do (``index.md``). The
API reference is grouped the same way: one page of public modules per topic, then one page of
internals per topic. Those pages are not kept in git: each build writes them from
``pkgutil.walk_packages``, so a new module appears without an edit here, on the internals page
of the topic whose package holds it (a module is public when :data:`TOPICS` lists it). Build
with ``sphinx-build -W --keep-going -b html docs docs/_build``.
"""

from __future__ import annotations

import importlib
import pkgutil
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
PAGES = HERE / "reference"  # generated, in .gitignore
PACKAGE = "coopik"

sys.path.insert(0, str(ROOT))  # the checkout's coopik, installed or not

project = "coopik"
author = "coopik developers"
copyright = "coopik developers"

extensions = ["myst_parser", "sphinx.ext.autodoc", "sphinx.ext.napoleon"]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
myst_enable_extensions = ["dollarmath"]
myst_heading_anchors = 3  # links to a page's sections (reconstruction.md#...) resolve
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_attr_annotations = True
autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_typehints = "signature"
html_theme = "furo"
html_title = "coopik"
exclude_patterns = ["_build"]

# (page, title, public modules, packages): a module belongs to the topic with the longest
# package prefix of its name; the public ones are on the topic's page, the rest on its internals page.
# GUIDE names the guide page of a topic whose page name is not its reference page's.
GUIDE = {"study": "reproduction", "cli": None}
TOPICS = [
    (
        "load",
        "Load robots",
        ["coopik.model", "coopik.model.robot", "coopik.model.team", "coopik.model.shipped"],
        ["coopik.model"],
    ),
    (
        "poses",
        "Pose tasks",
        ["coopik.paths", "coopik.poses", "coopik.task"],
        ["coopik.paths", "coopik.poses", "coopik.task"],
    ),
    (
        "solve",
        "Solve",
        [
            "coopik",
            "coopik.run.ik",
            "coopik.run.batch",
            "coopik.run.problem",
            "coopik.solvers",
            "coopik.optimizers",
            "coopik.problem",
            "coopik.exceptions",
            "coopik.paper",
        ],
        [
            "coopik",
            "coopik.run.ik",
            "coopik.run.batch",
            "coopik.run.problem",
            "coopik.run.checks",
            "coopik.solvers",
            "coopik.optimizers",
            "coopik.problem",
            "coopik.exceptions",
            "coopik.paper",
        ],
    ),
    ("tracking", "Track", ["coopik.run", "coopik.run.tracking", "coopik.run.result"], ["coopik.run"]),
    ("goals", "Goals", ["coopik.goals"], ["coopik.goals"]),
    (
        "export",
        "Results, timing and export",
        ["coopik.run.result_files"],
        ["coopik.run.result_files", "coopik.run.checkpoint"],
    ),
    ("view", "View", ["coopik.viz"], ["coopik.viz"]),
    ("study", "Studies and reports", ["coopik.study", "coopik.report"], ["coopik.study", "coopik.report"]),
    ("cli", "Command line", ["coopik.cli"], ["coopik.cli"]),
]


def public_modules(package: str = PACKAGE) -> list[str]:
    """Every public module of ``package`` (dotted names), in name order.

    A module whose own name, or whose package's name, starts with ``_`` is private. An import
    error is raised, not skipped, so that a broken module fails the build instead of vanishing
    from the reference.
    """

    def fail(name: str) -> None:
        raise ImportError(f"cannot import {name} to list its modules") from sys.exc_info()[1]

    root = importlib.import_module(package)
    found = [package]
    for info in pkgutil.walk_packages(root.__path__, package + ".", onerror=fail):
        if not any(part.startswith("_") for part in info.name.split(".")):
            found.append(info.name)
    return sorted(found)


def topic_of(module: str) -> str:
    """The page of the topic whose package is the longest prefix of ``module``."""
    best, length = "", -1
    for page, _, _, packages in TOPICS:
        for prefix in packages:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > length:
                best, length = page, len(prefix)
    return best


def _section(module: str) -> list[str]:
    # Only what the module defines: names it re-exports in __all__ (a package's, or
    # run.tracking's TrackingResult) are documented where they are defined, once, so that a
    # type in a signature has one target.
    return [module, "-" * len(module), "", f".. automodule:: {module}", "   :ignore-module-all:", ""]


def _page(title: str, intro: str, modules: list[str]) -> str:
    lines = [title, "=" * len(title), "", intro, ""]
    for module in modules:
        lines += _section(module)
    return "\n".join(lines)


def pages() -> dict[str, str]:
    """The reference's pages (file name -> text): an index, then per topic its public and internals pages."""
    modules = public_modules()
    homeless = [m for m in modules if not topic_of(m)]
    if homeless:  # a new top-level package: give it a topic rather than leave it out of the reference
        raise ValueError(f"docs/conf.py: no topic in TOPICS holds {', '.join(homeless)}")
    out: dict[str, str] = {}
    public_toc, internal_toc = [], []
    for page, title, public, _ in TOPICS:
        mine = [m for m in modules if topic_of(m) == page]
        shown = [m for m in public if m in mine]
        rest = [m for m in mine if m not in public]
        guide = GUIDE.get(page, page)
        topic = f":doc:`/{guide}`" if guide else title.lower()
        if shown:
            out[f"{page}.rst"] = _page(title, f"The public modules of {topic}: what programs import.", shown)
            public_toc.append(page)
        if rest:
            intro = f"The modules behind {topic}, for extending coopik: their names may change."
            out[f"{page}-internals.rst"] = _page(f"{title}: internals", intro, rest)
            internal_toc.append(f"{page}-internals")
    index = [
        "API reference",
        "=============",
        "",
        "Generated from the docstrings, grouped as the guide is. The names most programs need are",
        "re-exported at the top (``coopik.CooperativeRobot``, ``coopik.solve_ik``, ``coopik.track_path``, ...);",
        "each is documented in the section of the module that defines it.",
        "",
        ".. toctree::",
        "   :maxdepth: 1",
        "   :caption: Public API",
        "",
        *[f"   {p}" for p in public_toc],
        "",
        ".. toctree::",
        "   :maxdepth: 1",
        "   :caption: Internals",
        "",
        *[f"   {p}" for p in internal_toc],
        "",
    ]
    out["index.rst"] = "\n".join(index)
    return out


def write_pages(app: object = None) -> None:
    """Write the reference's pages into ``reference/``, dropping the pages of gone topics."""
    wanted = {PAGES / name: text for name, text in pages().items()}
    PAGES.mkdir(exist_ok=True)
    for stale in set(PAGES.glob("*.rst")) - set(wanted):
        stale.unlink()
    for path, text in wanted.items():
        # rewrite only what changed, so that an incremental build stays incremental
        if not path.exists() or path.read_text() != text:
            path.write_text(text)


def setup(app: object) -> dict:
    """Generate the reference's pages before Sphinx reads the sources."""
    app.connect("builder-inited", write_pages)  # type: ignore[attr-defined]
    return {"parallel_read_safe": True}
