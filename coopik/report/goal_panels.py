"""The goal panels of a run's error plot: orientation error per end-effector and clearance, vs k.

The figure gives each panel its legend (outside the data); a panel only labels its lines.

A run with orientation targets (``result.orientation_errors``, (K, n_ee) [rad], NaN for a free
end-effector) gets an orientation-error panel on a log scale, like the position errors; one
with collision avoidance (``result.clearance``, (K,) [m]) a clearance panel, with the asked
clearance (``result.goals["collision"]["clearance"]``) dashed and the points below it marked.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from coopik.report.canvas import floor_line, positive
from coopik.report.point_series import series
from coopik.report.style import ee_color

__all__ = ["ORIENTATION", "CLEARANCE", "goal_panels", "draw_orientation_errors", "draw_clearance"]

ORIENTATION = "orientation"
CLEARANCE = "clearance"
_TOO_CLOSE = {"marker": "x", "s": 36, "color": "tab:red", "linewidths": 1.4, "zorder": 3}


def goal_panels(result: Any) -> list[str]:
    """The goal panels ``result`` has data for: :data:`ORIENTATION`, :data:`CLEARANCE`, both or none."""
    panels = []
    if getattr(result, "orientation_errors", None) is not None:
        panels.append(ORIENTATION)
    if getattr(result, "clearance", None) is not None:
        panels.append(CLEARANCE)
    return panels


def draw_orientation_errors(ax: Any, result: Any, k: np.ndarray, style: dict) -> None:
    """Each targeted end-effector's orientation error [rad] vs ``k``, log scale, with the angle tolerance."""
    errors = np.asarray(result.orientation_errors, dtype=float)
    free = []
    for e, name in enumerate(result.end_effectors):
        column = errors[: k.size, e]
        if np.isnan(column).all():  # no target on this end-effector
            free.append(name)
            continue
        series(ax, "semilogy", k, positive(column), style, color=ee_color(e), label=f"e{e} ({name})")
    tolerance = getattr(result, "angle_tolerance", None)
    if tolerance:
        ax.axhline(float(tolerance), color="gray", linestyle=":", label="tolerance")
    floor_line(ax, errors[: k.size])
    ax.set_ylabel("orientation error [rad]")
    if free:  # the figure's legend (outside the data) lists the lines; the free ones have none
        ax.plot([], [], " ", label=f"free: {', '.join(free)}")


def draw_clearance(ax: Any, result: Any, k: np.ndarray, style: dict) -> None:
    """The least distance between the checked collision objects [m] vs ``k``; the asked one dashed, points below it marked."""
    clearance = np.asarray(result.clearance, dtype=float)[: k.size]
    series(ax, "plot", k, clearance, style, color="tab:purple", label="clearance")
    asked = result.asked_clearance
    if asked is not None:
        ax.axhline(asked, color="black", linestyle="--", linewidth=1.0, label=f"asked {asked:g} m")
        below = clearance < asked
        if below.any():
            ax.scatter(k[below], clearance[below], **_TOO_CLOSE, label=f"too close ({int(below.sum())})")
    ax.set_ylabel("clearance [m]")
