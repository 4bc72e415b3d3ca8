"""``lm``: the compiled, bounded, lexicographic Levenberg-Marquardt solver.

Reach first (every end-effector within the tolerance), then least motion from ``x_prev``;
every iterate strictly inside the bounds; restarts near ``x_prev`` first, then uniform. The
algorithm is in :mod:`coopik.solvers.lm_kernels`, its settings and the kernels' data in
:mod:`coopik.solvers.lm_settings` (named here too, where callers import them); this module holds
its :class:`~coopik.solvers.base.Solver`. Path tracking runs the whole loop over points compiled.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np

from coopik._core import numba_cache
from coopik._core.caches import cache_for
from coopik.goals.positions import stacked_targets
from coopik.model.kinematics.compiled import fk_positions
from coopik.problem.paper_objective import ProblemSettings
from coopik.solvers.base import IKSolution, SolvedPoints, Solver
from coopik.solvers.lm_goal_checked import found_solution, goal_checked_point, takes
from coopik.solvers.lm_kernels import PLAIN_FIELDS, LocalKernel
from coopik.solvers.lm_loops import CHECKED, local_checked, local_run, local_track, specialised
from coopik.solvers.lm_python import python_run, python_track
from coopik.solvers.lm_settings import LOCAL_TOLERANCE, LMSettings, goal_kernel, goal_targets, local_kernel

if TYPE_CHECKING:
    from coopik._core.seeds import Seed
    from coopik.goals.resolved import Goals
    from coopik.model.robot import CooperativeRobot

__all__ = [
    "LMSettings",
    "LocalSolver",
    "LOCAL_TOLERANCE",
    "local_kernel",
    "goal_kernel",
    "goal_targets",
    "run_local",
    "point_solution",
]


def warm_point(robot: CooperativeRobot, goals: Goals | None) -> tuple[np.ndarray, np.ndarray, LocalKernel]:
    """What a warm-up solves: ``robot.middle``, its own end-effector positions (n_ee, 3) [m] and the kernel with ``goals``' rows."""
    x = robot.middle
    return x, robot.positions(x)[0], goal_kernel(local_kernel(robot, 1e-3, LMSettings()), goals)


def _no_rescue(x_prev, targets, seed):
    """A warm-up's rescue: nothing, at once."""
    return None, time.perf_counter()


def _kind(goals) -> tuple[bool, bool] | None:
    """The rows ``goals`` add to the compiled drivers (:attr:`~coopik.goals.Goals.kernel_rows`), or None without goals."""
    return None if goals is None else goals.kernel_rows


def _local_goals(goals, objective):
    """``goals`` weighted for lm's rows and ``objective``'s tolerances (None stays None)."""
    return None if goals is None else goals.for_tolerances(objective.tolerance, objective.angle_tolerance)


_PREPARED = 64  # goal kernels kept per robot (a path's per-point goals churn through them)


def _goal_kernel(robot, goals, objective, settings) -> tuple:
    """``(goals for lm, kernel)`` of one solve, kept per robot for the same goals and kernel data.

    A bound problem solves many points with the same goals: weighting them and building the kernel
    cost more than the compiled solve. The kernel data of ``settings`` and ``objective`` is kept
    by their values (:func:`local_kernel`), so a changed setting builds a new kernel; the goals by
    identity, as resolved goals are not changed in place (a per-point goal of a moving object is
    a new object, built afresh).
    """
    base = local_kernel(robot, objective.tolerance, settings)
    cache = cache_for(robot, "local_goal_kernels")
    key = (id(goals), id(base), objective.angle_tolerance)
    hit = cache.get(key)
    if hit is not None and hit[0] is goals and hit[1] is base:
        return hit[2], hit[3]
    local = _local_goals(goals, objective)
    kernel = goal_kernel(base, local)
    if len(cache) >= _PREPARED:
        cache.clear()
    cache[key] = (goals, base, local, kernel)
    return local, kernel


def run_local(
    robot: CooperativeRobot,
    x_start: np.ndarray,
    x_prev: np.ndarray,
    targets: np.ndarray,
    kernel: LocalKernel,
    seed: int,
) -> tuple[np.ndarray, bool, int, int]:
    """One local solve from ``x_start`` with least motion from ``x_prev``: ``(x, found, evaluations, starts)``."""
    tree = robot.tree_arrays
    if tree is None:
        return python_run(robot, x_start, x_prev, targets, kernel, seed)
    return local_run(x_start, x_prev, targets, tree, specialised(kernel), seed)


def point_solution(
    robot: CooperativeRobot,
    x: np.ndarray,
    x_prev: np.ndarray,
    targets: np.ndarray,
    found: bool,
    evaluations: int,
    elapsed: float,  # [s]
    phase: str,
    tolerance: float,  # [m]
    generations: int = 0,
) -> IKSolution:
    """The :class:`IKSolution` of a local answer, its errors measured by the robot's FK."""
    tree = robot.tree_arrays  # x comes from the solver: the compiled FK needs no input checks
    targets = targets[: robot.n_ee]  # the rows after them are axis goals, measured by the caller
    d = (fk_positions(x.reshape(1, -1), *tree) if tree is not None else robot.positions(x))[0] - targets
    errors = np.sqrt((d * d).sum(axis=1))
    step = np.abs(x - x_prev)
    in_bounds = bool(((x >= robot.lower) & (x <= robot.upper)).all())
    return IKSolution(
        x=x,
        errors=errors,
        motion=float(np.sqrt(step @ step)),
        max_step=float(step.max()),
        found=bool(found and errors.max() < tolerance and in_bounds),
        in_bounds=in_bounds,
        fun=0.5 * float(errors @ errors),
        generations=generations,
        evaluations=int(evaluations),
        time=elapsed,
        phase=phase,
    )


def _targets(target, relative) -> np.ndarray:
    """(n_ee, 3) the master's target, then the others' [m]."""
    out = np.empty((relative.shape[0] + 1, 3))
    out[0] = target
    out[1:] = target + relative
    return out


def _seed(rng) -> int:
    """A seed word for the kernels' restarts.

    An int seed itself (mod 2^32: building a Generator costs more than a warm solve), or one
    drawn from a Generator or SeedSequence.
    """
    if isinstance(rng, np.random.SeedSequence):
        return int(rng.generate_state(1)[0])
    if isinstance(rng, (int, np.integer)) and not isinstance(rng, bool) and rng >= 0:
        return int(rng) % 2**32
    from coopik._core.seeds import as_generator

    return int(as_generator(rng).integers(2**32))


class LocalSolver(Solver):
    """``lm``: bounded lexicographic Levenberg-Marquardt with restarts, compiled."""

    name = "lm"
    summary = "bounded lexicographic Levenberg-Marquardt (compiled, restarts near x_prev first)"
    settings_class = LMSettings
    default_tolerance = LOCAL_TOLERANCE
    batched = True

    def point_seeds(self, seed: int, points: int) -> np.ndarray:
        """One seed word per path point from a run's seed, so that a resumed run repeats every point."""
        # one word per point, drawn at once: spawning a SeedSequence per point costs more than solving it
        return np.random.SeedSequence(seed).generate_state(points).astype(np.int64)

    def solve(
        self,
        robot: CooperativeRobot,
        target: np.ndarray,
        relative: np.ndarray,
        x_prev: np.ndarray,
        objective: ProblemSettings,
        settings: LMSettings,
        rng: Seed,
        *,
        warm_start: bool = False,
        goals: Goals | None = None,
    ) -> IKSolution:
        """Solve one point from ``x_prev``: lm with its restarts, then :meth:`rescue` where none reached."""
        if goals is None:
            solution = self.solve_checked(robot, target, relative, x_prev, objective, settings, rng)
            if solution is not None:
                return solution
        start = time.perf_counter()
        goals, kernel = _goal_kernel(robot, goals, objective, settings)
        targets = goal_targets(_targets(target, relative), goals)
        seed = _seed(rng)
        x, found, evaluations, starts = run_local(robot, x_prev, x_prev, targets, kernel, seed)
        return self._finish(
            robot, x, x_prev, targets, found, evaluations, starts, seed, kernel, settings, objective, start
        )

    def solve_checked(
        self,
        robot: CooperativeRobot,
        target: np.ndarray,
        relative: np.ndarray,
        x_prev: np.ndarray,
        objective: ProblemSettings,
        settings: LMSettings,
        rng: Seed,
        *,
        goals: Goals | None = None,
    ) -> IKSolution | None:
        """:meth:`solve` with the inputs' values checked in the same compiled call as the solve.

        ``target`` (3,), ``relative`` (n_ee - 1, 3) and ``x_prev`` (D,) must be C-contiguous float64
        arrays of those shapes; their values (finite, x_prev inside the bounds, targets within
        reach) are checked here. With ``goals``, the answer's orientation errors and clearance
        are measured and judged in the same call (:mod:`coopik.solvers.lm_goal_checked`).

        Returns:
            The solution, or None where a value is wrong (the caller's checks then say what) or the
            robot has no compiled kinematics; with goals, None too where the point is not found
            or the goals need what only the general path measures (full rotations, a moving
            held object).
        """
        start = time.perf_counter()
        tree = robot.tree_arrays
        if tree is None:
            return None
        if goals is not None:
            return self._goals_checked(robot, target, relative, x_prev, objective, settings, rng, goals, start)
        kernel = local_kernel(robot, objective.tolerance, settings)  # type: ignore[arg-type]  # resolved (Solver.solve)
        cached = cache_for(robot, "local_reach")
        reach = cached.get("reach")
        if reach is None:  # robot.reach() copies its array for the caller: this one is only read
            reach = cached["reach"] = robot.reach()
        seed = _seed(rng)
        # a numba Dispatcher's __call__ is typed with fewer parameters than the kernel it compiles
        status, out, found, evaluations, starts, motion, max_step, fun = local_checked(  # type: ignore[call-arg]
            target, relative, x_prev, *tree, *kernel[:PLAIN_FIELDS], seed, robot.lower, robot.upper, reach
        )
        if status != CHECKED:
            return None
        D = x_prev.shape[0]
        if found:  # the common case, measured in the kernel: no more Python than the answer
            return found_solution(
                robot, None, out, evaluations, starts, motion, max_step, fun, time.perf_counter() - start
            )
        targets = _targets(target, relative)
        x = out[:D].copy()
        return self._finish(
            robot, x, x_prev, targets, found, evaluations, starts, seed, kernel, settings, objective, start
        )

    def _goals_checked(self, robot, target, relative, x_prev, objective, settings, rng, goals, start):
        """:meth:`solve_checked` with goals: the compiled call, and a miss rescued and measured here."""
        if not takes(goals):
            return None  # before the seed is drawn: the general path draws it
        local, kernel = _goal_kernel(robot, goals, objective, settings)
        seed = _seed(rng)
        answer = goal_checked_point(robot, target, relative, x_prev, local, kernel, objective.angle_tolerance, seed)
        if answer is None:
            return None  # a wrong value: nothing solved, nothing drawn that the caller's checks keep
        if answer[2]:
            out, _, _, *rest = answer
            return found_solution(robot, goals, out, *rest, time.perf_counter() - start)
        # a miss: what the general path does after its local starts, with this call's starts counted
        out, reached, _, evaluations, starts = answer[:5]
        targets = goal_targets(_targets(target, relative), local)
        x = out[: robot.dof].copy()
        solution = self._finish(
            robot, x, x_prev, targets, reached, evaluations, starts, seed, kernel, settings, objective, start
        )
        goals.judge(robot, solution, objective.angle_tolerance)
        return solution

    def _finish(self, robot, x, x_prev, targets, found, evaluations, starts, seed, kernel, settings, objective, start):
        """The solution of a point after its local starts: rescued where none reached."""
        phase, generations = ("local" if starts <= 1 else "restart"), 0
        if not found:
            rescued = self.rescue(robot, x_prev, targets, seed, kernel, settings)
            if rescued is not None:
                x_rescued, found, more, generations = rescued
                evaluations += more
                if found:
                    x, phase = x_rescued, "global"
        return point_solution(
            robot,
            x,
            x_prev,
            targets,
            found,
            evaluations,
            time.perf_counter() - start,
            phase,
            objective.tolerance,
            generations,
        )

    def track(
        self,
        robot: CooperativeRobot,
        path: np.ndarray,
        relative: np.ndarray,
        x_prev: np.ndarray,
        objective: ProblemSettings,
        settings: LMSettings,
        seeds: Sequence[np.random.SeedSequence] | np.ndarray,
        *,
        warm_start: bool = False,
        goals: Goals | None = None,
    ) -> SolvedPoints:
        """Track ``path`` in the compiled local loop, rescuing what it misses (see :meth:`Solver.track`)."""
        start = time.perf_counter()
        goals = _local_goals(goals, objective)
        kernel = goal_kernel(local_kernel(robot, objective.tolerance, settings), goals)  # type: ignore[arg-type]  # resolved (Solver.solve)

        def rescue(prev, targets, seed):
            self._rescue_ready(robot, goals, settings)  # compiled at the first miss: timed apart from the point
            begin = time.perf_counter()
            return self.rescue(robot, prev, targets, seed, kernel, settings), begin

        # seeds: lm's own point_seeds, an int64 array; the tolerance is resolved (Solver.track)
        return track_local(robot, path, relative, x_prev, kernel, seeds, objective.tolerance, rescue, goals, start)  # type: ignore[arg-type]

    def warm_up(self, robot: CooperativeRobot, goals: Goals | None = None, *, rescue: bool = True) -> None:
        """See :meth:`Solver.warm_up`; ``rescue=False`` compiles the tracking loop only."""
        if rescue:
            super().warm_up(robot, goals)
            return
        # a run with goals never runs the loop without their rows: only its own kind compiles
        warm = self.__dict__.setdefault("_warm_points", set())
        if _kind(goals) in warm:
            return
        self._warm_track(robot, None if goals is None else goals.part(0, 1))
        warm.add(_kind(goals))

    def _rescue_ready(self, robot: CooperativeRobot, goals: Goals | None, settings: LMSettings) -> None:
        """Compile what a miss runs (once per kind of goals and rescue), saying so to the listeners of a compile."""
        warm = self.__dict__.setdefault("_warm_rescue", set())
        key = (_kind(goals), getattr(settings, "global_algorithm", None))
        if key in warm:
            return
        entries = self._rescue_entries(settings)
        if entries:
            numba_cache.announce_compile(f"{self.name}'s rescue of a missed point", entries)
            self._warm_up_rescue(robot, goals, settings)
        warm.add(key)

    def _rescue_entries(self, settings: LMSettings) -> list:
        """The compiled functions a miss runs (none for ``lm``, whose miss is reported as it is)."""
        return []

    def _warm_up_rescue(self, robot: CooperativeRobot, goals: Goals | None, settings: LMSettings) -> None:  # noqa: B027  (an optional hook)
        """Run what a miss runs once (with ``goals``' rows): an optional hook."""

    def rescue(
        self,
        robot: CooperativeRobot,
        x_prev: np.ndarray,
        targets: np.ndarray,
        seed: int,
        kernel: LocalKernel,
        settings: LMSettings,
    ) -> tuple[np.ndarray, bool, int, int] | None:
        """What runs where no local start reaches a point.

        Returns ``(x, found, evaluations, generations)``, or None (``lm`` has nothing more;
        ``hybrid`` runs its global search).
        """
        return None

    def _warm_track(self, robot: CooperativeRobot, goals: Goals | None) -> tuple[np.ndarray, np.ndarray, LocalKernel]:
        """Run the compiled tracking loop once, on one point (with ``goals``' rows): :func:`warm_point`'s answer."""
        x, p, kernel = warm_point(robot, goals)
        track_local(robot, p[:1], p[1:] - p[0], x, kernel, self.point_seeds(0, 1), 1e-3, _no_rescue, goals)
        return x, p, kernel

    def _warm_up(self, robot) -> None:
        x, p, kernel = self._warm_track(robot, None)
        run_local(robot, x, x, p, kernel, 0)
        self.solve_checked(robot, p[0].copy(), p[1:] - p[0], x, ProblemSettings(tolerance=1e-3), LMSettings(), 0)

    def _warm_up_goals(self, robot, goals) -> None:
        # the drivers compile apart for each kind of goal rows (specialised): the first timed chunk
        # of a run with goals would otherwise hold their loading (about 50 ms on the youBot pair)
        x, p, kernel = self._warm_track(robot, goals)
        run_local(robot, x, x, goal_targets(_targets(p[0], p[1:] - p[0]), goals), kernel, 0)
        if takes(goals):  # a bound problem's warm solve with these goals
            settings = self.settings_class()
            self.solve_checked(
                robot, p[0].copy(), p[1:] - p[0], x, ProblemSettings(tolerance=1e-3), settings, 0, goals=goals
            )


def track_local(
    robot: CooperativeRobot,
    path: np.ndarray,
    relative: np.ndarray,
    x_prev: np.ndarray,
    kernel: LocalKernel,
    seeds: np.ndarray,
    tolerance: float,  # [m]
    rescue: Callable[[np.ndarray, np.ndarray, int], tuple[tuple[np.ndarray, bool, int, int] | None, float]],
    goals: Goals | None = None,
    start: float | None = None,  # [s] time.perf_counter()
) -> SolvedPoints:
    """Track ``path`` with the compiled local loop, handing what it misses to ``rescue``.

    ``rescue(x_prev, targets, seed)`` solves a point no local start reached and returns
    ``((x, found, evaluations, generations) or None, when its solve began)``: what it prepares
    first (a compile) is not the point's time. ``goals``: the points'
    :class:`~coopik.goals.Goals` (``kernel`` carries their rows, see :func:`goal_kernel`).

    Each point's time is the call's wall time shared out by the point's own cost, the CPU
    cycles of its solve counted in the compiled loop, so the chunk's Python (typing the call,
    measuring the answers) is shared in proportion; a rescued point adds its rescue's time.
    ``start``: when the caller began the solve (``time.perf_counter()``; default: now), so that
    its preparation counts too.
    """
    start = time.perf_counter() if start is None else start
    K, D = path.shape[0], robot.dof
    targets = goal_targets(np.ascontiguousarray(stacked_targets(path, relative)), goals, slice(None))
    X = np.empty((K, D))
    evaluations = np.zeros(K, dtype=np.int64)
    starts = np.zeros(K, dtype=np.int64)
    generations = np.zeros(K, dtype=np.int64)
    cost = np.zeros(K)  # each point's own cycles in the compiled loop (seconds in the Python one)
    rescue_time = np.zeros(K)  # [s]
    phase = np.full(K, "local", dtype="<U7")
    found = np.ones(K, dtype=bool)
    tree = robot.tree_arrays
    track, data = (local_track, specialised(kernel)) if tree is not None else (python_track(robot), kernel)
    k, prev = 0, np.ascontiguousarray(x_prev, dtype=float)
    prepared = 0.0  # [s] what the rescues prepared (compiled) before solving
    while k < K:
        stop = k + track(targets[k:], prev, tree, data, seeds[k:], X[k:], evaluations[k:], starts[k:], cost[k:])
        solved = min(stop + 1, K) if stop < K else K  # the missed point's attempt is in X too
        if stop < K:
            called = time.perf_counter()
            rescued, begin = rescue(prev if stop == k else X[stop - 1], targets[stop], int(seeds[stop]))
            rescue_time[stop] = time.perf_counter() - begin
            prepared += begin - called  # a compile before the rescue's solve: no point's time
            found[stop] = False
            if rescued is not None:
                x, found[stop], more, generations[stop] = rescued
                evaluations[stop] += more
                if found[stop]:
                    X[stop], phase[stop] = x, "global"
        k = solved
        prev = X[k - 1]
    phase[(starts > 1) & (phase == "local")] = "restart"
    positions = robot.positions(X)
    errors = np.linalg.norm(positions - targets[:, : robot.n_ee], axis=2)
    # x_prev of point k is x(k - 1) clipped into the bounds, as track_path passes it on
    steps = np.abs(X - np.vstack([x_prev[None], np.clip(X[:-1], robot.lower, robot.upper)]))
    found &= errors.max(axis=1) < tolerance
    found &= robot.in_bounds(X)
    motion, max_step, fun = np.sqrt((steps**2).sum(axis=1)), steps.max(axis=1), 0.5 * (errors**2).sum(axis=1)
    times = _shared(time.perf_counter() - start - prepared - rescue_time.sum(), cost, evaluations) + rescue_time
    return SolvedPoints(
        x=X,
        errors=errors,
        motion=motion,
        max_step=max_step,
        found=found,
        fun=fun,
        generations=generations,
        evaluations=evaluations,
        time=times,
        phase=phase,
        positions=positions,
    )


def _shared(elapsed: float, cost: np.ndarray, evaluations: np.ndarray) -> np.ndarray:
    """``elapsed`` [s] shared out over the points by their own ``cost`` (by evaluations where none was counted)."""
    weights = cost if cost.sum() > 0 else evaluations + 1.0
    return elapsed * weights / weights.sum()
