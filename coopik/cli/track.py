"""The steps of ``coopik track``: check the task, build the run, run it, report it.

:func:`check` turns the task file and the command's flags into a :class:`TrackJob` (every
problem a :class:`~coopik.exceptions.TaskError` naming the file, before anything is written);
:func:`build` opens the live viewer if asked; :func:`run` tracks the path
(:func:`coopik.run.tracking.track_path` returns the data); :func:`report` prints it, writes the
plots and the animation and says whether every point was found (the exit status follows);
:func:`time_run` times the motion of a task with ``task.timing`` (``motion.csv``).
"""

from __future__ import annotations

import re
import sys
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from coopik.exceptions import InputError, SettingsError, TaskError
from coopik.goals.positions import stacked_targets

__all__ = ["TrackJob", "Live", "check", "build", "run", "report", "time_run", "summary_table"]


@dataclass
class TrackJob:
    """A task file, checked and resolved for one ``coopik track``."""

    task: Any  # the coopik.task.Task with the command's overrides
    robot: Any  # its CooperativeRobot
    path: np.ndarray  # (M, 3) master targets [m]
    relative: np.ndarray  # (n_ee - 1, 3) [m]
    x0: np.ndarray  # (D,) the initial configuration [m or rad]
    settings: Any  # the solver's settings
    objective: Any  # the ProblemSettings
    out: Path  # the results folder, absolute
    goals: dict = field(default_factory=dict)  # track_path's orientation= and collision= (None: none asked)
    poses: Any = None  # the held object's coopik.poses.ObjectPoses (task.object), else None
    grasps: np.ndarray | None = None  # (n_ee, 3) the grasps in the object frame [m] (task.object)
    timing: dict | None = None  # coopik.retime's options from task.timing (None: an untimed task)

    @property
    def algorithm(self) -> str:
        """The solver's name."""
        return self.task.solver.algorithm

    @property
    def targets(self) -> np.ndarray:
        """(M, n_ee, 3) every end-effector's targets [m]."""
        return stacked_targets(self.path, self.relative)


@dataclass
class Live:
    """The live meshcat view of a run (``--view``), or none."""

    viewer: Any = None  # a coopik.viz.Viewer
    on_point: Any = None  # track_path's on_point callback feeding it


def _settings_for(task, written_for: str):
    """The task's solver settings for ``task.solver.algorithm``; they were written for ``written_for``."""
    from coopik.solvers import get_solver, make_solver_settings

    algorithm = task.solver.algorithm
    values = dict(task.solver.settings)
    if algorithm != written_for:
        # the task's settings were written for another algorithm: keep the ones this one has
        known = {f for f in get_solver(algorithm).settings_class.__dataclass_fields__}
        dropped = sorted(k for k in values if k not in known)
        if dropped:
            print(f"note: settings {', '.join(dropped)} do not apply to '{algorithm}' and are ignored", file=sys.stderr)
        values = {k: v for k, v in values.items() if k in known}
    return make_solver_settings(algorithm, **values)


def _in_task(task, field: str, call):
    """``call()``, a :class:`SettingsError` from it becoming a :class:`TaskError` at ``field``."""
    try:
        return call()
    except SettingsError as err:
        raise TaskError(f"{task.source}: {field}: {err}", file=task.source) from None


def check(args) -> TrackJob:
    """The task file of ``args`` with its overrides, its robot, path and solver, all checked.

    Raises:
        InputError: both ``--resume`` and ``--overwrite``.
        TaskError: the task file, or the solver, settings or objective it names, is at fault.
    """
    from coopik.problem.paper_objective import ProblemSettings
    from coopik.solvers import get_solver
    from coopik.task import load_task

    if args.resume and args.overwrite:  # before the task is loaded: nothing to solve can make them agree
        raise InputError(
            "--resume and --overwrite contradict each other: --resume continues the run saved in the "
            "results folder, --overwrite replaces it; give one of them"
        )
    written = load_task(args.task)
    task = written.with_overrides(algorithm=args.algorithm, seed=args.seed, points=args.points, out=args.out)
    robot = task.build_robot()
    path = task.path_points()
    relative = task.relative_array(robot)
    x0 = task.initial_x(robot)
    _in_task(task, "solver.algorithm", lambda: get_solver(task.solver.algorithm))
    settings = _in_task(task, "solver.settings", lambda: _settings_for(task, written.solver.algorithm))
    objective = _in_task(task, "solver.objective", lambda: ProblemSettings.from_dict(task.solver.objective))
    with warnings.catch_warnings(record=True) as caught:  # e.g. no collision geometry: one line, not a Python warning
        warnings.simplefilter("always", UserWarning)
        goals = task.goal_options(robot)
    for warning in caught:
        print(f"coopik track: note: {task.source}: {warning.message}", file=sys.stderr)
    poses = task.object_poses()
    grasps = None if poses is None else np.array(task.task.object.grasps, dtype=np.float64)
    out = task.output_dir().resolve()
    timing = task.timing_options(robot)
    return TrackJob(task, robot, path, relative, x0, settings, objective, out, goals, poses, grasps, timing)


def _has_meshes(robot) -> bool:
    return robot.source is not None and re.search(r"<mesh\b", robot.source.xml) is not None


def build(args, job: TrackJob) -> Live:
    """Say what is about to run and open the live viewer if ``--view`` asks for one.

    A model with mesh files has its mesh reader imported here, with Ctrl+C deferred (it
    swallows an interrupt that comes during its import); a model of primitives never loads it.
    """
    print(
        f"coopik track: {job.task.source} -> {job.out} ({job.path.shape[0]} points, {job.algorithm}, "
        f"seed {job.task.solver.seed})"
    )
    if (args.view or not args.no_html) and _has_meshes(job.robot):
        from coopik._core.interrupts import import_deferring_interrupts

        import_deferring_interrupts(["trimesh"])
    if not args.view:
        return Live()
    from coopik.viz import Viewer

    viewer = Viewer(job.robot)
    print(f"meshcat: {viewer.url}")
    targets = job.targets
    viewer.show_paths(targets)
    viewer.show(job.x0)
    return Live(viewer, lambda k, sol: viewer.add_point(sol.x, targets[k]))


def run(args, job: TrackJob, live: Live):
    """Track the job's path into its folder: the :class:`~coopik.run.result.TrackingResult`.

    Raises:
        TaskError: what :func:`~coopik.run.tracking.track_path` rejects up front (it comes from the
            task file).
        ResultsError: the results folder cannot be used (see ``track_path``).
    """
    from coopik.exceptions import ResultsWarning
    from coopik.run.tracking import track_object, track_path

    options = dict(
        progress=not args.no_progress,
        objective=job.objective,
        warm_start=args.warm_start,
        out=job.out,
        resume=args.resume,
        overwrite=args.overwrite,
        on_point=live.on_point,
        **job.goals,
    )
    solver = (job.algorithm, job.settings, job.task.solver.seed)
    note = _collision(job)[1]
    if note:
        print(f"note: {note}")  # stdout: stderr is for problems
    from coopik._core import numba_cache

    # what compiles only when the run needs it (hybrid's global search, at the first miss) says so
    # above the bar, which would otherwise stand still
    quiet = numba_cache.on_compile(lambda what: _say(f"compiling {what} once (cached afterwards)..."))
    try:
        compiling = _compile_first(job)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ResultsWarning)  # the report says it, on one line
            if job.poses is not None:  # a held object: its rotations turn the targets given in its frame
                result = track_object(job.robot, job.poses, job.grasps, job.x0, *solver, **options)
            else:
                result = track_path(job.robot, job.path, job.relative, job.x0, *solver, **options)
    except InputError as err:
        raise TaskError(f"{job.task.source}: task: {err}", file=job.task.source) from None
    finally:
        quiet()
    _compiled(job, compiling)
    return result


# [s] a first compile when this machine has none on record: the CPU time of lm's tracking loop and of
# sde's driver on the project's 2-core machine (36 s and 10 s), and of the clearance rows the local
# loop adds with collision avoidance (116 s for precise_circle cold, less the rest); a busy machine
# takes longer. A local solver's run compiles its loop first, the rescue of a miss at the first miss.
_FIRST_COMPILE = {"local": 36.0, "global": 10.0, "collision": 60.0, "rows": 30.0}
# "rows": a new set of goal rows once the drivers are cached (carry_bar_circle's orientation rows
# after precise_circle's collision rows: 32 s)


def _say(line: str) -> None:
    """Print ``line`` on stdout above a progress bar, if one is showing."""
    from tqdm.auto import tqdm

    tqdm.write(line)


def _collision(job: TrackJob) -> tuple[Any, str]:
    """What the task's ``collision`` asks of the run, and the note when a default applied (:func:`coopik.goals.collision_asked`)."""
    from coopik.goals import collision_asked

    goals = job.goals
    bodies = bool(goals.get("obstacles")) or goals.get("object_shape") is not None
    return collision_asked(job.robot, goals.get("collision"), job.algorithm, bodies)


def _rows(job: TrackJob) -> list[str]:
    """The goal rows the run's kernels specialise for: ``orientation``, ``collision`` (on by default)."""
    rows = ["orientation"] if job.goals.get("orientation") is not None else []
    return rows + (["collision"] if _collision(job)[0] not in (None, False) else [])


def _compile_key(job: TrackJob) -> str:
    """What a run compiles: its algorithm and the goal rows its kernels specialise for."""
    return "+".join([job.algorithm, *sorted(_rows(job))])


def _entry_points(job: TrackJob) -> tuple[list, float]:
    """(the compiled drivers the solver's warm-up compiles, the seconds that takes when none is on record)."""
    from coopik.optimizers.registry import get
    from coopik.solvers import LocalSolver, get_solver, lm_loops

    if not isinstance(get_solver(job.algorithm), LocalSolver):
        return [get(job.algorithm).drive], _FIRST_COMPILE["global"]
    # tracking compiles its loop first; what a miss runs (hybrid's search) compiles at the first miss
    local = _FIRST_COMPILE["local"] + (_FIRST_COMPILE["collision"] if "collision" in _rows(job) else 0.0)
    return [lm_loops.local_track], local


def _compile_first(job: TrackJob) -> tuple[float, bool] | None:
    """Say so when the kernels of the run are not in numba's cache yet, and compile them before the bar.

    Returns:
        None when everything was cached, else (when the compile began, by ``time.perf_counter``;
        whether the drivers themselves were missing, so that the time is a compile's).
    """
    from coopik._core import numba_cache

    entries, default = _entry_points(job)
    key = _compile_key(job)
    missing = not numba_cache.indexed(entries)
    if not missing and ((_population(job) and not _rows(job)) or numba_cache.recorded(key)):
        return None  # a population driver without goals is its index; goals specialise it again
    # the drivers cached, a local solver's new goal rows alone compile (recorded apart)
    record = key if missing else f"{key}:rows"
    seconds = numba_cache.compile_record(record) or (default if missing else _FIRST_COMPILE["rows"])
    print(f"compiling the solver's kernels once (about {seconds:.0f} s; cached afterwards)...", flush=True)
    # track_path's warm-up compiles them next, with the goals' rows (the loop without them would be
    # a compile of its own), before the progress bar
    return time.perf_counter(), missing


def _population(job: TrackJob) -> bool:
    from coopik.solvers import LocalSolver, get_solver

    return not isinstance(get_solver(job.algorithm), LocalSolver)


def _compiled(job: TrackJob, compiling: tuple[float, bool] | None) -> None:
    """Record a finished compile, with its time (the run's: compile and milliseconds of solving) when timed."""
    if compiling is not None:
        from coopik._core import numba_cache

        begin, missing = compiling
        key = _compile_key(job)
        seconds = time.perf_counter() - begin
        numba_cache.remember_compile(key, seconds if missing else None)
        if not missing:  # the rows' own time, for the next new set of rows' estimate
            numba_cache.remember_compile(f"{key}:rows", seconds)


def time_run(args, job: TrackJob, result) -> None:
    """Time a tracked run of a task with ``task.timing``: ``motion.csv``, the points' times, ``timing.png``.

    An untimed task's folder keeps tracking's files exactly; an earlier timed run's
    ``motion.csv`` and ``timing.png`` in it are removed (they would describe another motion).

    Raises:
        TaskError: the motion cannot be timed (e.g. a path of zero length), at ``task.timing``.
    """
    from coopik.motion.run_files import clear_timing, save_timing

    if job.timing is None:
        _say_removed(clear_timing(job.out), "timed run")
        return
    from coopik.motion.timing import retime

    try:
        motion = retime(result, **job.timing)
    except InputError as err:
        raise TaskError(f"{job.task.source}: task.timing: {err}", file=job.task.source) from None
    written = [p.name for p in save_timing(job.out, motion)[:1]]
    from coopik.motion.run_files import TIMING_PLOT
    from coopik.run.result_files import remove_files

    if not args.no_plots:
        from coopik.report.timing_plot import plot_timing

        written.append(plot_timing(motion, job.out / TIMING_PLOT).name)
    else:
        _say_removed(remove_files(job.out, (TIMING_PLOT,)))
    cap = "" if motion.object_speed is None else f", object speed at most {motion.object_speed:g} m/s"
    counts = motion.summary()["limiting_counts"]
    top = max(counts, key=counts.get)
    print(
        f"timing: {motion.duration:.3f} s{cap}; limited most by {top} ({counts[top]} of "
        f"{len(motion.limiting)} segments); {', '.join(written)}"
    )


def _listed(points: list[int]) -> str:
    return ", ".join(str(k) for k in points[:20]) + (" ..." if len(points) > 20 else "")


def _goal_rows(result) -> list[str]:
    """The orientation errors and clearance of a run that asked for them (none for positions only)."""
    rows = []
    if result.orientation_rms is not None and result.completed:
        worst = np.where(np.isnan(result.orientation_errors), -np.inf, result.orientation_errors).max(axis=0)
        rows.append(f"{'orientation':<20} {'RMS error [rad]':>15} {'max error [rad]':>15}")
        for name, rms, top in zip(result.end_effectors, result.orientation_rms, worst):
            rows.append(
                f"{name:<20} {'free':>15} {'':>15}" if np.isnan(rms) else f"{name:<20} {rms:>15.3e} {top:>15.3e}"
            )
    if result.clearance is not None and result.completed and np.isposinf(result.clearance).all():
        # no pair was checked: "least inf m" would read as far from every collision
        rows.append("clearance: no collision geometry (or every pair disabled): nothing checked")
    elif result.clearance is not None and result.completed:
        rows.append(
            f"clearance: least {np.nanmin(result.clearance):.4f} m (asked {result.asked_clearance:g} m); "
            f"{result.too_close.size} point(s) closer"
        )
    return rows


def _missed_goals(result, k: int) -> bool:
    """Whether point ``k`` is off an orientation target or closer than the clearance."""
    errors = None if result.orientation_errors is None else result.orientation_errors[k]
    off = errors is not None and bool(np.any(errors[~np.isnan(errors)] >= result.angle_tolerance))
    return off or bool(np.isin(k, result.too_close))


def _steps(result) -> str:
    """The largest joint step between consecutive solved points, and apart from it the move from x0 to the first."""
    # max_step[0] is the move from x0, which may be a long way from the path: not a step along it
    if not result.completed:
        return "no point solved"
    between = np.abs(np.diff(result.x[: result.completed], axis=0))
    largest = f"largest joint step between points {between.max():.4f}" if between.size else "one point: no step"
    return largest + f" (from x0 to point 0: {result.max_step[0]:.4f})"


def summary_table(result) -> str:
    """The errors, tolerance, phases, motion and times of a tracked path, as printed by ``coopik track``."""
    rows = [f"{'end-effector':<20} {'RMS error [m]':>14} {'max error [m]':>14}"]
    for name, rms, worst in zip(result.end_effectors, result.rms, result.errors.max(axis=0)):
        rows.append(f"{name:<20} {rms:>14.3e} {worst:>14.3e}")
    k = result.completed
    rows += _goal_rows(result)
    asked = [f"tolerance {result.tolerance:g} m"]
    if result.orientation_errors is not None:
        asked.append(f"angle tolerance {result.angle_tolerance:g} rad")
    if result.clearance is not None:
        asked.append(f"clearance {result.asked_clearance:g} m")
    # "found" holds every goal asked for, not only the positions' tolerance
    rows.append(f"points found: {int(result.found.sum())}/{k} ({', '.join(asked)})")
    phases = ", ".join(f"{p} {n}" for p, n in result.summary()["phases"].items() if n)
    rows.append(f"answers by phase: {phases}")
    rows.append(
        f"motion ||x(k) - x(k-1)||: mean {result.motion.mean():.4f}, max {result.motion.max():.4f}; " + _steps(result)
    )
    # the plots' label of the same figure, from outside coopik.report: the summary needs no matplotlib
    from coopik._core.point_times import time_note

    note = time_note(str(result.algorithm))
    rows.append(
        f"time per point{f' ({note})' if note else ''}: "
        f"median {np.median(result.time) * 1e3:.2f} ms, mean {result.time.mean() * 1e3:.2f} ms; "
        f"total {result.time.sum():.2f} s; mean generations {result.generations.mean():.0f}, "
        f"evaluations {result.evaluations.mean():.1f}"
    )
    return "\n".join(rows)


def _say_removed(paths: list[Path], run: str = "run") -> None:
    """One note per file an earlier ``run`` left that was removed (it described that run)."""
    for path in paths:
        print(f"note: removed {path.name}, left by an earlier {run}", file=sys.stderr)


def report(args, job: TrackJob, result, live: Live) -> bool:
    """Print the run, write its plots and animation, play it live.

    Returns:
        Whether every point met the tolerance within the bounds (those that did not are listed).
    """
    if result.dropped:
        print(f"note: resumed {job.out}: {result.dropped_note}; they were solved again", file=sys.stderr)
    print(summary_table(result))
    from coopik.run.result_files import ANIMATION, PLOT_FILES, remove_files

    if not args.no_plots:
        from coopik.report import plot_tracking

        written = plot_tracking(result, job.out)
        print("plots: " + ", ".join(p.name for p in written))
    else:
        _say_removed(remove_files(job.out, PLOT_FILES))
    if not args.no_html:
        from coopik.viz import export_html

        page = export_html(result, job.out / ANIMATION, progress=not getattr(args, "no_progress", False))
        print(f"animation: {page}")
    else:
        _say_removed(remove_files(job.out, (ANIMATION,)))
    if live.viewer is not None:
        live.viewer.animate(result.x, result.targets, result.positions)
        print(f"meshcat: {live.viewer.url} plays the whole motion; press Enter to quit")
        try:
            input()
        except EOFError:
            pass
    missed = result.failed
    if not missed.size:
        return True
    jumps = {j["point"]: j for j in result.jumps}
    above = [int(k) for k in missed if result.errors[k].max() >= result.tolerance]
    goals = [int(k) for k in missed if int(k) not in above and _missed_goals(result, k)]
    jumped = [int(k) for k in missed if int(k) not in above and int(k) not in goals and int(k) in jumps]
    outside = [int(k) for k in missed if int(k) not in above and int(k) not in goals and int(k) not in jumps]
    if above:
        print(f"{len(above)} point(s) missed the tolerance {result.tolerance:g} m: {_listed(above)}")
    if goals:
        print(
            f"{len(goals)} point(s) met the tolerance but missed an orientation target "
            f"({result.angle_tolerance:g} rad) or the clearance: {_listed(goals)}"
        )
    if jumped:
        steps = ", ".join(
            f"{k}: {jumps[k]['joint']} {jumps[k]['step']:.3f} (allowed {jumps[k]['allowed']:g})" for k in jumped[:10]
        )
        more = f", and {len(jumped) - 10} more" if len(jumped) > 10 else ""
        print(
            f"{len(jumped)} point(s) met their goals but are reached only by a jump (no continuous motion was "
            f"found there; task.max_step sets the allowed steps): {steps}{more}"
        )
    if outside:
        print(
            f"{len(outside)} point(s) met the tolerance but lie outside the joint bounds (strict_bounds): "
            f"{_listed(outside)}"
        )
    return False
