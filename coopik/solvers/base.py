"""The Solver layer: one interface for every IK algorithm, its result types and the registry.

A solver solves the cooperative IK of one path point (:meth:`Solver.solve`) and of a run of
consecutive points, each from the previous solution (:meth:`Solver.track`). The population
algorithms of :mod:`coopik.optimizers` (the paper's method and its baselines), the local
solver ``lm`` and the ``hybrid`` all implement it, so ``solve_ik``, ``track_path``, task
files, the CLI and studies treat every name of :func:`algorithms` alike.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from coopik._core.phases import PHASES
from coopik._core.registry import Registry
from coopik.exceptions import SettingsError

if TYPE_CHECKING:
    from coopik._core.seeds import Seed
    from coopik.goals.resolved import Goals
    from coopik.model.robot import CooperativeRobot
    from coopik.problem.paper_objective import ProblemSettings

__all__ = [
    "PHASES",
    "IKSolution",
    "SolvedPoints",
    "Solver",
    "register_solver",
    "get_solver",
    "algorithms",
    "make_solver_settings",
]


@dataclass
class IKSolution:
    """The configuration found for one point and how good it is."""

    x: np.ndarray  # (D,) configuration [m or rad, per joint]
    errors: np.ndarray  # (n_ee,) position error of each end-effector [m]
    motion: float  # ||x - x_prev|| [mixed m and rad, as the paper's eq. 14]
    max_step: float  # largest single-joint change |x_j - x_prev_j| [m or rad]
    found: bool  # every error below the tolerance and x inside the bounds (with strict_bounds)
    in_bounds: bool  # x lies within the bounds
    fun: float  # the solver's objective at x: f'(x) (eq. 18) for population algorithms, |r|^2 / 2 [m^2] for lm
    generations: int  # generations of a population search (0 when none ran)
    evaluations: int  # objective or kinematics evaluations
    time: float  # wall time of the solve [s]
    phase: str = "global"  # which phase gave x: one of PHASES
    orientation_errors: np.ndarray | None = (
        None  # (n_ee,) [rad] angle off each orientation target (NaN: free); None: no targets
    )
    clearance: float | None = None  # [m] least distance between the checked collision objects; None: not checked


@dataclass
class SolvedPoints:
    """Consecutive path points solved by :meth:`Solver.track`, as arrays (K points)."""

    x: np.ndarray  # (K, D) configurations [m or rad]
    errors: np.ndarray  # (K, n_ee) position error of each end-effector [m]
    motion: np.ndarray  # (K,) ||x(k) - x_prev(k)|| [mixed m and rad]
    max_step: np.ndarray  # (K,) largest single-joint change from x_prev(k) [m or rad]
    found: np.ndarray  # (K,) bool: the tolerance was met inside the bounds
    fun: np.ndarray  # (K,) the solver's objective at x
    generations: np.ndarray  # (K,) int, population generations
    evaluations: np.ndarray  # (K,) int, objective or kinematics evaluations
    time: np.ndarray  # (K,) [s] solve time per point (see Solver.track)
    phase: np.ndarray  # (K,) str, one of PHASES
    positions: np.ndarray | None = None  # (K, n_ee, 3) [m] end-effector positions, when the solver measured them
    orientation_errors: np.ndarray | None = None  # (K, n_ee) [rad] angle off each orientation target (NaN: free)
    clearance: np.ndarray | None = None  # (K,) [m] least distance between the checked collision objects
    jump_joint: np.ndarray | None = None  # (K,) int: the variable that jumps at each point (-1: none); None: not judged
    jump_step: np.ndarray | None = None  # (K,) [m or rad] its step from the point before (0: no jump)

    @classmethod
    def from_solutions(cls, solutions: Sequence[IKSolution]) -> SolvedPoints:
        """Stack single-point solutions (at least one)."""
        return cls(
            x=np.array([s.x for s in solutions]),
            errors=np.array([s.errors for s in solutions]),
            motion=np.array([s.motion for s in solutions], dtype=float),
            max_step=np.array([s.max_step for s in solutions], dtype=float),
            found=np.array([s.found for s in solutions], dtype=bool),
            fun=np.array([s.fun for s in solutions], dtype=float),
            generations=np.array([s.generations for s in solutions], dtype=int),
            evaluations=np.array([s.evaluations for s in solutions], dtype=int),
            time=np.array([s.time for s in solutions], dtype=float),
            phase=np.array([s.phase for s in solutions], dtype="<U7"),
            orientation_errors=None
            if solutions[0].orientation_errors is None
            else np.array([s.orientation_errors for s in solutions]),
            clearance=None if solutions[0].clearance is None else np.array([s.clearance for s in solutions]),
        )

    def __len__(self) -> int:
        return int(self.x.shape[0])


class Solver(ABC):
    """One IK algorithm behind the interface every caller uses.

    Subclasses set :attr:`name`, :attr:`summary`, :attr:`settings_class` and
    :attr:`default_tolerance`, and implement :meth:`solve`; :meth:`track` defaults to one
    :meth:`solve` per point.
    """

    name: str
    summary: str
    settings_class: type[Any]  # a settings dataclass with validate()
    default_tolerance: float  # [m] the tolerance when ProblemSettings.tolerance is None
    # points a track() call should get at once: 1 for solvers with Python per point, more for
    # compiled ones (track_path grows the chunks up to its checkpoint interval)
    batched: ClassVar[bool] = False

    def default_settings(self) -> Any:
        """The settings used when none are given."""
        return self.settings_class()

    def check_settings(self, settings: Any) -> Any:
        """``settings`` (or the defaults for None), validated, or a :class:`SettingsError`."""
        if settings is None:
            # built and validated once: a warm solve costs less than validating settings
            if getattr(self, "_defaults", None) is None:
                self._defaults = self.default_settings()
            return self._defaults
        # the exact class: HybridSettings extends LMSettings, and lm would silently ignore its global search
        if type(settings) is not self.settings_class:
            raise SettingsError(
                f"settings for '{self.name}' must be {self.settings_class.__name__} "
                f"(see coopik.make_settings), got {type(settings).__name__}",
                field="settings",
            )
        settings.validate()
        return settings

    def check_robot(self, robot: CooperativeRobot) -> None:  # noqa: B027  (an optional hook, empty on purpose)
        """Raise a :class:`~coopik.exceptions.CoopikError` if this solver cannot run on ``robot``.

        An optional hook, called before any solving; the default accepts every robot.
        """

    def point_seeds(self, seed: int, points: int) -> Sequence[np.random.SeedSequence] | np.ndarray:
        """One seed per path point from a run's seed, so that a resumed run repeats every point."""
        return np.random.SeedSequence(seed).spawn(points)

    @abstractmethod
    def solve(
        self,
        robot: CooperativeRobot,
        target: np.ndarray,
        relative: np.ndarray,
        x_prev: np.ndarray,
        objective: ProblemSettings,
        settings: Any,
        rng: Seed,
        *,
        warm_start: bool = False,
        goals: Goals | None = None,
    ) -> IKSolution:
        """Solve one point.

        Args:
            robot: the :class:`~coopik.CooperativeRobot`.
            target: (3,) master target [m], checked.
            relative: (n_ee - 1, 3) p_k* - p_1* [m], checked.
            x_prev: (D,) previous configuration inside the bounds, checked.
            objective: :class:`~coopik.ProblemSettings` with its tolerance resolved.
            settings: this solver's settings, checked.
            rng: a seed or a ``numpy.random.Generator`` (:meth:`track` makes one per point from :meth:`point_seeds`).
            warm_start: put ``x_prev`` into a population's first generation (population solvers).
            goals: the point's orientation targets and collision avoidance
                (:class:`~coopik.goals.Goals` of one point), or None. The caller measures
                how well they hold (:meth:`~coopik.goals.Goals.measure`).
        """

    def solve_checked(
        self,
        robot: CooperativeRobot,
        target: np.ndarray,
        relative: np.ndarray,
        x_prev: np.ndarray,
        objective: ProblemSettings,
        settings: Any,
        rng: Seed,
        *,
        goals: Goals | None = None,
    ) -> IKSolution | None:
        """:meth:`solve` on inputs whose types and shapes are checked but whose values are not.

        An optional fast path of :func:`coopik.solve_ik`: ``target`` (3,), ``relative``
        (n_ee - 1, 3) and ``x_prev`` (D,) are C-contiguous float64 arrays; a solver that can check
        their values (finite, ``x_prev`` inside the bounds, targets within reach) as part of its
        solve returns the solution, and None where a value is wrong, so that the caller's checks
        say what. The default returns None: the caller checks, then calls :meth:`solve`.

        With ``goals`` (resolved for this point), a solver may return a solution whose
        orientation errors and clearance are measured and judged, or None to leave the point
        to the general path (:meth:`solve`, then the caller's measures).
        """
        return None

    def track(
        self,
        robot: CooperativeRobot,
        path: np.ndarray,
        relative: np.ndarray,
        x_prev: np.ndarray,
        objective: ProblemSettings,
        settings: Any,
        seeds: Sequence[np.random.SeedSequence] | np.ndarray,
        *,
        warm_start: bool = False,
        goals: Goals | None = None,
    ) -> SolvedPoints:
        """Solve the points ``path`` (K, 3) in order, each from the previous solution.

        Args:
            robot: the :class:`~coopik.CooperativeRobot`.
            path: (K, 3) master targets [m], checked.
            relative: (n_ee - 1, 3) p_k* - p_1* [m] for every point, or (K, n_ee - 1, 3) one per
                point, checked.
            x_prev: (D,) configuration before the first point, inside the bounds, checked.
            objective: :class:`~coopik.ProblemSettings` with its tolerance resolved.
            settings: this solver's settings, checked.
            seeds: K entries of :meth:`point_seeds`.
            warm_start: as :meth:`solve`, for every point.
            goals: the K points' :class:`~coopik.goals.Goals`, or None.

        Returns:
            The K solutions; a point that misses is kept, and the next starts from it.
        """
        lower, upper = robot.bounds
        solutions = []
        for k in range(path.shape[0]):
            sol = self.solve(
                robot,
                path[k],
                relative[k] if relative.ndim == 3 else relative,
                x_prev,
                objective,
                settings,
                np.random.default_rng(seeds[k]),
                warm_start=warm_start,
                goals=None if goals is None else goals.part(k, k + 1),
            )
            solutions.append(sol)
            # a slightly infeasible answer (strict_bounds off) must not make the next x_prev invalid
            x_prev = np.clip(sol.x, lower, upper)
        return SolvedPoints.from_solutions(solutions)

    def warm_up(self, robot: CooperativeRobot, goals: Goals | None = None, *, rescue: bool = True) -> None:
        """Compile (or load from numba's cache) what this solver runs, so timed solves measure solving.

        Once per process: compiled code does not depend on the robot. With ``goals`` (a
        :class:`~coopik.goals.Goals`), what solving them takes as well. ``rescue=False`` asks only
        for what tracking runs at every point: a solver whose misses run other code (``hybrid``'s
        global search) then compiles that at the first miss, outside the point's time.
        """
        if not getattr(self, "_warm", False):
            self._warm_up(robot)
            self._warm = True
        # compiled code differs by the rows goals add (axis rows, a clearance row): once per kind
        kind = None if goals is None else goals.kernel_rows
        warm = self.__dict__.setdefault("_warm_goals", set())
        if kind is not None and kind not in warm:
            self._warm_up_goals(robot, goals.part(0, 1))  # type: ignore[union-attr]  # kind is None without goals
            warm.add(kind)

    def _warm_up(self, robot: CooperativeRobot) -> None:  # noqa: B027  (an optional hook, empty on purpose)
        """Run each compiled function of the solver once: an optional hook for compiled solvers."""

    def _warm_up_goals(self, robot: CooperativeRobot, goals: Goals) -> None:  # noqa: B027  (an optional hook, empty on purpose)
        """Run what goals add to the solver once (a one-point ``goals``): an optional hook."""


_SOLVERS: Registry[Solver] = Registry("solver", field="algorithm")


def register_solver(solver: Solver) -> Solver:
    """Add a solver to the registry (its name must be new; raises ValueError otherwise)."""
    return _SOLVERS.register(solver)


def get_solver(name: str) -> Solver:
    """The solver called ``name``, or a :class:`SettingsError` listing every valid name."""
    return _SOLVERS.get(name)


def algorithms() -> list[str]:
    """Every name :func:`coopik.solve_ik` accepts: ``hybrid`` (the default), ``lm``, then the population algorithms."""
    return _SOLVERS.names()


def make_solver_settings(algorithm: str, **values: Any) -> Any:
    """Settings of ``algorithm`` (any name of :func:`algorithms`) from keyword values.

    Raises:
        SettingsError: an unknown algorithm or key (the message lists the valid ones), or a
            value the settings class rejects.
    """
    from coopik.optimizers.base import settings_from

    return settings_from(get_solver(algorithm).settings_class, algorithm, values)
