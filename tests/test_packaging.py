"""The install ships every package: pyproject's package list holds each folder of the package."""

from __future__ import annotations

import pkgutil
from pathlib import Path

import pytest

import coopik

tomllib = pytest.importorskip("tomllib")  # Python 3.11+

REPO = Path(__file__).resolve().parents[1]


def test_pyproject_lists_every_subpackage_of_coopik() -> None:
    listed = set(tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {"coopik"} | {m.name for m in pkgutil.walk_packages(coopik.__path__, "coopik.") if m.ispkg}
    assert found <= listed, f"add to pyproject's packages: {sorted(found - listed)}"
