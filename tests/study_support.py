"""Helpers of the coopik.study tests: two saved runs compared number for number."""

from __future__ import annotations

import csv
from pathlib import Path

# the solve time differs from run to run, and the row checksum covers it
TIMED = ("time", "crc32")


def rows(file: Path, skip: tuple[str, ...] = ()) -> list[list[str]]:
    """A CSV file's rows (the header first), without the columns ``skip``."""
    with open(file) as f:
        table = list(csv.reader(f))
    keep = [i for i, h in enumerate(table[0]) if h not in skip]
    return [[r[i] for i in keep] for r in table]


def same_run(a: Path, b: Path) -> None:
    """Equal numbers: trajectory.csv whole, metrics.csv but the solve time (and the row checksum covering it)."""
    assert rows(a / "trajectory.csv") == rows(b / "trajectory.csv"), a
    assert rows(a / "metrics.csv", TIMED) == rows(b / "metrics.csv", TIMED), a


def same_study(a: Path, b: Path) -> list[Path]:
    """Two study folders hold the same job folders with the same numbers; returns the folders (relative)."""
    folders = sorted(p.parent.relative_to(a) for p in a.rglob("summary.json"))
    assert folders == sorted(p.parent.relative_to(b) for p in b.rglob("summary.json"))
    for rel in folders:
        same_run(a / rel, b / rel)
    return folders
