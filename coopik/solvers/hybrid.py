"""``hybrid``: the local solver first, a global population search where it fails (the default).

Per point: ``lm`` from ``x_prev`` with its restarts (near ``x_prev`` first). When no local
start reaches the targets (a joint-limit local minimum, a singularity), a global population
search (``sde`` by default, any population algorithm) minimises the reach-first objective
``sum_k e_k + beta ||x - x_prev|| + delta (P_l + P_u)`` with a small ``beta``, each round's
best candidate is polished by ``lm`` (which also pulls it toward least motion from
``x_prev``, like scipy's ``polish``), round after round until one reaches. Each point records
which phase solved it.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from coopik.exceptions import SettingsError
from coopik.model.collision.model import CollisionArrays
from coopik.optimizers import make_settings, minimize, names
from coopik.optimizers.registry import get
from coopik.problem.goal_objective import GoalProblem
from coopik.problem.paper_objective import CooperativeIKProblem, ProblemSettings
from coopik.solvers import lm_loops
from coopik.solvers.lm import LMSettings, LocalSolver, goal_targets, run_local, warm_point
from coopik.solvers.lm_kernels import LocalKernel
from coopik.solvers.population import PopulationSolver

if TYPE_CHECKING:
    from coopik.model.robot import CooperativeRobot

__all__ = ["HybridSettings", "HybridSolver"]


@dataclass
class HybridSettings(LMSettings):
    """The local solver's settings, and the global search that rescues what it misses."""

    restarts: int = 8  # local starts after the first before the global search runs
    global_algorithm: str = "sde"  # a population algorithm (coopik.optimizers.names())
    global_settings: dict = field(default_factory=dict)  # its settings (population, max_generations, F, CR, ...)
    global_rounds: int = 3  # global searches (each with its own seed) until one polishes to a solution
    global_tolerance: float = 1e-3  # [m] the global search stops once every error is below this; lm takes it from there
    reach_beta: float = 0.01  # weight of the motion in the reach-first objective [1/(m or rad)]

    def validate(self) -> None:
        """Raise :class:`SettingsError` for a value out of range, the global search's included."""
        super().validate()
        if self.global_algorithm not in names():
            raise SettingsError(
                f"'global_algorithm' must be one of {', '.join(names())}, got {self.global_algorithm!r}"
            )
        if not isinstance(self.global_settings, dict):
            raise SettingsError(
                f"'global_settings' must be a mapping of {self.global_algorithm}'s settings, got {self.global_settings!r}"
            )
        make_settings(self.global_algorithm, **self.global_settings)  # unknown keys fail here, naming them
        if isinstance(self.global_rounds, bool) or not isinstance(self.global_rounds, int) or self.global_rounds < 1:
            raise SettingsError(f"'global_rounds' must be an integer >= 1, got {self.global_rounds!r}")
        for name in ("global_tolerance", "reach_beta"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value) or value <= 0:
                raise SettingsError(f"'{name}' must be a finite number > 0, got {value!r}")

    def to_dict(self) -> dict:
        """The settings as a plain dict, ``global_settings`` included."""
        return asdict(self)


class HybridSolver(LocalSolver):
    """``hybrid``: ``lm`` with restarts, then a global search polished by ``lm``."""

    name = "hybrid"
    summary = "lm first; where it fails, a global population search (sde) polished by lm (the default)"
    settings_class = HybridSettings

    def rescue(  # type: ignore[override]  # a solver is always given its own settings_class, HybridSettings here
        self,
        robot: CooperativeRobot,
        x_prev: np.ndarray,
        targets: np.ndarray,
        seed: int,
        kernel: LocalKernel,
        settings: HybridSettings,
    ) -> tuple[np.ndarray, bool, int, int]:
        """The global phase: searches of the reach-first objective, each polished by ``lm``.

        Up to ``global_rounds`` searches, each seeded with ``x_prev`` and polished by ``lm`` (no
        restarts), until one reaches. When the kernel carries axis goals or collision pairs,
        the search's objective holds them too (:class:`~coopik.problem.goal_objective.GoalProblem`, on
        ``targets``' n_ee positions and G weighted directions).

        Returns:
            ``(x, found, evaluations, generations)``; x is the last polished candidate when
            none reached.
        """
        reach_first = ProblemSettings(alpha=1.0, beta=settings.reach_beta, tolerance=settings.global_tolerance)
        n_ee = robot.n_ee
        if kernel.goal_frames.shape[0] > 0 or kernel.pairs.shape[0] > 0:
            collision = CollisionArrays(kernel.obj_ints, kernel.obj_reals, kernel.pairs)
            problem: GoalProblem | CooperativeIKProblem = GoalProblem(
                robot, targets, x_prev, reach_first, kernel.goal_frames, kernel.goal_axes, collision, kernel.clearance
            )
        else:
            problem = CooperativeIKProblem(robot, targets[0], targets[1:n_ee] - targets[0], x_prev, reach_first)
        global_settings = make_settings(settings.global_algorithm, **settings.global_settings)
        polish = kernel._replace(restarts=0)
        rng = np.random.default_rng(seed)
        evaluations = generations = 0
        x, found = x_prev, False
        # the population is drawn in the bounds, and around x_prev over the restart span where there are none
        box = (
            np.where(np.isfinite(robot.lower), robot.lower, x_prev - 0.5 * kernel.span),
            np.where(np.isfinite(robot.upper), robot.upper, x_prev + 0.5 * kernel.span),
        )
        for _ in range(settings.global_rounds):
            res = minimize(
                problem, box, algorithm=settings.global_algorithm, settings=global_settings, rng=rng, x0=x_prev
            )
            x, found, more, _ = run_local(robot, res.x, x_prev, targets, polish, seed)
            evaluations += res.evaluations + more
            generations += res.generations
            if found:
                break
        return x, found, evaluations, generations

    def _warm_up(self, robot) -> None:
        super()._warm_up(robot)
        PopulationSolver(HybridSettings().global_algorithm)._warm_up(robot)

    def _warm_up_goals(self, robot, goals) -> None:
        super()._warm_up_goals(robot, goals)
        PopulationSolver(HybridSettings().global_algorithm)._warm_up_goals(robot, goals)

    def _rescue_entries(self, settings) -> list:
        return [lm_loops.local_run, get(settings.global_algorithm).drive]

    def _warm_up_rescue(self, robot, goals, settings) -> None:
        # the polish (lm from the search's answer) and the run's own search, with the goals' rows if any
        one = None if goals is None else goals.part(0, 1)
        x, p, kernel = warm_point(robot, one)
        run_local(robot, x, x, goal_targets(np.ascontiguousarray(p), one), kernel, 0)
        population = PopulationSolver(settings.global_algorithm)
        population._warm_up(robot)
        if one is not None:
            population._warm_up_goals(robot, one)
