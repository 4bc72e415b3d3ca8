"""Drawing helpers shared by the figures: Agg figures saved to files, panel grids, log-safe values, boxes.

Everything is drawn on :class:`matplotlib.figure.Figure` objects with the Agg canvas, never
through ``pyplot``: no global backend is switched, no window can open, and a study can write
its figures from any process or thread.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import LogLocator

__all__ = [
    "LOG_FLOOR",
    "FLOOR_LABEL",
    "save_figure",
    "grid",
    "fixed_grid",
    "positive",
    "floor_line",
    "plain_ticks",
    "MINOR_DECADES",
    "log_minor_ticks",
    "legend_outside",
    "boxes",
    "legend_patch",
    "solved_targets",
]

# Log axes cannot show zero; an exact zero (e.g. an error of a point solved to machine
# precision) is drawn at this floor instead of being dropped.
LOG_FLOOR = 1e-12
#: The legend entry of the line :func:`floor_line` draws, so that a reader knows.
FLOOR_LABEL = f"values below {LOG_FLOOR:g} drawn at {LOG_FLOOR:g}"


def save_figure(fig: Figure, file: str | Path, dpi: float) -> Path:
    """Write ``fig`` as ``file`` (its folder created if needed) at ``dpi``; returns ``file``.

    The figures' margins are fixed (:func:`fixed_grid`), sized for the usual names; a legend
    that runs off the figure (a team's long joint or end-effector names) widens the image to
    hold it, at the cost of one more layout pass for that figure only.
    """
    file = Path(file)
    file.parent.mkdir(parents=True, exist_ok=True)
    if _legend_runs_off(fig, dpi):
        fig.savefig(file, dpi=dpi, bbox_inches="tight", pad_inches=0.05)
    else:
        fig.savefig(file, dpi=dpi)
    return file


def _legend_runs_off(fig: Figure, dpi: float) -> bool:
    """Whether a legend of ``fig`` drawn at ``dpi`` runs off the figure (measured without drawing the figure)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    legends = [*fig.legends, *(ax.get_legend() for ax in fig.axes)]
    if not any(legend is not None for legend in legends):
        return False
    if not isinstance(fig.canvas, FigureCanvasAgg):
        FigureCanvasAgg(fig)
    fig.set_dpi(dpi)  # text is measured at the dpi it is written at
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]  # Agg's
    inside = fig.bbox.padded(1.0)  # [px] a pixel's rounding
    for legend in legends:
        if legend is not None:
            box = legend.get_window_extent(renderer)
            if box.x0 < inside.x0 or box.x1 > inside.x1 or box.y0 < inside.y0 or box.y1 > inside.y1:
                return True
    return False


def grid(n: int, max_cols: int = 2) -> tuple[int, int]:
    """``(rows, cols)`` of a grid of ``n`` panels at most ``max_cols`` wide."""
    cols = min(max(n, 1), max_cols)
    return math.ceil(max(n, 1) / cols), cols


def fixed_grid(
    fig: Figure, rows: int, cols: int, *, left: float, right: float, top: float, bottom: float, wgap: float, hgap: float
) -> None:
    """Place ``fig``'s ``rows`` x ``cols`` subplot grid by margins and gaps in inches.

    Instead of ``layout="constrained"``, which lays a figure out by drawing it once more (a third
    to a half of its drawing time): the figure's own margins, for its labels, titles and legends.
    """
    width, height = fig.get_size_inches()
    axes_width = (width - left - right - (cols - 1) * wgap) / cols
    axes_height = (height - top - bottom - (rows - 1) * hgap) / rows
    fig.subplots_adjust(
        left=left / width,
        right=1 - right / width,
        bottom=bottom / height,
        top=1 - top / height,
        wspace=wgap / axes_width,
        hspace=hgap / axes_height,
    )


def positive(values: Any) -> np.ndarray:
    """``values`` flattened, with everything below :data:`LOG_FLOOR` raised to it (for log axes)."""
    return np.maximum(np.asarray(values, dtype=float).ravel(), LOG_FLOOR)


def floor_line(ax: Any, values: Any) -> bool:
    """A labelled line at :data:`LOG_FLOOR` if any of ``values`` lies below it (and is drawn there).

    Returns:
        Whether the line was drawn.
    """
    values = np.asarray(values, dtype=float).ravel()
    below = bool(np.any(values[~np.isnan(values)] < LOG_FLOOR))
    if below:
        ax.axhline(LOG_FLOOR, color="0.55", linestyle="-.", linewidth=0.9, label=FLOOR_LABEL, zorder=1)
    return below


def plain_ticks(ax: Any, min_span: float | None = None) -> None:
    """Tick labels that read as they are: no offset ("1e-13+3.5e-1") and no multiplier on a linear axis.

    Args:
        ax: the axes, drawn (its data limits set); a 3-D one's z axis too.
        min_span: a y range (a 3-D axes' z range) narrower than this (a series constant to
            1e-13) is widened to it around its middle, so that the ticks need few digits; None
            keeps the limits.
    """
    from matplotlib.ticker import ScalarFormatter

    z = getattr(ax, "zaxis", None)
    for axis in (ax.xaxis, ax.yaxis, z):
        formatter = None if axis is None else axis.get_major_formatter()
        if isinstance(formatter, ScalarFormatter):
            formatter.set_useOffset(False)
            formatter.set_scientific(False)
    get, set_, scale = (
        (ax.get_zlim, ax.set_zlim, "linear") if z is not None else (ax.get_ylim, ax.set_ylim, ax.get_yscale())
    )
    if min_span is not None and scale == "linear":
        lo, hi = get()
        if hi - lo < min_span:
            middle = 0.5 * (lo + hi)
            set_(middle - 0.5 * min_span, middle + 0.5 * min_span)


#: A log axis spanning more decades than this gets no minor ticks: matplotlib labels none of them
#: beyond one decade, so there they are unlabelled clutter, and each costs a tick's artists
#: (24-40 of them on a multi-decade axis were a third of a run's error figure's drawing time).
MINOR_DECADES = 2.0


def log_minor_ticks(ax: Any) -> None:
    """Minor ticks (2..9 x 10^n) on the axes' log axes only while they span at most :data:`MINOR_DECADES`.

    Decided when drawn, from the axis' limits then; call after the axis is made log.
    """
    for axis in (ax.xaxis, ax.yaxis):
        if axis.get_scale() == "log":
            axis.set_minor_locator(_FewDecadesMinor())


class _FewDecadesMinor(LogLocator):
    """A log axis' minor ticks, none when the axis spans more than :data:`MINOR_DECADES`."""

    def __init__(self) -> None:
        super().__init__(subs="auto")

    def tick_values(self, vmin: float, vmax: float) -> Any:
        if vmin > 0 and vmax > 0 and abs(math.log10(vmax / vmin)) > MINOR_DECADES:
            return np.array([])
        return super().tick_values(vmin, vmax)


def legend_outside(ax: Any, **kwargs: Any) -> Any:
    """The axes' legend to the right of its data area, top-aligned (the figure leaves room for it)."""
    kwargs.setdefault("fontsize", "small")
    return ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, **kwargs)


def boxes(ax: Any, data: list[np.ndarray], positions: list[float], colors: list[str], width: float = 0.6) -> None:
    """Box plots of ``data`` at ``positions``, filled with ``colors`` (an empty sample draws nothing)."""
    data = [d if d.size else np.array([np.nan]) for d in data]
    box = ax.boxplot(
        data,
        positions=positions,
        widths=width,
        patch_artist=True,
        showfliers=True,
        flierprops={"markersize": 2, "alpha": 0.5},
        medianprops={"color": "black"},
    )
    for patch, color in zip(box["boxes"], colors):
        patch.set_facecolor(color)
        patch.set_alpha(0.6)


def legend_patch(color: str, label: str) -> Any:
    """A legend entry of a box's colour."""
    from matplotlib.patches import Patch

    return Patch(facecolor=color, alpha=0.6, label=label)


def solved_targets(result: Any) -> np.ndarray:
    """(K, n_ee, 3) the desired positions of the K points solved so far [m]."""
    targets = np.asarray(result.targets, dtype=float)
    return targets[: np.asarray(result.positions).shape[0]]
