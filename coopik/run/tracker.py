"""The path tracker behind :meth:`coopik.run.problem.Problem.track`: chunks, checkpoints and the plan.

For every point k of the master's path, the IK is solved with x_prev = x(k-1) (x0 at the
first point), so the trajectory moves least. The solver gets the points in chunks: one at a
time for the population algorithms, growing runs of points for the compiled local solvers
(``lm``, ``hybrid``), which loop over them without Python. Each chunk is judged
(:meth:`~coopik.run.problem.Problem.judge`) and, with an output folder, appended to
``trajectory.csv`` and ``metrics.csv`` at once; ``summary.json`` is rewritten at most every
:data:`~coopik.run.checkpoint.CHECKPOINT_INTERVAL` seconds (and at the end, or when
interrupted), so an interrupted run keeps what it solved and ``resume=True`` continues it with
the same numbers an uninterrupted run gives (each point has its own seed, drawn from the run's).

Point-by-point tracking commits early to a branch (a base heading, an elbow) that may run into
a limit later and jump. With the ``multistart`` planner, the first jump makes the tracker solve
the first point again from other starts (:mod:`coopik.run.planning`) and keep the start whose
motion runs longest without a jump; the points solved so far are replaced (and rewritten in the
folder). A jump that no start avoids is reported, with its point, joint and step.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from coopik._core.seeds import as_seed
from coopik.exceptions import InputError, SettingsError
from coopik.goals import Goals
from coopik.goals.positions import relative_at, relative_for_path, stacked_targets
from coopik.run.checkpoint import CHECKPOINT_INTERVAL, ResultWriter, open_output
from coopik.run.checks import check_path, check_path_reach, warm_up
from coopik.run.planning import replan_start
from coopik.run.result import TrackingResult
from coopik.solvers import IKSolution, SolvedPoints

if TYPE_CHECKING:
    from coopik.run.problem import Problem

__all__ = ["run_tracking", "solve_points", "FIRST_CHUNK", "PLANNERS"]

PLANNERS = ("multistart", "greedy")  # how a path is planned (see coopik.run.problem.Problem.track)
FIRST_CHUNK = 64  # points in the first call of a compiled solver (the calls then grow), so progress shows at once


@dataclass(frozen=True)
class PathInputs:
    """One path's checked inputs: what every chunk of it is solved with."""

    path: np.ndarray  # (M, 3) [m]
    relative: np.ndarray  # (n_ee - 1, 3) or, per point, (M, n_ee - 1, 3) [m]
    x0: np.ndarray  # (D,) within the bounds
    seed: int  # the run's seed
    seeds: Any  # one seed per point (Solver.point_seeds)
    goals: Goals | None  # the M points' goals (None: positions only)
    warm_start: bool  # each point's population seeded with the previous solution


def solve_points(
    problem: Problem, inputs: PathInputs, start: int, stop: int, x_prev: np.ndarray, before
) -> SolvedPoints:
    """Points ``start .. stop - 1`` solved from ``x_prev`` and judged (``before``: the solved point before ``start``)."""
    goals = None if inputs.goals is None else inputs.goals.part(start, stop)
    solved = problem.solver.track(
        problem.robot,
        inputs.path[start:stop],
        relative_at(inputs.relative, start, stop),
        x_prev,
        problem.objective,
        problem.settings,
        inputs.seeds[start:stop],
        warm_start=inputs.warm_start,
        goals=goals,
    )
    problem.judge(solved, goals, before)
    return solved


def run_tracking(
    problem: Problem,
    path: np.ndarray,
    relative: np.ndarray,
    x0: np.ndarray,
    *,
    rng: np.random.Generator | int | None,
    progress: bool,
    warm_start: bool,
    out: str | Path | None,
    resume: bool,
    overwrite: bool,
    on_point: Callable[[int, IKSolution], None] | None,
    object_rotations: np.ndarray | None,
    object_positions: np.ndarray | None,
    planner: str,
) -> TrackingResult:
    """Check the inputs, set up the result (and its folder), then solve the points chunk by chunk."""
    if resume and overwrite:
        raise InputError(
            "resume=True and overwrite=True contradict each other: resume continues the run saved in out, "
            "overwrite replaces it; pass one of them"
        )
    if planner not in PLANNERS:
        raise SettingsError(
            f"planner must be one of {', '.join(PLANNERS)}, got {planner!r}", field="planner", choices=PLANNERS
        )
    robot = problem.robot
    path = check_path(path)
    relative = relative_for_path(relative, robot.n_ee, path.shape[0])
    x0 = robot.check_configuration(x0, "x0")
    check_path_reach(robot, stacked_targets(path, relative))
    seed = as_seed(rng)
    inputs = PathInputs(
        path=path,
        relative=relative,
        x0=x0,
        seed=seed,
        seeds=problem.solver.point_seeds(seed, path.shape[0]),
        goals=problem.path_goals(path.shape[0], object_rotations, object_positions),
        warm_start=warm_start,
    )
    result = _empty_result(problem, inputs)
    writer = None
    if out is not None:
        writer, result = open_output(
            Path(out), result, resume=resume, overwrite=overwrite, interval=CHECKPOINT_INTERVAL
        )
    planned = planner == "multistart" and problem.solver.batched and problem.steps is not None
    _run(problem, inputs, result, writer, progress=progress, on_point=on_point, replan=planned and not result.completed)
    return result


def _empty_result(problem: Problem, inputs: PathInputs) -> TrackingResult:
    robot = problem.robot
    D, n = robot.dof, robot.n_ee
    steps = problem.steps
    return TrackingResult(
        path=inputs.path,
        relative=inputs.relative,
        x0=inputs.x0,
        x=np.empty((0, D)),
        errors=np.empty((0, n)),
        positions=np.empty((0, n, 3)),
        motion=np.empty(0),
        max_step=np.empty(0),
        time=np.empty(0),
        generations=np.empty(0, dtype=int),
        evaluations=np.empty(0, dtype=int),
        found=np.empty(0, dtype=bool),
        in_bounds=np.empty(0, dtype=bool),
        phase=np.empty(0, dtype="<U7"),
        joint_names=list(robot.joint_names),
        end_effectors=list(robot.end_effectors),
        algorithm=problem.algorithm,
        seed=inputs.seed,
        settings=problem.settings.to_dict(),
        objective=problem.objective.to_dict(),
        model=robot.spec,
        warm_start=inputs.warm_start,
        goals=None if inputs.goals is None else inputs.goals.summary(),
        continuity=None if steps is None else {"max_step": steps.summary(), "allowed": steps.allowed.tolist()},
        _robot=robot,
    )


def _run(
    problem: Problem,
    inputs: PathInputs,
    result: TrackingResult,
    writer: ResultWriter | None,
    *,
    progress: bool,
    on_point: Callable[[int, IKSolution], None] | None,
    replan: bool,
) -> None:
    """Solve the points ``result`` lacks, chunk by chunk, adding them to it (and to the folder)."""
    robot, solver = problem.robot, problem.solver
    M = inputs.path.shape[0]
    lower, upper = robot.bounds
    k = result.completed
    # a slightly infeasible solution (strict_bounds off) must not make the next x_prev invalid
    x_prev = np.clip(result.x[-1], lower, upper) if k else inputs.x0
    bar = None
    # a held object that is a collision body moves its collision row at every point: one point per call
    batched = solver.batched and not (inputs.goals is not None and inputs.goals.moves_object)
    # chunks let a folder, a progress bar or on_point follow the run; with none of them watching,
    # a compiled solver takes the whole path in one call (each call costs Python around it)
    watched = writer is not None or progress or on_point is not None
    chunk = (FIRST_CHUNK if watched else M) if batched else 1
    try:  # from here on the folder is locked: every way out must reach the finally that unlocks it
        # so the first point's time is solving, not compiling; what only a miss runs compiles at the first one
        warm_up(robot, problem.algorithm, inputs.goals, rescue=False)
        bar = _progress(M, k, problem.algorithm, progress)
        while k < M:
            stop = min(M, k + chunk)
            begin = time.perf_counter()
            solved = solve_points(problem, inputs, k, stop, x_prev, result.x[-1] if k else None)
            if batched and time.perf_counter() - begin < 0.25 * CHECKPOINT_INTERVAL:
                chunk *= 2  # compiled solvers: fewer, longer calls, so per-call costs stay small
            if replan and solved.jump_joint is not None and (solved.jump_joint >= 0).any():
                replan = False  # once: a jump no start avoids is reported, not searched for again
                jump = k + int(np.flatnonzero(solved.jump_joint >= 0)[0])
                plan = replan_start(problem, inputs, jump, solve_points)
                if plan is not None:  # a start whose motion runs past `jump`: it replaces what was solved
                    result.keep_first(0)
                    _add(robot, result, plan, lower, upper)
                    if writer is not None:
                        writer.start(result)
                    if bar is not None:
                        bar.update(result.completed - bar.n)
                    k = result.completed
                    x_prev = np.clip(result.x[-1], lower, upper)
                    if writer is not None and k == M:
                        writer.write_summary(result)
                    continue
            _add(robot, result, solved, lower, upper)
            if writer is not None:
                writer.append(result, k, stop, final=stop == M)
            if on_point is not None:
                for i in range(k, stop):
                    on_point(i, _solution(result, i))
            if bar is not None:
                bar.set_postfix(err=f"{solved.errors[-1].max():.1e}", missed=int((~result.found).sum()), refresh=False)
                bar.update(stop - k)
            x_prev = np.clip(solved.x[-1], lower, upper)
            k = stop
    finally:
        if bar is not None:
            bar.close()
        if writer is not None:
            writer.finish(result, done=k >= M)


def _add(robot, result: TrackingResult, solved: SolvedPoints, lower: np.ndarray, upper: np.ndarray) -> None:
    positions = solved.positions if solved.positions is not None else robot.positions(solved.x)
    result.add_points(solved, positions, lower, upper)


def _solution(result: TrackingResult, k: int) -> IKSolution:
    """Point ``k`` of a result as an :class:`IKSolution` (for ``on_point`` callbacks)."""
    return IKSolution(
        x=result.x[k],
        errors=result.errors[k],
        motion=float(result.motion[k]),
        max_step=float(result.max_step[k]),
        found=bool(result.found[k]),
        in_bounds=bool(result.in_bounds[k]),
        fun=float("nan"),
        generations=int(result.generations[k]),
        evaluations=int(result.evaluations[k]),
        time=float(result.time[k]),
        phase=str(result.phase[k]),
    )


def _progress(total: int, initial: int, algorithm: str, enabled: bool):
    if not enabled:
        return None
    from tqdm.auto import tqdm

    # disable=None: no bar when stderr is not a terminal (logs, pipes)
    return tqdm(
        total=total, initial=initial, desc=f"tracking ({algorithm})", unit="pt", dynamic_ncols=True, disable=None
    )
