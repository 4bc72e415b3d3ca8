"""Markdown formatting of the report's tables: numbers as cells, rows as a pipe table.

A value that is missing or not finite is shown as a dash, so that a table never prints ``nan``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

__all__ = ["DASH", "scientific", "number", "table"]

DASH = "—"  # a cell without a value


def scientific(value: float | None) -> str:
    """``value`` as ``1.2345e-05``, or :data:`DASH` when it is None or not finite."""
    return DASH if value is None or not math.isfinite(value) else f"{value:.4e}"


def number(value: float | None, fmt: str = ".4g") -> str:
    """``value`` in the format ``fmt``, or :data:`DASH` when it is None or not finite."""
    return DASH if value is None or not math.isfinite(value) else format(value, fmt)


def table(header: Sequence[str], rows: Sequence[Sequence[str]], align: Sequence[str] | None = None) -> str:
    """A markdown pipe table.

    Args:
        header: the column titles.
        rows: the cells, one sequence per row.
        align: the separator cell of each column (``---`` left, ``--:`` right, ``:-:`` centred);
            default: the first column left, the others right.

    Returns:
        The table's lines, without a final newline.
    """
    align = align or ["---"] + ["--:"] * (len(header) - 1)
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(align) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)
