"""A study's report: the paper's tables and figures or a study file's ``summary.md``, and the points that missed.

Each report function gets the study's jobs and the results of the complete ones (by
``id(job)``), writes its files into the study folder and returns a :class:`Report`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from coopik.study.jobs import PART2_ALGORITHM, GridJob, StudyJob
from coopik.study.results import RESULTS_FILE, SUMMARY_FILE, grouped

__all__ = ["Report", "paper_report", "grid_report"]


@dataclass(frozen=True)
class Report:
    """What a report wrote, and what it has to show."""

    files: list[Path]  # written into the study folder (results.csv is written beside them)
    missed: list[str]  # one entry per job with points that missed the tolerance: "<job>: k = 3, 17"
    table: str  # markdown: Table 2 and the part-2 table, or the grid's summary (empty: nothing to show)


def _ks(result) -> str:
    """The first missed points' indices, for a message."""
    return ", ".join(str(int(k)) for k in result.failed[:10])


def paper_report(out: Path, runs: int, jobs: Sequence[StudyJob], loaded: dict[int, Any]) -> Report:
    """The paper's study: :func:`coopik.report.write_report`'s tables and figures, and Table 2 side by side.

    Args:
        out: the study folder.
        runs: SDE runs per path in part 2, for the part-2 table's title.
        jobs: the study's jobs.
        loaded: the results of the complete jobs, by ``id(job)``.

    Returns:
        The files written, the SDE jobs with missed points, and Table 2 (with the part-2 table).
    """
    from coopik.report import part2_table, table2, write_report

    results, part2 = grouped(jobs, loaded)
    written = write_report(out, results, part2)
    text = table2(results) if results else ""
    if part2:
        text += (
            ("\n" if text else "") + f"### Part 2: {runs} {PART2_ALGORITHM.upper()} runs per path from the "
            f"part-2 x0\n\n" + part2_table(part2) + "\n"
        )
    missed = [f"part1 {path}: k = {_ks(r)}" for path, r in results.get("sde", {}).items() if r.failed.size]
    missed += [f"part2 {path} seed {r.seed}: k = {_ks(r)}" for path, rs in part2.items() for r in rs if r.failed.size]
    return Report(written, missed, text)


def grid_report(
    out: Path, name: str, source: Path, settings: list[str], jobs: list[GridJob], loaded: dict[int, Any]
) -> Report:
    """A study file's grid: ``summary.md``, one row per task, algorithm and settings, over the seeds.

    Args:
        out: the study folder.
        name: the study's name (the file's, without suffix).
        source: the study file.
        settings: the swept settings' names, one column each.
        jobs: the study's jobs.
        loaded: the results of the complete jobs, by ``id(job)``.

    Returns:
        ``summary.md``, the jobs with missed points, and the summary table.
    """
    text = _grid_summary(jobs, loaded, settings)
    summary = out / SUMMARY_FILE
    summary.write_text(
        f"# Study {name}\n\nFrom `{source}`: {len(jobs)} jobs, one row per task, "
        f"algorithm and settings, over the seeds; every job is a row of `{RESULTS_FILE}`.\n\n" + text + "\n"
    )
    missed = [f"{j.name}: k = {_ks(loaded[id(j)])}" for j in jobs if id(j) in loaded and loaded[id(j)].failed.size]
    return Report([summary], missed, text)


def _grid_summary(jobs: list[GridJob], results: dict[int, Any], settings: list[str]) -> str:
    """A markdown table: per task, algorithm and settings, aggregated over the seeds."""
    from coopik.report.markdown import number, scientific, table

    groups: dict[tuple, list] = {}
    for job in jobs:
        groups.setdefault((job.task, job.algorithm, job.swept), []).append(results.get(id(job)))
    header = (
        ["task", "algorithm"]
        + settings
        + ["runs", "points found", "RMS error (mean over runs) [m]", "max error [m]", "motion mean", "time/point [s]"]
    )
    rows = []
    for (task, algorithm, swept), rs in groups.items():
        done = [r for r in rs if r is not None]
        values = dict(swept)
        if done:
            found = sum(int(r.found.sum()) for r in done)
            total = sum(r.n_points for r in done)
            rms = " / ".join(
                scientific(float(np.mean([r.rms[k] for r in done]))) for k in range(len(done[0].end_effectors))
            )
            max_error = scientific(max(float(r.errors.max()) for r in done))
            motion = number(float(np.mean(np.concatenate([r.motion for r in done]))))
            per_point = number(float(np.mean(np.concatenate([r.time for r in done]))))
            cells = [f"{len(done)}/{len(rs)}", f"{found}/{total}", rms, max_error, motion, per_point]
        else:
            cells = [f"0/{len(rs)}", "–", "–", "–", "–", "–"]
        rows.append([task, algorithm] + [str(values.get(n, "")) for n in settings] + cells)
    return table(header, rows, ["---", "---"] + ["--:"] * (len(header) - 2))
