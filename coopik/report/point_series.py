"""How a run's per-point series is drawn: a dot per point on short runs, a plain line on long ones."""

from __future__ import annotations

from typing import Any

__all__ = ["MARKED_POINTS", "per_point", "series"]

MARKED_POINTS = 1000  # runs up to this many points draw a dot per point; longer ones draw lines


def per_point(n: int, line: bool) -> dict:
    """The style of a per-point series of ``n`` points (``line``: dots joined by a thin line).

    On a long run the dots merge into a line anyway, and drawing them costs seconds.
    """
    if n > MARKED_POINTS:
        return {"fmt": "-", "linewidth": 0.8}
    return {"fmt": ".-" if line else ".", "markersize": 3} | ({"linewidth": 0.6} if line else {})


def series(ax: Any, plot: str, x: Any, y: Any, style: dict, **kwargs: Any) -> None:
    """Draw ``y`` vs ``x`` with the axes' method ``plot`` (``"plot"``, ``"semilogy"``) in ``style``."""
    style = dict(style)
    getattr(ax, plot)(x, y, style.pop("fmt"), **style, **kwargs)
