"""The package's layout stays readable: short modules, small packages, few top-level modules (issue 19)."""

from __future__ import annotations

from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "coopik"
MAX_LINES = 500  # per module
MAX_MODULES = 12  # per package, at its top level
MAX_TOP_MODULES = 6  # in coopik/ beside its packages


def _packages() -> list[Path]:
    return [PACKAGE, *sorted(p.parent for p in PACKAGE.rglob("__init__.py") if p.parent != PACKAGE)]


def test_no_module_is_longer_than_500_lines():
    long = {
        str(p.relative_to(PACKAGE)): n
        for p in PACKAGE.rglob("*.py")
        if (n := len(p.read_text().splitlines())) > MAX_LINES
    }
    assert not long, f"split these modules: {long}"


def test_no_package_holds_more_than_12_modules_and_coopik_at_most_6_beside_its_packages():
    counts = {str(p.relative_to(PACKAGE.parent)): len(list(p.glob("*.py"))) for p in _packages()}
    assert counts["coopik"] <= MAX_TOP_MODULES, counts["coopik"]
    crowded = {name: n for name, n in counts.items() if n > MAX_MODULES}
    assert not crowded, f"split these packages: {crowded}"
