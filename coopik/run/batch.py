"""Many independent IK problems at once: :func:`solve_many`.

With the local solvers (``lm``, ``hybrid``) the targets are split into one contiguous slice per
worker thread, and each slice is solved by one compiled call that releases the GIL, so the
cores work side by side with no Python per target; ``hybrid`` then rescues the few targets no
local start reached with its global search. A population algorithm solves target after target
across the same threads (its compiled run releases the GIL too).
"""

from __future__ import annotations

import os
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from coopik.exceptions import InputError
from coopik.goals.positions import real_array
from coopik.model.robot import CooperativeRobot
from coopik.paths import MAX_POINTS
from coopik.problem.paper_objective import relative_array
from coopik.run.checks import check_reach, check_target, resolve_objective
from coopik.solvers import DEFAULT_ALGORITHM, get_solver
from coopik.solvers.lm import LocalSolver, local_kernel
from coopik.solvers.lm_loops import local_batch, specialised

__all__ = ["MAX_TARGETS", "BatchResult", "check_workers", "solve_many"]

# As many targets as a path has points at most (coopik.paths.MAX_POINTS): the checks alone of
# more would run for minutes before the first solve.
MAX_TARGETS = MAX_POINTS
_SLICE = 64  # targets per compiled call of the local solvers: small enough to balance the threads


@dataclass
class BatchResult:
    """The answers of :func:`solve_many`, one row per target."""

    x: np.ndarray  # (N, D) configurations [m or rad]
    errors: np.ndarray  # (N, n_ee) position error of each end-effector [m], measured by the robot's FK
    found: np.ndarray  # (N,) bool: every error below the tolerance, x inside the bounds
    evaluations: np.ndarray  # (N,) kinematics (or objective) evaluations
    phase: np.ndarray  # (N,) str: "local", "restart" or "global"
    time: float  # wall time of the whole batch [s]
    workers: int  # threads used

    @property
    def throughput(self) -> float:
        """Targets solved per second per worker thread [1/s]."""
        return self.x.shape[0] / self.time / self.workers if self.time > 0 else float("inf")


def check_workers(workers) -> int | None:
    """``workers`` (threads or processes) as given, if it is None or an integer >= 1.

    Raises:
        InputError: a bool, a float (even 2.0), text, or an integer below 1.
    """
    if workers is None:
        return None
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise InputError(f"workers must be an integer >= 1 (or None: one per CPU), got {workers!r}", name="workers")
    return int(workers)


def _per_target(value, N: int, shape: tuple[int, ...], name: str) -> np.ndarray:
    arr = real_array(value, name, f"numbers of shape {shape} or ({N}, {', '.join(map(str, shape))})")
    if arr.shape == shape:
        arr = np.broadcast_to(arr, (N,) + shape)
    if arr.shape != (N,) + shape:
        raise InputError(f"{name} must have shape {shape} or ({N}, {', '.join(map(str, shape))}), got {arr.shape}")
    if not np.isfinite(arr).all():
        raise InputError(f"{name} has NaN or infinite entries")
    return np.ascontiguousarray(arr)


def solve_many(
    robot: CooperativeRobot,
    targets: np.ndarray,
    relative: np.ndarray,
    x_prev: np.ndarray,
    algorithm: str = DEFAULT_ALGORITHM,
    settings=None,
    rng: np.random.Generator | int | None = 0,
    *,
    objective=None,
    workers: int | None = None,
) -> BatchResult:
    """Solve N independent cooperative IK problems, in parallel across the cores.

    Args:
        robot: the cooperative robot.
        targets: (N, 3) master targets [m].
        relative: (n_ee - 1, 3) for every target, or (N, n_ee - 1, 3) one per target [m].
        x_prev: (D,) or (N, D) the configuration each answer moves least from (inside the bounds).
        algorithm: a name from :func:`coopik.algorithms` (default ``hybrid``).
        settings: the algorithm's settings.
        rng: seed or Generator; target i gets its own seed drawn from it, so the answers do not
            depend on ``workers``.
        objective: tolerance and objective settings (None: the solver's defaults).
        workers: threads, an integer >= 1 (default: the CPU count).

    Returns:
        The answers as arrays (:class:`BatchResult`).

    Raises:
        InputError: more than :data:`MAX_TARGETS` targets, bool or complex entries, wrong shapes,
            NaN, ``x_prev`` outside the bounds, a target out of reach, or a bad ``workers``.
    """
    solver = get_solver(algorithm)
    solver.check_robot(robot)
    settings = solver.check_settings(settings)
    objective = resolve_objective(objective, solver)
    workers = check_workers(workers)
    count = len(targets) if hasattr(targets, "__len__") else None  # before any conversion walks them
    if count is not None and count > MAX_TARGETS:
        raise InputError(_too_many(count), name="targets")
    targets = real_array(targets, "targets", "numbers of shape (N, 3)")
    if targets.ndim != 2 or targets.shape[1] != 3 or targets.shape[0] < 1:
        raise InputError(f"targets must have shape (N, 3) with N >= 1, got {targets.shape}", name="targets")
    if targets.shape[0] > MAX_TARGETS:
        raise InputError(_too_many(targets.shape[0]), name="targets")
    N, n_ee, D = targets.shape[0], robot.n_ee, robot.dof
    for i in np.flatnonzero(~np.isfinite(targets).all(axis=1))[:1]:
        raise InputError(f"target {i} is not finite: {targets[i].tolist()}", name="targets")
    rel = real_array(relative, "relative", f"numbers of shape ({n_ee - 1}, 3) or ({N}, {n_ee - 1}, 3)")
    rel = _per_target(relative_array(rel, n_ee) if rel.ndim < 3 else rel, N, (n_ee - 1, 3), "relative")
    X0 = _per_target(x_prev, N, (D,), "x_prev")
    for i in np.flatnonzero(~robot.in_bounds(X0))[:1]:
        robot.check_configuration(X0[i], f"x_prev[{i}]")
    full = np.ascontiguousarray(np.concatenate([targets[:, None], targets[:, None] + rel], axis=1))
    reach = robot.reach()
    for i in np.flatnonzero((np.linalg.norm(full, axis=2) > reach).any(axis=1))[:1]:
        check_target(targets[i])
        try:
            check_reach(robot, full[i])
        except InputError as err:
            raise InputError(f"target {i}: {err}") from None
    workers = min(workers or os.cpu_count() or 1, N)
    seeds = solver.point_seeds(_base_seed(rng), N)
    start = time.perf_counter()
    if isinstance(solver, LocalSolver) and robot.tree_arrays is not None:
        solver.warm_up(robot)
        start = time.perf_counter()
        result = _local(robot, solver, full, X0, objective, settings, seeds, workers)
    else:
        result = _per_point(robot, solver, targets, rel, X0, objective, settings, seeds, workers)
    result.time = time.perf_counter() - start
    return result


def _too_many(count: int) -> str:
    return (
        f"at most {MAX_TARGETS} targets per call (coopik.run.batch.MAX_TARGETS), got {count}; "
        "solve them in batches, or raise that cap"
    )


def _base_seed(rng) -> int:
    from coopik._core.seeds import as_seed

    return as_seed(rng)


def _local(robot, solver: LocalSolver, full, X0, objective, settings, seeds, workers) -> BatchResult:
    N, D = X0.shape
    kernel = local_kernel(robot, objective.tolerance, settings)
    compiled = specialised(kernel)  # positions only: the goal rows do not compile
    X = np.empty((N, D))
    found = np.zeros(N, dtype=np.bool_)
    evaluations = np.zeros(N, dtype=np.int64)
    starts = np.zeros(N, dtype=np.int64)
    tree = robot.tree_arrays
    seeds = np.ascontiguousarray(seeds, dtype=np.int64)
    # many small slices handed out as threads free up: cold targets differ in cost (restarts),
    # and one thread left with the expensive slice would keep the others waiting
    size = max(1, min(_SLICE, -(-N // workers)))

    def run(a: int) -> None:
        b = min(a + size, N)
        local_batch(full[a:b], X0[a:b], tree, compiled, seeds[a:b], X[a:b], found[a:b], evaluations[a:b], starts[a:b])

    def rescue(i: int):  # hybrid's global search of a target no local start reached (compiled, GIL released)
        return solver.rescue(robot, X0[i], full[i], int(seeds[i]), kernel, settings)

    with ThreadPoolExecutor(max_workers=workers) as pool:
        list(pool.map(run, range(0, N, size)))
        missed = np.flatnonzero(~found)
        rescued = list(pool.map(rescue, missed))
    phase = np.where(starts > 1, "restart", "local").astype("<U7")
    for i, answer in zip(missed, rescued):
        if answer is not None:
            x, ok, more, _ = answer
            evaluations[i] += more
            if ok:
                X[i], found[i], phase[i] = x, True, "global"
    errors = np.linalg.norm(robot.positions(X) - full, axis=2)
    found &= (errors.max(axis=1) < objective.tolerance) & robot.in_bounds(X)
    return BatchResult(X, errors, found, evaluations, phase, 0.0, workers)


def _per_point(robot, solver, targets, rel, X0, objective, settings, seeds, workers) -> BatchResult:
    def one(i: int):
        return solver.solve(robot, targets[i], rel[i], X0[i], objective, settings, np.random.default_rng(seeds[i]))

    with ThreadPoolExecutor(max_workers=workers) as pool:
        solutions = list(pool.map(one, range(targets.shape[0])))
    return BatchResult(
        x=np.array([s.x for s in solutions]),
        errors=np.array([s.errors for s in solutions]),
        found=np.array([s.found for s in solutions], dtype=bool),
        evaluations=np.array([s.evaluations for s in solutions], dtype=np.int64),
        phase=np.array([s.phase for s in solutions], dtype="<U7"),
        time=0.0,
        workers=workers,
    )
