"""The plot of a timed motion: each joint's velocity and acceleration against time, with its limits.

One row per kind of variable (lengths [m], angles [rad]), a velocity and an acceleration panel
in each; every joint's curve in its own colour, its limits as dashed lines of the same colour
at ±limit, the model's joint names in a legend to the right of the row, outside the data.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from coopik.exceptions import InputError
from coopik.report.canvas import fixed_grid, save_figure

__all__ = ["timing_figure", "plot_timing"]

_KINDS = ((False, "m"), (True, "rad"))  # (angular, unit) of a row
_NAMES_PER_COLUMN = 14  # a legend's column of joint names holds this many
_LEGEND_COLUMN = 1.45  # [in] the width of one such column (at "small")


def _colors(n: int) -> list[Any]:
    from matplotlib import colormaps

    cmap = colormaps["tab10" if n <= 10 else "tab20"]
    return [cmap(i % cmap.N) for i in range(n)]


def timing_figure(motion: Any) -> Figure:
    """The figure of ``motion`` (a :class:`~coopik.motion.timing.TimedMotion` with its limits and units).

    Raises:
        InputError: the motion has no limits or units (one read back from ``motion.csv``).
    """
    if motion.limits is None or motion.angular is None:
        raise InputError("the motion has no limits or units to plot (time the run with coopik.retime)", name="motion")
    angular = np.asarray(motion.angular, dtype=bool)
    rows = [(flag, unit) for flag, unit in _KINDS if np.any(angular == flag)]
    fig = Figure(figsize=(13.0, 3.6 * len(rows)))
    # fixed margins (a constrained layout draws the figure once more to find them): the legends'
    # columns of joint names to the right of the rows
    columns = max(1 + int(np.sum(angular == flag)) // _NAMES_PER_COLUMN for flag, _ in rows)
    right = 0.25 + _LEGEND_COLUMN * columns
    fixed_grid(fig, len(rows), 2, left=0.8, right=right, top=0.55, bottom=0.5, wgap=0.85, hgap=0.75)
    axes = fig.subplots(len(rows), 2, squeeze=False)
    t = np.asarray(motion.t)
    limits = (motion.limits.velocity, motion.limits.acceleration)
    for (flag, unit), row in zip(rows, axes):
        joints = np.flatnonzero(angular == flag)
        colors = _colors(joints.size)
        for ax, values, limit, (what, per) in zip(
            row, (motion.qd, motion.qdd), limits, (("velocity", "/s"), ("acceleration", "/s²"))
        ):
            for color, j in zip(colors, joints):
                ax.plot(t, values[:, j], color=color, linewidth=1.0, label=motion.joint_names[j])
                ax.axhline(limit[j], color=color, linewidth=0.7, linestyle="--")
                ax.axhline(-limit[j], color=color, linewidth=0.7, linestyle="--")
            ax.set_xlabel("time t [s]")
            ax.set_ylabel(f"{what} [{unit}{per}]")
            ax.set_title(f"{'angular' if flag else 'linear'} {what}; dashed: ±limit")
            ax.grid(True, alpha=0.3)
        row[1].legend(
            loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize="small", ncols=1 + joints.size // _NAMES_PER_COLUMN
        )
    speed = "" if motion.object_speed is None else f", object speed ≤ {motion.object_speed:g} m/s"
    fig.suptitle(f"timed motion: {motion.duration:.3f} s{speed}")
    return fig


def plot_timing(motion: Any, file: str | Path, *, dpi: float = 110) -> Path:
    """Write :func:`timing_figure` of ``motion`` as ``file`` (PNG); returns ``file``."""
    return save_figure(timing_figure(motion), file, dpi)
