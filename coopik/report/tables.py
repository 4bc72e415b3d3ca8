"""The study's tables: the paper's Table 2, its motion and time figures, and part 2's spread.

Each table puts ours beside the paper's published values (:data:`coopik.paper.TABLE2`,
:data:`coopik.paper.MOTION`, :data:`coopik.paper.TIME`) and is returned as markdown.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from coopik import paper
from coopik.report.markdown import DASH, number, scientific, table
from coopik.report.style import Results, Runs, algorithm_label, algorithms_of, ordered, path_label, paths_of

__all__ = ["JUMP_STEP", "rms_table", "motion_time_table", "tolerance_table", "table2", "part2_table"]

# A single joint that moves more than this between consecutive points [m or rad] counts as a
# reconfiguration jump: the path points are 6-13 mm apart, so smooth tracking moves every joint
# by a few hundredths at most (reconstruction §5.5, §8).
JUMP_STEP = 0.3


def _rms(result: Any) -> np.ndarray:
    errors = np.asarray(result.errors, dtype=float)
    if errors.size == 0:
        return np.full(errors.shape[-1] if errors.ndim == 2 else 2, np.nan)
    return np.sqrt(np.mean(errors**2, axis=0))


def _jumps(result: Any) -> int:
    """Points k >= 2 where some joint moved more than :data:`JUMP_STEP` (the step from x0 is left out)."""
    x = np.asarray(result.x, dtype=float)
    if x.shape[0] < 2:
        return 0
    return int((np.abs(np.diff(x, axis=0)).max(axis=1) > JUMP_STEP).sum())


def _pooled(results: Results, algorithm: str, field: str) -> np.ndarray:
    parts = [np.asarray(getattr(r, field), dtype=float).ravel() for r in results[algorithm].values()]
    return np.concatenate(parts) if parts else np.empty(0)


def rms_table(results: Results) -> str:
    """Table 2 side by side: RMS e1/e2 [m] per path, ours beside the paper's.

    Args:
        results: ``results[algorithm][path]`` tracking results.

    Returns:
        A markdown table: rows path × end-effector, a column of ours and one of the paper's
        for each of the paper's algorithms (ours only for the others).
    """
    algorithms, paths = algorithms_of(results), paths_of(results)
    header = ["trajectory", "error"]
    for a in algorithms:
        header += [f"{algorithm_label(a)} ours"] + ([f"{algorithm_label(a)} paper"] if a in paper.ALGORITHMS else [])
    n_ee = max((len(_rms(r)) for per in results.values() for r in per.values()), default=2)
    rows = []
    for path in paths:
        for e in range(n_ee):
            row = [path_label(path) if e == 0 else "", f"e{e + 1}"]
            for a in algorithms:
                result = results[a].get(path)
                ours = _rms(result)[e] if result is not None and e < len(_rms(result)) else None
                row.append(scientific(ours))
                if a in paper.ALGORITHMS:
                    published = paper.TABLE2.get(path, {}).get(a)
                    row.append(scientific(published[e]) if published is not None and e < len(published) else DASH)
            rows.append(row)
    return table(header, rows, ["---", ":-:"] + ["--:"] * (len(header) - 2))


def motion_time_table(results: Results) -> str:
    """Mean motion error and mean time per IK point over all paths, ours beside the paper's.

    Args:
        results: ``results[algorithm][path]`` tracking results.

    Returns:
        A markdown table with, per algorithm, the mean of ``||x(k) - x(k-1)||`` and of the solve
        time, the paper's values, the speed-up ``paper time / our time`` and each algorithm's
        time relative to SDE (ours and the paper's; a ratio that does not depend on hardware).
    """
    sde_ours = np.mean(_pooled(results, "sde", "time")) if "sde" in results else None
    header = [
        "algorithm",
        "motion ours",
        "motion paper",
        "time/point ours [s]",
        "time/point paper [s]",
        "speed-up (paper / ours)",
        "time / SDE ours",
        "time / SDE paper",
    ]
    rows = []
    for a in algorithms_of(results):
        motion = _pooled(results, a, "motion")
        times = _pooled(results, a, "time")
        m_ours = float(motion.mean()) if motion.size else None
        t_ours = float(times.mean()) if times.size else None
        m_paper, t_paper = paper.MOTION.get(a), paper.TIME.get(a)
        speed = t_paper / t_ours if t_paper and t_ours else None
        rel_ours = t_ours / sde_ours if t_ours and sde_ours else None
        rel_paper = t_paper / paper.TIME["sde"] if t_paper else None
        rows.append(
            [
                algorithm_label(a),
                number(m_ours, ".4f"),
                number(m_paper, ".4f"),
                number(t_ours, ".4g"),
                number(t_paper, ".4f"),
                DASH if speed is None else f"{speed:.0f}×",
                number(rel_ours, ".2f" if rel_ours is None or rel_ours >= 0.01 else ".1e"),
                number(rel_paper, ".2f"),
            ]
        )
    return table(header, rows)


def tolerance_table(results: Results) -> str:
    """Points that met the tolerance, mean generations and jumps, per algorithm and path.

    Args:
        results: ``results[algorithm][path]`` tracking results.

    Returns:
        A markdown table with cells ``found/M (mean G, jumps)``, where jumps counts the points
        k >= 2 at which some joint moved more than :data:`JUMP_STEP`.
    """
    algorithms = algorithms_of(results)
    header = ["trajectory"] + [f"{algorithm_label(a)} found (G, jumps)" for a in algorithms]
    rows = []
    for path in paths_of(results):
        row = [path_label(path)]
        for a in algorithms:
            r = results[a].get(path)
            found = np.asarray(r.found, dtype=bool) if r is not None else np.empty(0)
            if not found.size:
                row.append(DASH)
                continue
            gens = np.asarray(r.generations, dtype=float)
            row.append(f"{int(found.sum())}/{found.size} ({gens.mean():.0f}, {_jumps(r)})")
        rows.append(row)
    return table(header, rows)


def table2(results_by_alg_path: Results) -> str:
    """The paper's Table 2 and its mean motion errors and times, ours beside the paper's.

    Args:
        results_by_alg_path: ``results[algorithm][path]`` tracking results (or objects with
            ``errors``, ``motion``, ``time``, ``found`` and ``generations``).

    Returns:
        Markdown: the RMS table (:func:`rms_table`), the motion/time table
        (:func:`motion_time_table`) and the tolerance table (:func:`tolerance_table`), each
        under a heading.
    """
    sections = [
        "### Table 2: RMS position error [m] over the path points",
        rms_table(results_by_alg_path),
        "### Mean motion error ||x(k) − x(k−1)|| and mean time per IK point, over all paths",
        motion_time_table(results_by_alg_path),
        f"### Points within the tolerance (mean generations per point, jumps > {JUMP_STEP:g} of a joint)",
        tolerance_table(results_by_alg_path),
    ]
    return "\n\n".join(sections) + "\n"


def part2_table(runs: Runs) -> str:
    """Part 2 (repeated SDE runs): spread of the RMS error, motion and time over the runs.

    Args:
        runs: ``runs[path] = [result, ...]``.

    Returns:
        A markdown table: per path the number of runs, the mean and the largest RMS of each
        end-effector, the points that missed the tolerance over all runs, the mean motion and
        time per point, the runs with a reconfiguration jump (a joint moving more than
        :data:`JUMP_STEP` between two points, k >= 2) and the largest standard deviation of a
        joint over the runs (how much the runs' joint motions differ; Fig. 13).
    """
    header = [
        "trajectory",
        "runs",
        "RMS e1 mean",
        "RMS e1 max",
        "RMS e2 mean",
        "RMS e2 max",
        "points missed",
        "motion mean",
        "time/point [s]",
        "runs with a jump (jumps)",
        "max joint std over runs",
    ]
    rows = []
    for path in ordered(runs, paper.PATHS):
        rs = list(runs[path])
        if not rs:
            continue
        rms = np.array([_rms(r)[:2] for r in rs])
        missed = sum(int((~np.asarray(r.found, dtype=bool)).sum()) for r in rs)
        total = sum(np.asarray(r.found).size for r in rs)
        motion = np.concatenate([np.asarray(r.motion, dtype=float) for r in rs])
        times = np.concatenate([np.asarray(r.time, dtype=float) for r in rs])
        k = min(np.asarray(r.x).shape[0] for r in rs)
        jumps = [_jumps(r) for r in rs]
        spread = (
            float(np.max(np.std(np.stack([np.asarray(r.x)[:k] for r in rs]), axis=0)))
            if k and len(rs) > 1
            else float("nan")
        )
        two = rms.shape[1] > 1
        rows.append(
            [
                path_label(path),
                str(len(rs)),
                scientific(rms[:, 0].mean()),
                scientific(rms[:, 0].max()),
                scientific(rms[:, 1].mean() if two else None),
                scientific(rms[:, 1].max() if two else None),
                f"{missed}/{total}",
                number(motion.mean(), ".4f"),
                number(times.mean(), ".4g"),
                f"{sum(j > 0 for j in jumps)} ({sum(jumps)})",
                number(spread, ".3f"),
            ]
        )
    return table(header, rows)
