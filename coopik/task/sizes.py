"""The size of a task's run against the memory available: refused before any array is allocated."""

from __future__ import annotations

from typing import Any

from coopik._core import memory
from coopik._core.memory import bytes_text
from coopik.exceptions import CoopikError, SettingsError
from coopik.task.errors import Loc

__all__ = ["run_bytes_per_point", "run_size_problem"]


def run_bytes_per_point(dof: int, n_ee: int) -> int:
    """Memory a tracked run keeps per path point [bytes] (an estimate; about 750 for the youBot pair).

    x, errors, positions and seven per-point values (twice: a chunk's append copies them), the
    path, the targets and the point's seed, and the point's share of summary.json's text.
    """
    return 16 * (dof + 4 * n_ee + 7) + 8 * (3 * n_ee + 4) + 256


def run_size_problem(task, robot) -> tuple[Loc, str] | None:
    """Why a run of ``task`` on ``robot`` cannot fit in the memory available, or None when it can.

    Per point a tracked run keeps about :func:`run_bytes_per_point` bytes. A path whose size
    only its points tell (a CSV file without ``points``) is bounded by
    :data:`coopik.paths.MAX_POINTS` as it is read.

    Returns:
        ``(location, message)``: at ``task.path.points`` for too many points, at
        ``solver.settings`` for a population too large.
    """
    count = task.path_spec.point_count()
    if count is not None:
        need = count * run_bytes_per_point(robot.dof, robot.n_ee)
        # through the package, so that a test can stand in for the system's answer
        if need >= 2**26 and (available := memory.available_memory()) is not None and need > available:
            return (
                ("task", "path", "points"),
                f"a run of {count} points for {robot.dof} variables and {robot.n_ee} end-effectors needs about "
                f"{bytes_text(need)} of memory, more than the {bytes_text(available)} available; "
                "track fewer points",
            )
    population = _population_settings(task.solver)
    if population is not None:
        from coopik.optimizers.base import check_memory

        try:
            check_memory(*population, robot.dof)
        except SettingsError as err:
            return ("solver", "settings"), str(err)
    return None


def _population_settings(solver) -> tuple[Any, Any] | None:
    """``(optimizer, settings)`` of the population search the task's solver runs, or None.

    Settings that do not validate are left for the solver to report (with their field).
    """
    from coopik.optimizers import get, make_settings, names

    algorithm, values = solver.algorithm, dict(solver.settings)
    if algorithm not in names():
        if algorithm != "hybrid" or not isinstance(values.get("global_settings", {}), dict):
            return None
        algorithm, values = values.get("global_algorithm", "sde"), values.get("global_settings", {})
    try:
        return get(algorithm), make_settings(algorithm, **values)
    except (CoopikError, TypeError, ValueError):
        return None
