"""Planning a path's motion past the branch that point-by-point tracking commits to.

Point-by-point tracking solves each point with the least motion from the previous one, so the
branch it starts on (a base heading, an elbow up or down, a wrist turn) is fixed by its first
point. When that branch runs into a joint limit later, the next point is reachable only by a
jump. A different first point often avoids it: a heading started at the other end of its range
leaves the room the turn needs, an arm joint can take part of it. :func:`replan_start` solves
the first point again from :data:`STARTS` starts drawn uniformly in the bounds (seeded from the
run's seed, so a run is reproducible), tracks the path from each until its first jump, and
returns the motion that runs longest without one.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import fields
from typing import TYPE_CHECKING, Any

import numpy as np

from coopik.solvers import SolvedPoints

if TYPE_CHECKING:
    from coopik.run.problem import Problem
    from coopik.run.tracker import PathInputs

__all__ = ["STARTS", "replan_start", "concat_points"]

STARTS = 16  # starts tried for the first point when tracking jumps
_CHUNK = 64  # points tracked from a start before its first jump is looked for


def concat_points(pieces: list[SolvedPoints], stop: int | None = None) -> SolvedPoints:
    """The points of consecutive ``pieces`` as one :class:`SolvedPoints`, cut after ``stop`` points."""
    values: dict[str, Any] = {}
    for f in fields(SolvedPoints):
        parts = [getattr(p, f.name) for p in pieces]
        values[f.name] = None if any(v is None for v in parts) else np.concatenate(parts)[:stop]
    return SolvedPoints(**values)


def _start_box(problem: Problem, x0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where starts are drawn: the bounds, and around x0 (±π, ±1 m) for a variable without them."""
    lower, upper = problem.robot.bounds
    span = np.where(problem.robot.angular, np.pi, 1.0)
    return np.where(np.isfinite(lower), lower, x0 - span), np.where(np.isfinite(upper), upper, x0 + span)


def replan_start(
    problem: Problem,
    inputs: PathInputs,
    jump: int,
    solve: Callable[..., SolvedPoints],
    starts: int = STARTS,
) -> SolvedPoints | None:
    """The motion from another first point that runs past point ``jump`` (the greedy one's first jump).

    Args:
        problem: the bound problem (a compiled solver, continuity judged).
        inputs: the path's checked inputs.
        jump: the first point that point-by-point tracking reaches only by a jump.
        solve: ``solve(problem, inputs, start, stop, x_prev, before)``, the tracker's chunk solve.
        starts: how many first points to try.

    Returns:
        The points before the first jump of the best start (all M points if one has none), its
        first point's motion measured from x0; None when no start gets past ``jump``.
    """
    M = inputs.path.shape[0]
    lower, upper = problem.robot.bounds
    box_lo, box_hi = _start_box(problem, inputs.x0)
    rng = np.random.default_rng([inputs.seed, 0x5EED])
    best, best_reach = None, jump
    for _ in range(starts):
        start = rng.uniform(box_lo, box_hi)
        first = solve(problem, inputs, 0, 1, start, None)
        if not first.found[0]:
            continue
        pieces, k, reach = [first], 1, M
        while k < M:
            stop = min(M, k + _CHUNK * len(pieces))
            part = solve(problem, inputs, k, stop, np.clip(pieces[-1].x[-1], lower, upper), pieces[-1].x[-1])
            pieces.append(part)
            jumped = np.flatnonzero(part.jump_joint >= 0)  # type: ignore[operator]  # the planner's solve judges every point
            if jumped.size:
                reach = k + int(jumped[0])
                break
            k = stop
        if reach > best_reach:
            best, best_reach = concat_points(pieces, reach), reach
            if reach == M:
                break
    if best is None:
        return None
    step = np.abs(best.x[0] - inputs.x0)  # the first point moves from x0, not from the start it was solved from
    best.motion[0], best.max_step[0] = float(np.linalg.norm(step)), float(step.max())
    return best
