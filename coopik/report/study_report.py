"""The comparison study's report: every table and figure written into the study folder.

The joint groups are found once, from the first result (its robot, rebuilt from the model it
records), and shared by every joint figure.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from coopik.model.joint_groups import JointGroup, by_robot
from coopik.report.joint_panels import groups_of
from coopik.report.study_figures import (
    plot_joints,
    plot_motion_error,
    plot_paths_3d,
    plot_paths_xy,
    plot_position_error,
    plot_runs_overlay,
    plot_time,
)
from coopik.report.style import Results, Runs, algorithm_label, algorithms_of
from coopik.report.tables import part2_table, table2

__all__ = ["write_report"]


def write_report(
    out: str | Path,
    results: Results,
    runs: Runs | None = None,
    *,
    dpi: float = 100,
    groups: Sequence[JointGroup] | None = None,
) -> list[Path]:
    """Write every table and figure of the comparison study into ``out``.

    Files (those whose data are missing are skipped): ``table2.md``, ``part2_runs.md``,
    ``fig06_position_error.png``, ``fig07_motion_error.png``, ``fig08_time_per_point.png``,
    ``fig09_paths_xy_sde.png``, ``fig10_paths_3d_sde.png``, ``fig11_joints_<robot>_<alg>.png`` and
    ``fig12_joints_<robot>_<alg>.png`` for the first two robots (``mm1``, ``mm2`` for the
    youBots) and for SDE and CFPSO, ``fig13_runs_overlay_sde.png``.

    Args:
        out: the study folder.
        results: part 1, ``results[algorithm][path]``.
        runs: part 2, ``runs[path] = [result, ...]`` (None or empty: no part 2).
        dpi: resolution of the PNGs.
        groups: the joint groups of the results' robot (default: found from the first result).

    Returns:
        The files written.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results = {a: per for a, per in results.items() if per}
    runs = {p: rs for p, rs in (runs or {}).items() if rs}
    first = next((r for per in results.values() for r in per.values()), None)
    first = first if first is not None else next((rs[0] for rs in runs.values()), None)
    if first is not None:
        groups = groups_of(first, groups)
    written: list[Path] = []
    if results:
        table = out / "table2.md"
        table.write_text("# Comparison study, part 1: ours beside the paper's\n\n" + table2(results))
        written.append(table)
        written.append(plot_position_error(results, out / "fig06_position_error.png", dpi=dpi))
        written.append(plot_motion_error(results, out / "fig07_motion_error.png", dpi=dpi))
        written.append(plot_time(results, out / "fig08_time_per_point.png", dpi=dpi))
        hero = "sde" if "sde" in results else algorithms_of(results)[0]
        label = algorithm_label(hero)
        written.append(
            plot_paths_xy(
                results[hero],
                out / f"fig09_paths_xy_{hero}.png",
                title=f"{label}: desired and obtained end-effector paths (x–y)",
                dpi=dpi,
            )
        )
        written.append(
            plot_paths_3d(
                results[hero],
                out / f"fig10_paths_3d_{hero}.png",
                title=f"{label}: desired (grey) and obtained paths, platforms on the floor",
                dpi=dpi,
                groups=groups,
            )
        )
        robots = by_robot(groups)[:2]
        for a in [a for a in (hero, "cfpso") if a in results]:
            for g, parts in enumerate(robots):
                name = parts[0].key or f"robot{g + 1}"
                written.append(
                    plot_joints(
                        results[a],
                        out / f"fig{11 + g}_joints_{name}_{a}.png",
                        robot=g,
                        title=f"{algorithm_label(a)}: joint motion of {parts[0].robot}",
                        dpi=dpi,
                        groups=groups,
                    )
                )
    if runs:
        table = out / "part2_runs.md"
        table.write_text("# Comparison study, part 2: repeated SDE runs\n\n" + part2_table(runs) + "\n")
        written.append(table)
        written.append(plot_runs_overlay(runs, out / "fig13_runs_overlay_sde.png", dpi=dpi, groups=groups))
    return written
