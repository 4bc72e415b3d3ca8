"""Tables and plots of tracking runs and of the paper's comparison study.

Everything is drawn on :class:`matplotlib.figure.Figure` objects with the Agg canvas, never
through ``pyplot``: no global backend is switched, no window can open, and a study can write
its figures from any process or thread.

Inputs are :class:`~coopik.tracking.TrackingResult` objects, or anything with the same
attributes (``errors``, ``motion``, ``time``, ``x``, ``positions``, ``targets``, ``found``,
``generations``, ``joint_names``, ``end_effectors``); the study groups them as
``results[algorithm][path]`` (part 1) and ``runs[path] = [result, ...]`` (part 2).

The paper's numbers (reconstruction §7) sit beside ours in every table: :data:`paper.TABLE2`,
:data:`paper.MOTION` and :data:`paper.TIME`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from . import paper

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
    "write_report",
]

ALGORITHM_LABELS: dict[str, str] = {
    "cfpso": "CFPSO", "fpa": "FPA", "sde": "SDE", "kabc": "KABC", "de": "DE", "hybrid": "hybrid", "lm": "LM",
}  # fmt: skip

# A single joint that moves more than this between consecutive points [m or rad] counts as a
# reconfiguration jump: the path points are 6-13 mm apart, so smooth tracking moves every joint
# by a few hundredths at most (reconstruction §5.5, §8).
JUMP_STEP = 0.3

_ALGORITHM_COLORS = {
    "cfpso": "tab:red", "fpa": "tab:orange", "sde": "tab:blue", "kabc": "tab:green", "de": "tab:purple",
    "hybrid": "tab:brown", "lm": "tab:olive",
}  # fmt: skip
_EE_COLORS = ("tab:blue", "tab:red", "tab:green", "tab:purple")
_DASH = "—"
# Log axes cannot show zero; an exact zero (e.g. an error of a point solved to machine
# precision) is drawn at this floor instead of being dropped.
_LOG_FLOOR = 1e-12

Results = Mapping[str, Mapping[str, Any]]  # results[algorithm][path]
Runs = Mapping[str, Sequence[Any]]  # runs[path] = [result, ...]


# ---- naming and ordering -------------------------------------------------------------------


def _label(algorithm: str) -> str:
    return ALGORITHM_LABELS.get(algorithm, algorithm.upper())


def _color(algorithm: str, i: int = 0) -> str:
    return _ALGORITHM_COLORS.get(algorithm, f"C{i % 10}")


def _ordered(names: Iterable[str], reference: Sequence[str]) -> list[str]:
    names = list(dict.fromkeys(names))
    return [n for n in reference if n in names] + [n for n in names if n not in reference]


def _algorithms(results: Results) -> list[str]:
    return _ordered(results, paper.ALGORITHMS)


def _paths(results: Results) -> list[str]:
    return _ordered((p for per_path in results.values() for p in per_path), paper.PATHS)


def _path_label(path: str) -> str:
    return f"{paper.PATHS.index(path) + 1} {path}" if path in paper.PATHS else path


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


def _sci(value: float | None) -> str:
    return _DASH if value is None or not math.isfinite(value) else f"{value:.4e}"


def _num(value: float | None, fmt: str = ".4g") -> str:
    return _DASH if value is None or not math.isfinite(value) else format(value, fmt)


def _md(header: Sequence[str], rows: Sequence[Sequence[str]], align: Sequence[str] | None = None) -> str:
    align = align or ["---"] + ["--:"] * (len(header) - 1)
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(align) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def _joint_groups(joint_names: Sequence[str]) -> list[tuple[str, list[int]]]:
    """Joints grouped per robot by their name prefix (``mm1_``, ``mm2_``), in model order."""
    groups: dict[str, list[int]] = {}
    for j, name in enumerate(joint_names):
        prefix = name.split("_", 1)[0] if "_" in name else ""
        groups.setdefault(prefix, []).append(j)
    # names without a shared prefix scheme would give one group per joint: show them together
    if len(groups) > 4 or "" in groups:
        return [("", list(range(len(joint_names))))]
    return list(groups.items())


def _split_base_arm(joint_names: Sequence[str], indices: Sequence[int]) -> list[tuple[str, list[int]]]:
    base = [j for j in indices if "base" in joint_names[j]]
    arm = [j for j in indices if j not in base]
    parts = [("base [m, rad]", base), ("arm [rad]", arm)]
    return [p for p in parts if p[1]] or [("joints", list(indices))]


def _short(name: str, prefix: str) -> str:
    short = name[len(prefix) + 1 :] if prefix and name.startswith(prefix + "_") else name
    return short.replace("arm_joint_", "q").replace("base_theta", "θ").replace("base_", "")


def _robot_label(prefix: str) -> str:
    return prefix.upper() if prefix else "robot"


# ---- tables --------------------------------------------------------------------------------


def rms_table(results: Results) -> str:
    """Table 2 side by side: RMS e1/e2 [m] per path, ours beside the paper's.

    Args:
        results: ``results[algorithm][path]`` tracking results.

    Returns:
        A markdown table: rows path × end-effector, a column of ours and one of the paper's
        for each of the paper's algorithms (ours only for the others).
    """
    algorithms, paths = _algorithms(results), _paths(results)
    header = ["trajectory", "error"]
    for a in algorithms:
        header += [f"{_label(a)} ours"] + ([f"{_label(a)} paper"] if a in paper.ALGORITHMS else [])
    n_ee = max((len(_rms(r)) for per in results.values() for r in per.values()), default=2)
    rows = []
    for path in paths:
        for e in range(n_ee):
            row = [_path_label(path) if e == 0 else "", f"e{e + 1}"]
            for a in algorithms:
                result = results[a].get(path)
                ours = _rms(result)[e] if result is not None and e < len(_rms(result)) else None
                row.append(_sci(ours))
                if a in paper.ALGORITHMS:
                    published = paper.TABLE2.get(path, {}).get(a)
                    row.append(_sci(published[e]) if published is not None and e < len(published) else _DASH)
            rows.append(row)
    return _md(header, rows, ["---", ":-:"] + ["--:"] * (len(header) - 2))


def _pooled(results: Results, algorithm: str, field: str) -> np.ndarray:
    parts = [np.asarray(getattr(r, field), dtype=float).ravel() for r in results[algorithm].values()]
    return np.concatenate(parts) if parts else np.empty(0)


def motion_time_table(results: Results) -> str:
    """Mean motion error and mean time per IK point over all paths, ours beside the paper's.

    Args:
        results: ``results[algorithm][path]`` tracking results.

    Returns:
        A markdown table with, per algorithm, the mean of ``||x(k) - x(k-1)||`` and of the solve
        time, the paper's values, the speed-up ``paper time / our time`` and each algorithm's
        time relative to SDE (ours and the paper's; a ratio that does not depend on hardware).
    """
    algorithms = _algorithms(results)
    sde_ours = np.mean(_pooled(results, "sde", "time")) if "sde" in results else None
    header = ["algorithm", "motion ours", "motion paper", "time/point ours [s]", "time/point paper [s]",
              "speed-up (paper / ours)", "time / SDE ours", "time / SDE paper"]  # fmt: skip
    rows = []
    for a in algorithms:
        motion = _pooled(results, a, "motion")
        times = _pooled(results, a, "time")
        m_ours = float(motion.mean()) if motion.size else None
        t_ours = float(times.mean()) if times.size else None
        m_paper, t_paper = paper.MOTION.get(a), paper.TIME.get(a)
        speed = t_paper / t_ours if t_paper and t_ours else None
        rel_ours = t_ours / sde_ours if t_ours and sde_ours else None
        rel_paper = t_paper / paper.TIME["sde"] if t_paper else None
        rows.append([
            _label(a), _num(m_ours, ".4f"), _num(m_paper, ".4f"), _num(t_ours, ".4g"), _num(t_paper, ".4f"),
            _DASH if speed is None else f"{speed:.0f}×", _num(rel_ours, ".2f" if rel_ours is None or rel_ours >= 0.01 else ".1e"), _num(rel_paper, ".2f"),
        ])  # fmt: skip
    return _md(header, rows)


def tolerance_table(results: Results) -> str:
    """Points that met the tolerance, mean generations and jumps, per algorithm and path.

    Args:
        results: ``results[algorithm][path]`` tracking results.

    Returns:
        A markdown table with cells ``found/M (mean G, jumps)``, where jumps counts the points
        k >= 2 at which some joint moved more than :data:`JUMP_STEP`.
    """
    algorithms, paths = _algorithms(results), _paths(results)
    header = ["trajectory"] + [f"{_label(a)} found (G, jumps)" for a in algorithms]
    rows = []
    for path in paths:
        row = [_path_label(path)]
        for a in algorithms:
            r = results[a].get(path)
            found = np.asarray(r.found, dtype=bool) if r is not None else np.empty(0)
            if not found.size:
                row.append(_DASH)
                continue
            gens = np.asarray(r.generations, dtype=float)
            row.append(f"{int(found.sum())}/{found.size} ({gens.mean():.0f}, {_jumps(r)})")
        rows.append(row)
    return _md(header, rows)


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
    return "\n\n".join([
        "### Table 2: RMS position error [m] over the path points",
        rms_table(results_by_alg_path),
        "### Mean motion error ||x(k) − x(k−1)|| and mean time per IK point, over all paths",
        motion_time_table(results_by_alg_path),
        f"### Points within the tolerance (mean generations per point, jumps > {JUMP_STEP:g} of a joint)",
        tolerance_table(results_by_alg_path),
    ]) + "\n"  # fmt: skip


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
    header = ["trajectory", "runs", "RMS e1 mean", "RMS e1 max", "RMS e2 mean", "RMS e2 max", "points missed",
              "motion mean", "time/point [s]", "runs with a jump (jumps)", "max joint std over runs"]  # fmt: skip
    rows = []
    for path in _ordered(runs, paper.PATHS):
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
        rows.append([
            _path_label(path), str(len(rs)), _sci(rms[:, 0].mean()), _sci(rms[:, 0].max()),
            _sci(rms[:, 1].mean() if rms.shape[1] > 1 else None), _sci(rms[:, 1].max() if rms.shape[1] > 1 else None),
            f"{missed}/{total}", _num(motion.mean(), ".4f"), _num(times.mean(), ".4g"),
            f"{sum(j > 0 for j in jumps)} ({sum(jumps)})", _num(spread, ".3f"),
        ])  # fmt: skip
    return _md(header, rows)


# ---- figures -------------------------------------------------------------------------------


def _save(fig: Figure, file: str | Path, dpi: float) -> Path:
    file = Path(file)
    file.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(file, dpi=dpi)
    return file


def _grid(n: int, max_cols: int = 2) -> tuple[int, int]:
    cols = min(max(n, 1), max_cols)
    return math.ceil(max(n, 1) / cols), cols


def _positive(values: Any) -> np.ndarray:
    return np.maximum(np.asarray(values, dtype=float).ravel(), _LOG_FLOOR)


def _boxes(ax, data: list[np.ndarray], positions: list[float], colors: list[str], width: float = 0.6) -> None:
    data = [d if d.size else np.array([np.nan]) for d in data]
    box = ax.boxplot(data, positions=positions, widths=width, patch_artist=True, showfliers=True,
                     flierprops={"markersize": 2, "alpha": 0.5}, medianprops={"color": "black"})  # fmt: skip
    for patch, color in zip(box["boxes"], colors):
        patch.set_facecolor(color)
        patch.set_alpha(0.6)


def plot_position_error(results: Results, file: str | Path, *, dpi: float = 100) -> Path:
    """Box plots of the position error of every end-effector per algorithm, one panel per path (Fig. 6).

    Args:
        results: ``results[algorithm][path]``.
        file: the PNG to write.
        dpi: resolution.

    Returns:
        ``file``.
    """
    algorithms, paths = _algorithms(results), _paths(results)
    rows, cols = _grid(len(paths))
    fig = Figure(figsize=(5.5 * cols, 3.6 * rows), layout="constrained")
    n_ee = max((np.asarray(r.errors).shape[1] for per in results.values() for r in per.values()), default=2)
    for i, path in enumerate(paths):
        ax = fig.add_subplot(rows, cols, i + 1)
        data, pos, colors, ticks = [], [], [], []
        for a_i, a in enumerate(algorithms):
            r = results[a].get(path)
            for e in range(n_ee):
                data.append(_positive(np.asarray(r.errors)[:, e]) if r is not None else np.empty(0))
                pos.append(a_i * (n_ee + 1) + e)
                colors.append(_EE_COLORS[e % len(_EE_COLORS)])
            ticks.append(a_i * (n_ee + 1) + (n_ee - 1) / 2)
        _boxes(ax, data, pos, colors, width=0.8)
        ax.set_yscale("log")
        ax.set_xticks(ticks, [_label(a) for a in algorithms])
        ax.set_title(f"path {_path_label(path)}")
        ax.set_ylabel("position error [m]")
        ax.grid(True, axis="y", which="major", alpha=0.3)
        tol = _tolerance(results, path)
        if tol:
            ax.axhline(tol, color="gray", linestyle=":", linewidth=1)
    handles = [_patch(_EE_COLORS[e % len(_EE_COLORS)], f"e{e + 1}") for e in range(n_ee)]
    fig.legend(handles=handles, loc="outside upper right", ncols=n_ee)
    fig.suptitle("Position error per IK point (dotted: tolerance)")
    return _save(fig, file, dpi)


def _patch(color: str, label: str):
    from matplotlib.patches import Patch

    return Patch(facecolor=color, alpha=0.6, label=label)


def _tolerance(results: Results, path: str) -> float | None:
    for per in results.values():
        r = per.get(path)
        tol = getattr(r, "tolerance", None) if r is not None else None
        if tol:
            return float(tol)
    return None


def _per_algorithm_boxes(results: Results, field: str, file: str | Path, ylabel: str, title: str, dpi: float) -> Path:
    algorithms, paths = _algorithms(results), _paths(results)
    rows, cols = _grid(len(paths))
    fig = Figure(figsize=(5.0 * cols, 3.4 * rows), layout="constrained")
    for i, path in enumerate(paths):
        ax = fig.add_subplot(rows, cols, i + 1)
        data = [_positive(getattr(results[a][path], field)) if path in results[a] else np.empty(0) for a in algorithms]
        _boxes(ax, data, list(range(len(algorithms))), [_color(a, j) for j, a in enumerate(algorithms)])
        ax.set_yscale("log")
        ax.set_xticks(range(len(algorithms)), [_label(a) for a in algorithms])
        ax.set_title(f"path {_path_label(path)}")
        ax.set_ylabel(ylabel)
        ax.grid(True, axis="y", which="major", alpha=0.3)
    fig.suptitle(title)
    return _save(fig, file, dpi)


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


def _targets(result: Any) -> np.ndarray:
    targets = np.asarray(result.targets, dtype=float)
    return targets[: np.asarray(result.positions).shape[0]]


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
    paths = _ordered(results_by_path, paper.PATHS)
    rows, cols = _grid(len(paths))
    fig = Figure(figsize=(4.8 * cols, 4.2 * rows), layout="constrained")
    for i, path in enumerate(paths):
        r = results_by_path[path]
        ax = fig.add_subplot(rows, cols, i + 1)
        desired, obtained = _targets(r), np.asarray(r.positions, dtype=float)
        for e, name in enumerate(r.end_effectors):
            color = _EE_COLORS[e % len(_EE_COLORS)]
            ax.plot(desired[:, e, 0], desired[:, e, 1], "-", color="black", linewidth=2.5, alpha=0.25)
            ax.plot(obtained[:, e, 0], obtained[:, e, 1], ".", color=color, markersize=2.5, label=f"{name} obtained")
        ax.plot([], [], "-", color="black", linewidth=2.5, alpha=0.25, label="desired")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title(f"path {_path_label(path)}")
        ax.grid(True, alpha=0.3)
        if i == 0:
            ax.legend(fontsize="small", loc="best")
    fig.suptitle(title or "Desired and obtained end-effector paths (x–y)")
    return _save(fig, file, dpi)


def _base_xy(result: Any) -> list[tuple[str, np.ndarray]]:
    """Per robot, the (K, 2) platform positions if the joints are named ``*_base_x/_base_y``."""
    names = list(result.joint_names)
    x = np.asarray(result.x, dtype=float)
    out = []
    for prefix, _ in _joint_groups(names):
        p = f"{prefix}_" if prefix else ""
        if f"{p}base_x" in names and f"{p}base_y" in names:
            out.append((prefix, x[:, [names.index(f"{p}base_x"), names.index(f"{p}base_y")]]))
    return out


def plot_paths_3d(results_by_path: Mapping[str, Any], file: str | Path, *, title: str = "", dpi: float = 100) -> Path:
    """Desired and obtained end-effector paths in 3-D, with the platforms' paths on the floor (Fig. 10).

    Args:
        results_by_path: ``{path: result}``.
        file: the PNG to write.
        title: figure title.
        dpi: resolution.

    Returns:
        ``file``.
    """
    paths = _ordered(results_by_path, paper.PATHS)
    rows, cols = _grid(len(paths))
    fig = Figure(figsize=(5.0 * cols, 4.4 * rows), layout="constrained")
    for i, path in enumerate(paths):
        r = results_by_path[path]
        ax = fig.add_subplot(rows, cols, i + 1, projection="3d")
        desired, obtained = _targets(r), np.asarray(r.positions, dtype=float)
        for e, name in enumerate(r.end_effectors):
            color = _EE_COLORS[e % len(_EE_COLORS)]
            ax.plot(desired[:, e, 0], desired[:, e, 1], desired[:, e, 2], "-", color="black", linewidth=2.5, alpha=0.25)
            ax.plot(obtained[:, e, 0], obtained[:, e, 1], obtained[:, e, 2], ".", color=color, markersize=2, label=name)
        for e, (prefix, base) in enumerate(_base_xy(r)):
            ax.plot(base[:, 0], base[:, 1], np.zeros(len(base)), "-", color=_EE_COLORS[e % len(_EE_COLORS)],
                    linewidth=0.8, alpha=0.6, label=f"{_robot_label(prefix)} platform")  # fmt: skip
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.set_title(f"path {_path_label(path)}")
        if i == 0:
            ax.legend(fontsize="x-small", loc="upper left")
    fig.suptitle(title or "Desired (grey) and obtained end-effector paths, platform paths on the floor")
    return _save(fig, file, dpi)


def _joint_axes(fig: Figure, result: Any, prefix_indices: list[int], row0: int, rows: int, cols: int, col: int,
                joint_names: Sequence[str], prefix: str, alpha: float = 1.0, linewidth: float = 1.2,
                axes: list | None = None, label: bool = True) -> list:  # fmt: skip
    x = np.asarray(result.x, dtype=float)
    k = np.arange(1, x.shape[0] + 1)
    parts = _split_base_arm(joint_names, prefix_indices)
    out = []
    for p_i, (part, idx) in enumerate(parts):
        ax = axes[p_i] if axes is not None else fig.add_subplot(rows, cols, (row0 + p_i) * cols + col + 1)
        for c, j in enumerate(idx):
            ax.plot(k, x[:, j], color=f"C{c}", alpha=alpha, linewidth=linewidth,
                    label=_short(joint_names[j], prefix) if label else None)  # fmt: skip
        out.append(ax)
    return out


def plot_joints(results_by_path: Mapping[str, Any], file: str | Path, *, robot: int = 0, title: str = "",
                dpi: float = 100) -> Path:  # fmt: skip
    """Joint motion of one robot vs the path point k, one column per path (Figs. 11-12).

    Args:
        results_by_path: ``{path: result}``.
        file: the PNG to write.
        robot: which robot (0 = the master, ``mm1_``), by the joint-name prefix groups.
        title: figure title.
        dpi: resolution.

    Returns:
        ``file``.
    """
    paths = _ordered(results_by_path, paper.PATHS)
    first = results_by_path[paths[0]]
    names = list(first.joint_names)
    groups = _joint_groups(names)
    prefix, indices = groups[min(robot, len(groups) - 1)]
    parts = _split_base_arm(names, indices)
    rows, cols = len(parts), len(paths)
    fig = Figure(figsize=(3.6 * cols + 1.0, 2.6 * rows + 0.6), layout="constrained")
    for c, path in enumerate(paths):
        axes = _joint_axes(fig, results_by_path[path], indices, 0, rows, cols, c, names, prefix)
        axes[0].set_title(f"path {_path_label(path)}")
        axes[-1].set_xlabel("k")
        for ax, (part, _) in zip(axes, parts):
            ax.grid(True, alpha=0.3)
            if c == 0:
                ax.set_ylabel(part)
            if c == cols - 1:
                ax.legend(fontsize="x-small", loc="center left", bbox_to_anchor=(1.0, 0.5))
    fig.suptitle(title or f"Joint motion of {_robot_label(prefix)}")
    return _save(fig, file, dpi)


def plot_runs_overlay(runs: Runs, file: str | Path, *, title: str = "", dpi: float = 100) -> Path:
    """Joint motion of every repeated run, thin and overlaid: one row per path (Fig. 13).

    Args:
        runs: ``runs[path] = [result, ...]``.
        file: the PNG to write.
        title: figure title.
        dpi: resolution.

    Returns:
        ``file``.
    """
    paths = [p for p in _ordered(runs, paper.PATHS) if runs[p]]
    names = list(runs[paths[0]][0].joint_names)
    columns = [
        (prefix, part, idx) for prefix, indices in _joint_groups(names) for part, idx in _split_base_arm(names, indices)
    ]
    rows, cols = len(paths), len(columns)
    fig = Figure(figsize=(3.3 * cols + 0.8, 2.4 * rows + 0.6), layout="constrained")
    for r_i, path in enumerate(paths):
        for c_i, (prefix, part, idx) in enumerate(columns):
            ax = fig.add_subplot(rows, cols, r_i * cols + c_i + 1)
            for n, result in enumerate(runs[path]):
                x = np.asarray(result.x, dtype=float)
                k = np.arange(1, x.shape[0] + 1)
                for c, j in enumerate(idx):
                    ax.plot(k, x[:, j], color=f"C{c}", alpha=0.35, linewidth=0.6,
                            label=_short(names[j], prefix) if n == 0 else None)  # fmt: skip
            ax.grid(True, alpha=0.3)
            if r_i == 0:
                ax.set_title(f"{_robot_label(prefix)} {part}", fontsize="medium")
                ax.legend(fontsize="xx-small", loc="best", ncols=2)
            if c_i == 0:
                ax.set_ylabel(f"path {_path_label(path)}")
            if r_i == rows - 1:
                ax.set_xlabel("k")
    n_runs = max(len(runs[p]) for p in paths)
    fig.suptitle(title or f"Joint motion of {n_runs} runs per path (each run a thin line)")
    return _save(fig, file, dpi)


def plot_tracking(result: Any, folder: str | Path, *, dpi: float = 100) -> list[Path]:
    """The plots of one tracking run, written into its results folder.

    Writes ``tracking_paths.png`` (desired vs obtained in x-y, and z vs k),
    ``tracking_errors.png`` (position error per end-effector with the tolerance, motion and
    solve time, each vs k) and ``tracking_joints.png`` (every joint vs k, per robot). Works for
    a partial run (the points solved so far).

    Args:
        result: a :class:`~coopik.tracking.TrackingResult`.
        folder: the folder to write into (created if needed).
        dpi: resolution.

    Returns:
        The files written.
    """
    folder = Path(folder)
    desired, obtained = _targets(result), np.asarray(result.positions, dtype=float)
    errors = np.asarray(result.errors, dtype=float)
    k = np.arange(1, errors.shape[0] + 1)
    algorithm = _label(str(getattr(result, "algorithm", "")))
    written = []

    # fixed margins instead of constrained layout: it halves the time, and the CLI's `track`
    # draws these after every run
    fig = Figure(figsize=(11, 4.2))
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.12, top=0.86, wspace=0.22)
    ax_xy, ax_z = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    full = np.asarray(result.targets, dtype=float)
    for e, name in enumerate(result.end_effectors):
        color = _EE_COLORS[e % len(_EE_COLORS)]
        ax_xy.plot(full[:, e, 0], full[:, e, 1], "-", color="black", linewidth=2.5, alpha=0.25)
        ax_xy.plot(obtained[:, e, 0], obtained[:, e, 1], ".", color=color, markersize=3, label=f"{name} obtained")
        ax_z.plot(np.arange(1, len(full) + 1), full[:, e, 2], "-", color="black", linewidth=2.5, alpha=0.25)
        ax_z.plot(k, obtained[:, e, 2], ".", color=color, markersize=3, label=name)
    ax_xy.plot([], [], "-", color="black", linewidth=2.5, alpha=0.25, label="desired")
    ax_xy.set_aspect("equal", adjustable="datalim")
    ax_xy.set(xlabel="x [m]", ylabel="y [m]", title="end-effector paths (x–y)")
    ax_z.set(xlabel="k", ylabel="z [m]", title="height")
    ax_xy.legend(fontsize="small")
    for ax in (ax_xy, ax_z):
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"{algorithm}: desired and obtained paths")
    written.append(_save(fig, folder / "tracking_paths.png", dpi))

    fig = Figure(figsize=(9, 7))
    fig.subplots_adjust(left=0.1, right=0.97, bottom=0.08, top=0.92, hspace=0.25)
    axes = [fig.add_subplot(3, 1, i + 1) for i in range(3)]
    for e, name in enumerate(result.end_effectors):
        axes[0].semilogy(k, _positive(errors[:, e]), ".-", color=_EE_COLORS[e % len(_EE_COLORS)], markersize=3,
                         linewidth=0.6, label=f"e{e + 1} ({name})")  # fmt: skip
    tol = getattr(result, "tolerance", None)
    if tol:
        axes[0].axhline(float(tol), color="gray", linestyle=":", label="tolerance")
    _mark_phases(axes[0], k, errors.max(axis=1), getattr(result, "phase", None))
    axes[0].set_ylabel("position error [m]")
    axes[0].legend(fontsize="small", loc="best")
    axes[1].semilogy(k, _positive(result.motion), ".-", color="tab:gray", markersize=3, linewidth=0.6)
    axes[1].set_ylabel("||x(k) − x(k−1)||")
    axes[2].plot(k, np.asarray(result.time, dtype=float) * 1e3, ".-", color="tab:green", markersize=3, linewidth=0.6)
    axes[2].set_ylabel("solve time [ms]")
    axes[2].set_xlabel("k")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"{algorithm}: error, motion and time per point")
    written.append(_save(fig, folder / "tracking_errors.png", dpi))

    names = list(result.joint_names)
    groups = _joint_groups(names)
    parts_per_group = [_split_base_arm(names, idx) for _, idx in groups]
    rows = max(len(p) for p in parts_per_group)
    fig = Figure(figsize=(5.6 * len(groups), 2.8 * rows + 0.5))
    fig.subplots_adjust(left=0.09 / len(groups), right=0.98, bottom=0.1, top=0.88, wspace=0.18, hspace=0.2)
    for g, (prefix, idx) in enumerate(groups):
        axes = _joint_axes(fig, result, idx, 0, rows, len(groups), g, names, prefix)
        axes[0].set_title(_robot_label(prefix))
        axes[-1].set_xlabel("k")
        for ax, (part, _) in zip(axes, parts_per_group[g]):
            ax.set_ylabel(part)
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize="x-small", loc="upper right", ncols=5)
    fig.suptitle(f"{algorithm}: joint motion")
    written.append(_save(fig, folder / "tracking_joints.png", dpi))
    return written


# Markers of the points a solver's later phases solved (the local solver's own are unmarked).
_PHASE_MARKERS = {"restart": ("o", "tab:orange", "restart"), "global": ("D", "tab:red", "global search")}


def _mark_phases(ax, k: np.ndarray, worst: np.ndarray, phase: Any) -> None:
    """Ring the points solved by a restart or a global search, when the run has local phases at all."""
    if phase is None:
        return
    phase = np.asarray(phase)
    if not (phase == "local").any() and not (phase == "restart").any():
        return  # a population algorithm's run: every point is a global search, nothing to point out
    for name, (marker, color, label) in _PHASE_MARKERS.items():
        at = phase[: k.size] == name
        if at.any():
            ax.scatter(k[at], _positive(worst[at]), s=40, marker=marker, facecolors="none", edgecolors=color,
                       linewidths=1.2, label=f"{label} ({int(at.sum())})", zorder=3)  # fmt: skip


# ---- the whole study -----------------------------------------------------------------------


def write_report(out: str | Path, results: Results, runs: Runs | None = None, *, dpi: float = 100) -> list[Path]:
    """Write every table and figure of the comparison study into ``out``.

    Files (those whose data are missing are skipped): ``table2.md``, ``part2_runs.md``,
    ``fig06_position_error.png``, ``fig07_motion_error.png``, ``fig08_time_per_point.png``,
    ``fig09_paths_xy_sde.png``, ``fig10_paths_3d_sde.png``, ``fig11_joints_mm1_<alg>.png`` and
    ``fig12_joints_mm2_<alg>.png`` for SDE and CFPSO, ``fig13_runs_overlay_sde.png``.

    Args:
        out: the study folder.
        results: part 1, ``results[algorithm][path]``.
        runs: part 2, ``runs[path] = [result, ...]`` (None or empty: no part 2).
        dpi: resolution of the PNGs.

    Returns:
        The files written.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results = {a: per for a, per in results.items() if per}
    runs = {p: rs for p, rs in (runs or {}).items() if rs}
    written: list[Path] = []
    if results:
        table = out / "table2.md"
        table.write_text("# Comparison study, part 1: ours beside the paper's\n\n" + table2(results))
        written.append(table)
        written.append(plot_position_error(results, out / "fig06_position_error.png", dpi=dpi))
        written.append(plot_motion_error(results, out / "fig07_motion_error.png", dpi=dpi))
        written.append(plot_time(results, out / "fig08_time_per_point.png", dpi=dpi))
        hero = "sde" if "sde" in results else _algorithms(results)[0]
        written.append(plot_paths_xy(results[hero], out / f"fig09_paths_xy_{hero}.png",
                                     title=f"{_label(hero)}: desired and obtained end-effector paths (x–y)", dpi=dpi))  # fmt: skip
        written.append(plot_paths_3d(results[hero], out / f"fig10_paths_3d_{hero}.png",
                                     title=f"{_label(hero)}: desired (grey) and obtained paths, platforms on the floor", dpi=dpi))  # fmt: skip
        for a in [a for a in (hero, "cfpso") if a in results]:
            first = next(iter(results[a].values()))
            groups = _joint_groups(list(first.joint_names))
            for g, (prefix, _) in enumerate(groups[:2]):
                name = prefix or f"robot{g + 1}"
                written.append(plot_joints(results[a], out / f"fig{11 + g}_joints_{name}_{a}.png", robot=g,
                                           title=f"{_label(a)}: joint motion of {_robot_label(prefix)}", dpi=dpi))  # fmt: skip
    if runs:
        table = out / "part2_runs.md"
        table.write_text("# Comparison study, part 2: repeated SDE runs\n\n" + part2_table(runs) + "\n")
        written.append(table)
        written.append(plot_runs_overlay(runs, out / "fig13_runs_overlay_sde.png", dpi=dpi))
    return written
