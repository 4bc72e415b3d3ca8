"""The study's figures (the paper's Figs. 6-13): errors, motion and time per algorithm, paths, joints.

Inputs are :class:`~coopik.run.result.TrackingResult` objects, or anything with the same
attributes (``errors``, ``motion``, ``time``, ``x``, ``positions``, ``targets``,
``joint_names``, ``end_effectors``), grouped as ``results[algorithm][path]`` (part 1),
``{path: result}`` (one algorithm) or ``runs[path] = [result, ...]`` (part 2). The joint
figures take the joint groups (:mod:`coopik.model.joint_groups`) or find them from the first result.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from coopik import paper
from coopik.model.joint_groups import JointGroup, by_robot
from coopik.report.canvas import (
    boxes,
    fixed_grid,
    grid,
    legend_patch,
    log_minor_ticks,
    plain_ticks,
    positive,
    save_figure,
    solved_targets,
)
from coopik.report.joint_panels import draw_joints, groups_of
from coopik.report.style import (
    Results,
    Runs,
    algorithm_color,
    algorithm_label,
    algorithms_of,
    ee_color,
    ordered,
    path_label,
    paths_of,
)

__all__ = [
    "plot_position_error",
    "plot_motion_error",
    "plot_time",
    "plot_paths_xy",
    "plot_paths_3d",
    "plot_joints",
    "plot_runs_overlay",
]

_DESIRED = {"color": "black", "linewidth": 2.5, "alpha": 0.25}  # the desired path, drawn under the obtained
# [in] the margins of a grid of 2-D panels: tick labels and an axis label left of and below each
# panel, the figure's title and a panel's title above (fixed: a constrained layout draws the
# figure an extra time to place them)
_MARGINS = {"left": 0.8, "right": 0.25, "top": 0.65, "bottom": 0.55, "wgap": 0.85, "hgap": 0.8}
# a box plot's log axis within a decade labels its minor ticks too ("9 x 10^-3"): wider on the left
_BOX_MARGINS = _MARGINS | {"left": 1.05, "wgap": 1.1, "bottom": 0.4}
# a 3-D panel draws its axis labels inside its box, less the room its projection leaves; the top
# holds the figure's title above the first row's panel titles
_MARGINS_3D = {"left": 0.1, "right": 0.1, "top": 0.8, "bottom": 0.1, "wgap": 0.2, "hgap": 0.3}
_LEGEND_ROOM = 1.75  # [in] to the right of the panels, for a legend of end-effector names


def plot_position_error(results: Results, file: str | Path, *, dpi: float = 100) -> Path:
    """Box plots of the position error of every end-effector per algorithm, one panel per path (Fig. 6).

    Args:
        results: ``results[algorithm][path]``.
        file: the PNG to write.
        dpi: resolution.

    Returns:
        ``file``.
    """
    algorithms, paths = algorithms_of(results), paths_of(results)
    fig, axes = _panels(paths, 5.5, 3.6, legend=0.7, margins=_BOX_MARGINS)
    n_ee = max((np.asarray(r.errors).shape[1] for per in results.values() for r in per.values()), default=2)
    for ax, path in zip(axes, paths):
        data, pos, colors, ticks = [], [], [], []
        for a_i, a in enumerate(algorithms):
            r = results[a].get(path)
            for e in range(n_ee):
                data.append(positive(np.asarray(r.errors)[:, e]) if r is not None else np.empty(0))
                pos.append(a_i * (n_ee + 1) + e)
                colors.append(ee_color(e))
            ticks.append(a_i * (n_ee + 1) + (n_ee - 1) / 2)
        boxes(ax, data, pos, colors, width=0.8)
        _box_axes(ax, ticks, algorithms, "position error [m]")
        tol = _tolerance(results, path)
        if tol:
            ax.axhline(tol, color="gray", linestyle=":", linewidth=1)
    handles = [legend_patch(ee_color(e), f"e{e + 1}") for e in range(n_ee)]
    _legend_right(fig, handles=handles)
    fig.suptitle("Position error per IK point (dotted: tolerance)")
    return save_figure(fig, file, dpi)


def _panels(
    paths: Sequence[str], width: float, height: float, legend: float = 0.0, margins: dict | None = None, **subplot: Any
) -> tuple[Figure, list[Any]]:
    """A figure of one panel per path on a near-square grid, titled by its path.

    Args:
        paths: the paths, one panel each.
        width: [in] the figure's width per panel, margins included.
        height: [in] its height per panel, margins included.
        legend: [in] more room right of the panels, for a legend there (:func:`_legend_right`).
        margins: [in] as :data:`_MARGINS` (default).
        subplot: passed to ``add_subplot`` (e.g. ``projection="3d"``).
    """
    rows, cols = grid(len(paths))
    fig = Figure(figsize=(width * cols + legend, height * rows))
    margins = dict(_MARGINS if margins is None else margins)
    margins["right"] += legend
    fixed_grid(fig, rows, cols, **margins)
    axes = [fig.add_subplot(rows, cols, i + 1, **subplot) for i in range(len(paths))]
    for ax, path in zip(axes, paths):
        ax.set_title(f"path {path_label(path)}")
    return fig, axes


def _legend_right(fig: Figure, ax: Any = None, **kwargs: Any) -> Any:
    """A legend in the figure's right margin, level with the top of the panels (``ax``'s own, if given)."""
    top = fig.subplotpars.top
    where = {"loc": "upper left", "bbox_to_anchor": (fig.subplotpars.right + 0.01, top), "fontsize": "small"}
    if ax is None:
        return fig.legend(**where, **kwargs)
    return ax.legend(**where, bbox_transform=fig.transFigure, **kwargs)


def _box_axes(ax: Any, ticks: Sequence[float], algorithms: Sequence[str], ylabel: str) -> None:
    """A panel of box plots: a log scale, the algorithms' names at ``ticks``, a grid across."""
    ax.set_yscale("log")
    log_minor_ticks(ax)
    ax.set_xticks(ticks, [algorithm_label(a) for a in algorithms])
    ax.set_ylabel(ylabel)
    ax.grid(True, axis="y", which="major", alpha=0.3)


def _tolerance(results: Results, path: str) -> float | None:
    for per in results.values():
        r = per.get(path)
        tol = getattr(r, "tolerance", None) if r is not None else None
        if tol:
            return float(tol)
    return None


def _per_algorithm_boxes(results: Results, field: str, file: str | Path, ylabel: str, title: str, dpi: float) -> Path:
    algorithms, paths = algorithms_of(results), paths_of(results)
    fig, axes = _panels(paths, 5.0, 3.4, margins=_BOX_MARGINS)
    for ax, path in zip(axes, paths):
        data = [positive(getattr(results[a][path], field)) if path in results[a] else np.empty(0) for a in algorithms]
        boxes(ax, data, list(range(len(algorithms))), [algorithm_color(a, j) for j, a in enumerate(algorithms)])
        _box_axes(ax, range(len(algorithms)), algorithms, ylabel)
    fig.suptitle(title)
    return save_figure(fig, file, dpi)


def plot_motion_error(results: Results, file: str | Path, *, dpi: float = 100) -> Path:
    """Box plots of the motion error ``||x(k) - x(k-1)||`` per algorithm, one panel per path (Fig. 7).

    Args:
        results: ``results[algorithm][path]``.
        file: the PNG to write.
        dpi: resolution.

    Returns:
        ``file``.
    """
    return _per_algorithm_boxes(results, "motion", file, "||x(k) − x(k−1)|| [m, rad]", "Motion error per IK point", dpi)


def plot_time(results: Results, file: str | Path, *, dpi: float = 100) -> Path:
    """Box plots of the solve time per IK point per algorithm, one panel per path (Fig. 8).

    Args:
        results: ``results[algorithm][path]``.
        file: the PNG to write.
        dpi: resolution.

    Returns:
        ``file``.
    """
    return _per_algorithm_boxes(results, "time", file, "time per IK point [s]", "Execution time per IK point", dpi)


def plot_paths_xy(results_by_path: Mapping[str, Any], file: str | Path, *, title: str = "", dpi: float = 100) -> Path:
    """Desired and obtained end-effector paths in the x-y plane, one panel per path (Fig. 9).

    Args:
        results_by_path: ``{path: result}`` (e.g. ``results["sde"]``).
        file: the PNG to write.
        title: figure title.
        dpi: resolution.

    Returns:
        ``file``.
    """
    paths = ordered(results_by_path, paper.PATHS)
    fig, axes = _panels(paths, 4.8, 4.2, legend=_LEGEND_ROOM)
    for i, (ax, path) in enumerate(zip(axes, paths)):
        r = results_by_path[path]
        desired, obtained = solved_targets(r), np.asarray(r.positions, dtype=float)
        for e, name in enumerate(r.end_effectors):
            ax.plot(desired[:, e, 0], desired[:, e, 1], "-", **_DESIRED)
            ax.plot(
                obtained[:, e, 0], obtained[:, e, 1], ".", color=ee_color(e), markersize=2.5, label=f"{name} obtained"
            )
        ax.plot([], [], "-", **_DESIRED, label="desired")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.grid(True, alpha=0.3)
        plain_ticks(ax)
        if i == 0:  # one legend for all panels (the same colours), beside them
            _legend_right(fig, ax)
    fig.suptitle(title or "Desired and obtained end-effector paths (x–y)")
    return save_figure(fig, file, dpi)


def plot_paths_3d(
    results_by_path: Mapping[str, Any],
    file: str | Path,
    *,
    title: str = "",
    dpi: float = 100,
    groups: Sequence[JointGroup] | None = None,
) -> Path:
    """Desired and obtained end-effector paths in 3-D, with the platforms' paths on the floor (Fig. 10).

    Args:
        results_by_path: ``{path: result}``.
        file: the PNG to write.
        title: figure title.
        dpi: resolution.
        groups: the joint groups (default: the first result's); a base group with ``floor``
            columns draws its robot's platform.

    Returns:
        ``file``.
    """
    paths = ordered(results_by_path, paper.PATHS)
    groups = groups_of(results_by_path[paths[0]], groups) if paths else []
    platforms = [g for g in groups if g.floor is not None]
    fig, axes = _panels(paths, 5.0, 4.4, legend=_LEGEND_ROOM, margins=_MARGINS_3D, projection="3d")
    for i, (ax, path) in enumerate(zip(axes, paths)):
        r = results_by_path[path]
        desired, obtained = solved_targets(r), np.asarray(r.positions, dtype=float)
        for e, name in enumerate(r.end_effectors):
            color = ee_color(e)
            ax.plot(desired[:, e, 0], desired[:, e, 1], desired[:, e, 2], "-", **_DESIRED)
            ax.plot(obtained[:, e, 0], obtained[:, e, 1], obtained[:, e, 2], ".", color=color, markersize=2, label=name)
        x = np.asarray(r.x, dtype=float)
        for e, group in enumerate(platforms):
            base = x[:, list(group.floor)]
            ax.plot(
                *(base[:, 0], base[:, 1], np.zeros(len(base))),
                "-",
                color=ee_color(e),
                linewidth=0.8,
                alpha=0.6,
                label=f"{group.robot} platform",
            )
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        plain_ticks(ax, min_span=0.01)  # [m] a height held constant to 1e-13 reads 0.345 ... 0.355
        if i == 0:  # one legend for all panels (the same colours), beside them
            _legend_right(fig, ax)
    fig.suptitle(title or "Desired (grey) and obtained end-effector paths, platform paths on the floor")
    return save_figure(fig, file, dpi)


def plot_joints(
    results_by_path: Mapping[str, Any],
    file: str | Path,
    *,
    robot: int = 0,
    title: str = "",
    dpi: float = 100,
    groups: Sequence[JointGroup] | None = None,
) -> Path:
    """Joint motion of one robot vs the path point k, one column per path (Figs. 11-12).

    Args:
        results_by_path: ``{path: result}``.
        file: the PNG to write.
        robot: which robot of the model (0 = the first, the master), the last if too large.
        title: figure title.
        dpi: resolution.
        groups: the joint groups (default: the first result's); one row per group of the robot.

    Returns:
        ``file``.
    """
    paths = ordered(results_by_path, paper.PATHS)
    robots = by_robot(groups_of(results_by_path[paths[0]], groups))
    parts = robots[min(robot, len(robots) - 1)]
    rows, cols = len(parts), len(paths)
    fig = Figure(figsize=(3.6 * cols + 1.0, 2.6 * rows + 0.6))
    # the rows' names left of the first column, the legends right of the last (joint names, x-small)
    fixed_grid(fig, rows, cols, left=0.95, right=1.3, top=0.65, bottom=0.5, wgap=0.75, hgap=0.35)
    for c, path in enumerate(paths):
        x = np.asarray(results_by_path[path].x, dtype=float)
        axes = [fig.add_subplot(rows, cols, p * cols + c + 1) for p in range(rows)]
        for ax, group in zip(axes, parts):
            draw_joints(ax, x, group)
            ax.grid(True, alpha=0.3)
            plain_ticks(ax, min_span=0.01)  # [m or rad] a joint held still reads plainly
            if c == 0:
                ax.set_ylabel(group.title)
            if c == cols - 1:
                ax.legend(fontsize="x-small", loc="center left", bbox_to_anchor=(1.0, 0.5))
        axes[0].set_title(f"path {path_label(path)}")
        axes[-1].set_xlabel("k")
    fig.suptitle(title or f"Joint motion of {parts[0].robot}")
    return save_figure(fig, file, dpi)


def plot_runs_overlay(
    runs: Runs, file: str | Path, *, title: str = "", dpi: float = 100, groups: Sequence[JointGroup] | None = None
) -> Path:
    """Joint motion of every repeated run, thin and overlaid: one row per path, one column per joint group (Fig. 13).

    Args:
        runs: ``runs[path] = [result, ...]``.
        file: the PNG to write.
        title: figure title.
        dpi: resolution.
        groups: the joint groups (default: the first run's).

    Returns:
        ``file``.
    """
    paths = [p for p in ordered(runs, paper.PATHS) if runs[p]]
    columns = groups_of(runs[paths[0]][0], groups)
    rows, cols = len(paths), len(columns)
    # each column's legend (its group's joint names) under its last panel, off the data
    legend_room = 0.16 * np.ceil(max(len(g.indices) for g in columns) / 3)
    fig = Figure(figsize=(3.3 * cols + 0.8, 2.4 * rows + 0.6 + legend_room))
    fixed_grid(fig, rows, cols, left=0.85, right=0.2, top=0.65, bottom=0.55 + legend_room, wgap=0.75, hgap=0.35)
    height = fig.get_size_inches()[1]
    for r_i, path in enumerate(paths):
        for c_i, group in enumerate(columns):
            ax = fig.add_subplot(rows, cols, r_i * cols + c_i + 1)
            for n, result in enumerate(runs[path]):
                draw_joints(ax, np.asarray(result.x, dtype=float), group, alpha=0.35, linewidth=0.6, label=n == 0)
            ax.grid(True, alpha=0.3)
            plain_ticks(ax, min_span=0.01)  # [m or rad] a joint held still reads plainly
            if r_i == 0:
                ax.set_title(f"{group.robot} {group.title}", fontsize="medium")
            if r_i == rows - 1:
                box = ax.get_position()
                legend = ax.legend(
                    fontsize="xx-small",
                    loc="upper center",
                    bbox_to_anchor=(box.x0 + box.width / 2, box.y0 - 0.45 / height),
                    bbox_transform=fig.transFigure,
                    ncols=3,
                )
                for handle in legend.legend_handles:  # the runs' thin lines are faint; their key is not
                    if handle is not None:
                        handle.set_alpha(1.0)
                        handle.set_linewidth(1.2)
            if c_i == 0:
                ax.set_ylabel(f"path {path_label(path)}")
            if r_i == rows - 1:
                ax.set_xlabel("k")
    n_runs = max(len(runs[p]) for p in paths)
    fig.suptitle(title or f"Joint motion of {n_runs} runs per path (each run a thin line)")
    return save_figure(fig, file, dpi)
