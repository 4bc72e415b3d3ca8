"""The exchange between ``bench_peers.py`` and a peer that runs in its own virtual environment.

A peer whose package pins other versions than the project (PlaCo pins an older Pinocchio) runs
in a process of its own venv's Python, as ``python WORKER.py REQUEST.npz RESPONSE.npz``. This
module is the part every worker shares; it needs NumPy only (never coopik, which is not
installed there).

The request (written by ``bench_peers.py``) holds the model and the jobs:

* ``urdf_path``: the URDF coopik expanded from its xacro, ``joints`` (D,) the decision
  variables' joint names in coopik's order, ``frames`` the end-effector frames, ``lower`` and
  ``upper`` (D,) coopik's bounds;
* ``jobs``: the job names; for job ``j``: ``targets_j`` (M, n_ee, 3) [m], ``start_j`` (D,),
  ``warm_j`` (point k starts from point k-1's answer clipped into the bounds, else every point
  from ``start_j``), ``tolerance_j`` [m], ``max_iterations_j`` and ``passes_j`` (how many times
  the whole job is solved, every pass the same way).

The response holds, for job ``j``: ``x_j`` (M, D) the last pass's answers, ``times_j``
(passes, M) the wall time of each point's solve in each pass [s], measured here with
``time.perf_counter``, and ``iterations_j`` (M,) the solver iterations each took in the last pass; ``fk_start`` (n_ee, 3), the peer's own forward kinematics of
the first job's start (``bench_peers.py`` checks that the peer's model is coopik's), and
``versions``.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

WARM_UP_POINTS = 5  # the first job's first points are solved once, untimed, before any timing

Job = tuple[np.ndarray, np.ndarray, bool, float, int, int]  # targets, start, warm, tolerance, max iterations, passes


@dataclass
class Request:
    """What ``bench_peers.py`` asks of a worker.

    Attributes:
        urdf_path: The expanded URDF of the robots.
        joints: The decision variables' joint names, in coopik's order (D,).
        frames: The end-effector frame names (n_ee,).
        lower: coopik's lower bounds (D,).
        upper: coopik's upper bounds (D,).
        jobs: Job name -> (targets (M, n_ee, 3), start (D,), warm, tolerance [m], max iterations,
            passes).
    """

    urdf_path: str
    joints: list[str]
    frames: list[str]
    lower: np.ndarray
    upper: np.ndarray
    jobs: dict[str, Job]


class PairSolver(Protocol):
    """One peer's IK on the whole model (every end-effector in one problem)."""

    def positions(self, x: np.ndarray) -> np.ndarray:
        """The end-effectors' positions (n_ee, 3) at ``x`` (D,), by the peer's own kinematics."""

    def solve(
        self, targets: np.ndarray, x_start: np.ndarray, tolerance: float, max_iterations: int
    ) -> tuple[np.ndarray, int]:
        """Solve one point from ``x_start``: (x (D,), iterations)."""


def write_request(path: str, request: Request) -> None:
    """Save ``request`` as ``path`` (.npz)."""
    arrays: dict[str, np.ndarray] = {
        "urdf_path": np.array(request.urdf_path),
        "joints": np.array(request.joints),
        "frames": np.array(request.frames),
        "lower": request.lower,
        "upper": request.upper,
        "jobs": np.array(list(request.jobs)),
    }
    for j, (targets, start, warm, tolerance, max_iterations, passes) in enumerate(request.jobs.values()):
        arrays[f"targets_{j}"] = np.asarray(targets, dtype=float)
        arrays[f"start_{j}"] = np.asarray(start, dtype=float)
        arrays[f"warm_{j}"] = np.array(bool(warm))
        arrays[f"tolerance_{j}"] = np.array(float(tolerance))
        arrays[f"max_iterations_{j}"] = np.array(int(max_iterations))
        arrays[f"passes_{j}"] = np.array(int(passes))
    np.savez(path, **arrays)  # type: ignore[arg-type]


def read_request(path: str) -> Request:
    """Load a request saved by :func:`write_request`."""
    with np.load(path) as f:
        jobs = {
            str(name): (
                f[f"targets_{j}"],
                f[f"start_{j}"],
                bool(f[f"warm_{j}"]),
                float(f[f"tolerance_{j}"]),
                int(f[f"max_iterations_{j}"]),
                int(f[f"passes_{j}"]),
            )
            for j, name in enumerate(f["jobs"])
        }
        return Request(
            str(f["urdf_path"]),
            [str(n) for n in f["joints"]],
            [str(n) for n in f["frames"]],
            f["lower"],
            f["upper"],
            jobs,
        )


def run_job(solver: PairSolver, request: Request, job: Job) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Solve one job's points one by one, timing each, ``passes`` times.

    Returns:
        The last pass's answers (M, D), the times (passes, M) [s] and the last pass's iterations (M,).
    """
    targets, start, warm, tolerance, max_iterations, passes = job
    M = len(targets)
    X, times, iterations = np.empty((M, start.size)), np.empty((passes, M)), np.zeros(M, int)
    for r in range(passes):
        x_start = start
        for k, target in enumerate(targets):
            t0 = time.perf_counter()
            X[k], iterations[k] = solver.solve(target, x_start, tolerance, max_iterations)
            times[r, k] = time.perf_counter() - t0
            if warm:  # as bench_peers.run_points: the next start is this answer, clipped into the bounds
                x_start = np.clip(X[k], request.lower, request.upper)
    return X, times, iterations


def main(make_solver: Callable[[Request], PairSolver], versions: Callable[[], str]) -> int:
    """A worker's entry point: ``python WORKER.py REQUEST.npz RESPONSE.npz``.

    Args:
        make_solver: Builds the peer's solver for the request's model.
        versions: The peer's package versions, one string.

    Returns:
        The exit status (0).
    """
    request_path, response_path = sys.argv[1:3]
    request = read_request(request_path)
    solver = make_solver(request)
    jobs = list(request.jobs.values())
    targets, start, _, tolerance, max_iterations, _ = jobs[0]
    warm_up = (targets[:WARM_UP_POINTS], start, True, tolerance, max_iterations, 1)
    run_job(solver, request, warm_up)  # untimed: first calls, allocations, caches
    out: dict[str, np.ndarray] = {"versions": np.array(versions()), "fk_start": solver.positions(start)}
    for j, job in enumerate(jobs):
        out[f"x_{j}"], out[f"times_{j}"], out[f"iterations_{j}"] = run_job(solver, request, job)
    np.savez(response_path, **out)  # type: ignore[arg-type]
    return 0
