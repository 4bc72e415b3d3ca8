"""The plots of one tracking run: paths, errors with motion and time, and joint motion, per point k.

:func:`tracking_figures` builds the figures of a run (complete or partial); :func:`plot_tracking`
writes them into the run's folder. Fixed margins instead of a constrained layout halve the
drawing time, and the CLI's ``track`` draws these after every run.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from coopik.exceptions import InputError
from coopik.model.joint_groups import JointGroup
from coopik.report.canvas import floor_line, legend_outside, log_minor_ticks, plain_ticks, positive, save_figure
from coopik.report.goal_panels import CLEARANCE, ORIENTATION, draw_clearance, draw_orientation_errors, goal_panels
from coopik.report.joint_panels import JointPanel, draw_joints, joint_panels
from coopik.report.point_series import MARKED_POINTS, per_point, series
from coopik.report.style import algorithm_label, ee_color, time_note
from coopik.run.result_files import PLOT_FILES

__all__ = ["MARKED_POINTS", "TRACKING_FILES", "tracking_figures", "plot_tracking"]

TRACKING_FILES = PLOT_FILES

# Markers of the points a solver's later phases solved (the local solver's own are unmarked).
_PHASE_MARKERS = {"restart": ("o", "tab:orange", "restart"), "global": ("D", "tab:red", "global search")}
_DESIRED = {"color": "black", "linewidth": 2.5, "alpha": 0.25}  # the desired path, drawn under the obtained
_PER_POINT = ("x", "errors", "positions", "motion", "time")
_GOAL_PANEL_HEIGHT = 2.1  # [in] the errors figure grows by this per goal or motion panel
_GOAL_HEADINGS = {ORIENTATION: "orientation error", CLEARANCE: "clearance"}
# [m or rad] a linear axis spans at least this much: a height or a joint held constant to 1e-13
# reads 0.345 ... 0.355, not an offset of 1e-13
_MIN_SPAN = 0.01


def _check(result: Any) -> None:
    """The per-point arrays of ``result`` agree on the points solved and on the joints."""
    names = _PER_POINT + tuple(n for n in ("orientation_errors", "clearance") if getattr(result, n, None) is not None)
    lengths = {name: len(np.asarray(getattr(result, name))) for name in names}
    if len(set(lengths.values())) > 1:
        listed = ", ".join(f"{n} {k}" for n, k in lengths.items())
        raise InputError(f"the result's per-point arrays disagree on the points solved: {listed}", name="result")
    x = np.asarray(result.x)
    if x.ndim != 2 or x.shape[1] != len(result.joint_names):
        raise InputError(
            f"the result's x has shape {x.shape}, not (K, {len(result.joint_names)}) for its joint names",
            name="result",
        )
    if len(np.asarray(result.targets)) < lengths["x"]:
        raise InputError("the result has solved more points than its path has", name="result")


def tracking_figures(result: Any, *, groups: Sequence[JointGroup] | None = None) -> dict[str, Figure]:
    """The figures of one tracking run, by the file name they are written as.

    ``tracking_paths.png``: desired vs obtained paths in x-y, and their height vs k;
    ``tracking_errors.png``: position error per end-effector with the tolerance (and the points
    a restart or a global search solved), then, for a run with such goals, orientation error
    per end-effector and clearance (:mod:`coopik.report.goal_panels`), motion and solve time,
    each vs k;
    ``tracking_joints.png``: every joint vs k, a column per robot and a row per joint group.
    Works for a partial run (the points solved so far; the desired path is drawn whole).

    Args:
        result: a :class:`~coopik.run.result.TrackingResult` (or an object with its attributes).
        groups: the joint groups (default: the result's robot's, see
            :func:`coopik.report.joint_panels.groups_of`).

    Returns:
        ``{file name: Figure}`` in the order of :data:`TRACKING_FILES`.

    Raises:
        InputError: the result's per-point arrays disagree in length, or x with its joint names.
    """
    _check(result)
    title = algorithm_label(str(getattr(result, "algorithm", "")))
    panels = joint_panels(result, groups)
    figures = [
        _paths_figure(result, title),
        _errors_figure(result, title, panels),
        _joints_figure(result, title, panels),
    ]
    return dict(zip(TRACKING_FILES, figures))


def plot_tracking(
    result: Any, folder: str | Path, *, dpi: float = 100, groups: Sequence[JointGroup] | None = None
) -> list[Path]:
    """The plots of one tracking run (:func:`tracking_figures`), written into its results folder.

    Args:
        result: a :class:`~coopik.run.result.TrackingResult`.
        folder: the folder to write into (created if needed).
        dpi: resolution.
        groups: the joint groups (default: the result's robot's).

    Returns:
        The files written: ``tracking_paths.png``, ``tracking_errors.png``, ``tracking_joints.png``.

    Raises:
        InputError: the result's arrays disagree (see :func:`tracking_figures`).
    """
    figures = tracking_figures(result, groups=groups)
    return [save_figure(fig, Path(folder) / name, dpi) for name, fig in figures.items()]


def _paths_figure(result: Any, title: str) -> Figure:
    obtained = np.asarray(result.positions, dtype=float)
    full = np.asarray(result.targets, dtype=float)
    k = np.arange(obtained.shape[0])  # points counted from 0, as in the CSV files and the CLI
    fig = Figure(figsize=(11, 4.2))
    fig.subplots_adjust(left=0.07, right=0.80, bottom=0.12, top=0.86, wspace=0.25)
    ax_xy, ax_z = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    for e, name in enumerate(result.end_effectors):
        color = ee_color(e)
        ax_xy.plot(full[:, e, 0], full[:, e, 1], "-", **_DESIRED)
        dots = per_point(len(k), line=False)
        series(ax_xy, "plot", obtained[:, e, 0], obtained[:, e, 1], dots, color=color, label=f"{name} obtained")
        ax_z.plot(np.arange(len(full)), full[:, e, 2], "-", **_DESIRED)
        series(ax_z, "plot", k, obtained[:, e, 2], dots, color=color)
    ax_xy.plot([], [], "-", **_DESIRED, label="desired")
    ax_xy.set_aspect("equal", adjustable="datalim")
    ax_xy.set(xlabel="x [m]", ylabel="y [m]", title="end-effector paths (x–y)")
    ax_z.set(xlabel="point k", ylabel="z [m]", title="height")
    # one legend for both panels (same colours), beside them
    fig.legend(*ax_xy.get_legend_handles_labels(), loc="upper left", bbox_to_anchor=(0.81, 0.86), fontsize="small")
    for ax in (ax_xy, ax_z):
        ax.grid(True, alpha=0.3)
    plain_ticks(ax_xy)
    plain_ticks(ax_z, min_span=_MIN_SPAN)
    fig.suptitle(f"{title}: desired and obtained paths")
    return fig


def _motion_parts(result: Any, panels: Sequence[Sequence[JointPanel]]) -> list[tuple[str, np.ndarray]]:
    """``(axis label, step per point)`` of the motion panels: the lengths' step [m] and the angles' [rad].

    The step of a unit is the norm of ``x(k) - x(k-1)`` over that unit's variables (the point
    before the first is ``result.x0``; without it the first point's step is not drawn), so the
    squares of the parts add up to the ``motion`` column's. A result whose variables' units are
    not all known keeps that one mixed norm.
    """
    units = {c: panel.unit for robot in panels for panel in robot for c in panel.columns}
    motion = np.asarray(result.motion, dtype=float)
    x = np.asarray(result.x, dtype=float)
    if len(units) != x.shape[1] or "" in units.values():
        return [("joint motion\n[m and rad, one norm]", motion)]
    x0 = getattr(result, "x0", None)
    first = np.full((1, x.shape[1]), np.nan) if x0 is None else np.asarray(x0, dtype=float).reshape(1, -1)
    step = np.diff(np.concatenate([first, x]), axis=0)
    parts = []
    for unit, what in (("m", "lengths"), ("rad", "angles")):
        columns = [c for c, u in units.items() if u == unit]
        if columns:
            parts.append((f"step of the {what} [{unit}]", np.linalg.norm(step[:, columns], axis=1)))
    return parts


def _k_column(fig: Figure, rows: int, cols: int, column: int, count: int) -> list[Any]:
    """The top ``count`` panels of ``column`` on a ``rows`` x ``cols`` grid, sharing one k axis.

    Its tick labels are under the last panel only; the grid lines carry k up.
    """
    axes = [fig.add_subplot(rows, cols, column + 1)]
    axes += [fig.add_subplot(rows, cols, p * cols + column + 1, sharex=axes[0]) for p in range(1, count)]
    for ax in axes[:-1]:
        ax.tick_params(labelbottom=False)
    return axes


def _errors_figure(result: Any, title: str, panels: Sequence[Sequence[JointPanel]]) -> Figure:
    errors = np.asarray(result.errors, dtype=float)
    k = np.arange(errors.shape[0])  # points counted from 0, as in the CSV files and the CLI
    goals = goal_panels(result)
    motions = _motion_parts(result, panels)
    height = 5.5 + _GOAL_PANEL_HEIGHT * (len(goals) + len(motions))
    fig = Figure(figsize=(10.5, height))
    fig.subplots_adjust(left=0.09, right=0.74, bottom=0.56 / height, top=1 - 0.56 / height, hspace=0.25)
    rows = 2 + len(goals) + len(motions)
    axes = _k_column(fig, rows, 1, 0, rows)
    style = per_point(len(k), line=True)
    for e, name in enumerate(result.end_effectors):
        series(axes[0], "semilogy", k, positive(errors[:, e]), style, color=ee_color(e), label=f"e{e} ({name})")
    tol = getattr(result, "tolerance", None)
    if tol:
        axes[0].axhline(float(tol), color="gray", linestyle=":", label="tolerance")
    floor_line(axes[0], errors)
    _mark_phases(axes[0], k, errors.max(axis=1), getattr(result, "phase", None))
    axes[0].set_ylabel("position error [m]")
    for ax, panel in zip(axes[1:], goals):
        (draw_orientation_errors if panel == ORIENTATION else draw_clearance)(ax, result, k, style)
    for ax, (label, motion) in zip(axes[1 + len(goals) :], motions):
        series(ax, "semilogy", k, positive(motion), style, color="tab:gray")
        floor_line(ax, motion)
        ax.set_ylabel(label)
    ax_time = axes[-1]
    algorithm = str(getattr(result, "algorithm", ""))
    series(ax_time, "plot", k, np.asarray(result.time, dtype=float) * 1e3, style, color="tab:green")
    ax_time.set_ylabel("time per point [ms]")
    note = time_note(algorithm)
    if note:
        ax_time.set_title(f"{algorithm_label(algorithm)}: {note}", fontsize="small", loc="left")
    ax_time.set_xlabel("point k")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        plain_ticks(ax)
        log_minor_ticks(ax)
        if ax.get_legend_handles_labels()[0]:
            legend_outside(ax)
    heading = ", ".join(["position error" if goals else "error", *(_GOAL_HEADINGS[panel] for panel in goals)])
    fig.suptitle(f"{title}: {heading}, motion and time per point")
    return fig


def _mark_phases(ax: Any, k: np.ndarray, worst: np.ndarray, phase: Any) -> None:
    """Ring the points solved by a restart or a global search, when the run has local phases at all."""
    if phase is None:
        return
    phase = np.asarray(phase)
    if not (phase == "local").any() and not (phase == "restart").any():
        return  # a population algorithm's run: every point is a global search, nothing to point out
    for name, (marker, color, label) in _PHASE_MARKERS.items():
        at = phase[: k.size] == name
        if at.any():
            ax.scatter(
                k[at],
                positive(worst[at]),
                s=40,
                marker=marker,
                facecolors="none",
                edgecolors=color,
                linewidths=1.2,
                label=f"{label} ({int(at.sum())})",
                zorder=3,
            )


def _joints_figure(result: Any, title: str, robots: Sequence[Sequence[JointPanel]]) -> Figure:
    names = list(result.joint_names)
    x = np.asarray(result.x, dtype=float)
    rows, cols = max(len(panels) for panels in robots), len(robots)
    # each column: its axes [in], then its legend (the model's joint names) in the room to their right
    left, axes_width, legend_width = 0.85, 3.7, 1.75
    width = cols * (left + axes_width + legend_width)
    height = 2.3 * rows + 0.8
    fig = Figure(figsize=(width, height))
    fig.subplots_adjust(
        left=left / width,
        right=1 - legend_width / width,
        bottom=0.55 / height,
        top=1 - 0.75 / height,
        wspace=(legend_width + left) / axes_width,
        hspace=0.22,
    )
    for c, panels in enumerate(robots):
        axes = _k_column(fig, rows, cols, c, len(panels))
        for ax, panel in zip(axes, panels):
            draw_joints(ax, x, panel.group, columns=panel.columns, names=names)
            ax.set_ylabel(panel.title)
            ax.grid(True, alpha=0.3)
            plain_ticks(ax, min_span=_MIN_SPAN)
            legend_outside(ax, fontsize="x-small")
        axes[0].set_title(panels[0].group.robot)
        axes[-1].set_xlabel("point k")
    fig.suptitle(f"{title}: joint motion")
    return fig
