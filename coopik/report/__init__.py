"""Tables and plots of tracking runs and of the paper's comparison study.

The package holds one concern per module: :mod:`~coopik.report.markdown` (table formatting),
:mod:`~coopik.report.style` (names, colours and order), :mod:`~coopik.report.tables` (Table 2
and the part-2 spread), :mod:`~coopik.report.canvas` (figure helpers),
:mod:`~coopik.report.joint_panels` (joint groups of a result and their lines),
:mod:`~coopik.report.study_figures` (Figs. 6-13), :mod:`~coopik.report.study_report`
(:func:`write_report`), :mod:`~coopik.report.run_plots` (the plots of one run),
:mod:`~coopik.report.goal_panels` (its orientation-error and clearance panels) and
:mod:`~coopik.report.point_series` (how its per-point series are drawn).

Inputs are :class:`~coopik.run.result.TrackingResult` objects, or anything with the same
attributes (``errors``, ``motion``, ``time``, ``x``, ``positions``, ``targets``, ``found``,
``generations``, ``joint_names``, ``end_effectors``); the study groups them as
``results[algorithm][path]`` (part 1) and ``runs[path] = [result, ...]`` (part 2). The paper's
numbers (reconstruction §7, :mod:`coopik.paper`) sit beside ours in every table.
"""

from __future__ import annotations

from coopik._core.extras import require

# every figure is matplotlib's, an optional extra: say which before a module fails on it
require("matplotlib", "report", "coopik's plots and reports")

from coopik.report.run_plots import plot_tracking, tracking_figures
from coopik.report.study_figures import (
    plot_joints,
    plot_motion_error,
    plot_paths_3d,
    plot_paths_xy,
    plot_position_error,
    plot_runs_overlay,
    plot_time,
)
from coopik.report.study_report import write_report
from coopik.report.style import ALGORITHM_LABELS
from coopik.report.tables import JUMP_STEP, motion_time_table, part2_table, rms_table, table2, tolerance_table

__all__ = [
    "ALGORITHM_LABELS",
    "JUMP_STEP",
    "table2",
    "rms_table",
    "motion_time_table",
    "tolerance_table",
    "part2_table",
    "plot_position_error",
    "plot_motion_error",
    "plot_time",
    "plot_paths_xy",
    "plot_paths_3d",
    "plot_joints",
    "plot_runs_overlay",
    "plot_tracking",
    "tracking_figures",
    "write_report",
]
