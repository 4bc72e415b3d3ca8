"""lm's and hybrid's per-point times: each point's own, measured in the compiled loop, adding up to the solve."""

from __future__ import annotations

import time

import numpy as np
import pytest

import coopik
from coopik import paper
from coopik.problem.paper_objective import ProblemSettings
from coopik.solvers import get_solver
from coopik.solvers.lm import LMSettings, local_kernel
from coopik.solvers.lm_loops import local_track, specialised

POINTS = 200


def _tracked(robot, algorithm: str):
    """(SolvedPoints, wall time [s]) of the run of ``solver.track`` on the circle that was disturbed least."""
    solver = get_solver(algorithm)
    settings = solver.check_settings(None)
    solver.warm_up(robot)
    path, seeds = coopik.paths.circular(POINTS), solver.point_seeds(0, POINTS)
    runs = []
    for _ in range(5):  # the machine is shared: the quickest run is the one least disturbed
        begin = time.perf_counter()
        solved = solver.track(
            robot, path, np.array(paper.RELATIVE), paper.x0(1), ProblemSettings(tolerance=1e-9), settings, seeds
        )
        runs.append((time.perf_counter() - begin, solved))
    wall, solved = min(runs, key=lambda run: run[0])
    assert solved.found.all()
    return solved, wall


@pytest.mark.parametrize("algorithm", ["hybrid", "lm"])
def test_the_point_times_add_up_to_the_measured_solve_time(youbot_pair, algorithm):
    solved, wall = _tracked(youbot_pair, algorithm)
    assert 0.95 * wall <= solved.time.sum() <= wall


def test_points_with_the_same_evaluations_have_their_own_times(youbot_pair):
    # a call's time shared out by evaluations gives every point with the same count one value
    solved, _ = _tracked(youbot_pair, "hybrid")
    count = np.bincount(solved.evaluations).argmax()
    same = solved.time[solved.evaluations == count]
    assert same.size > POINTS // 2
    assert np.unique(same).size >= 20, np.unique(same).size
    assert (solved.time > 0).all()


def test_the_compiled_loop_counts_each_points_cycles(youbot_pair):
    robot = youbot_pair
    kernel = specialised(local_kernel(robot, 1e-9, LMSettings()))
    path = coopik.paths.circular(POINTS)
    targets = np.ascontiguousarray(np.stack([path, path + paper.RELATIVE[0]], axis=1))
    X = np.empty((POINTS, robot.dof))
    evaluations, starts = np.zeros(POINTS, dtype=np.int64), np.zeros(POINTS, dtype=np.int64)
    cost = np.zeros(POINTS)
    seeds = np.arange(POINTS)
    assert local_track(targets, paper.x0(1), robot.tree_arrays, kernel, seeds, X, evaluations, starts, cost) == POINTS
    assert (cost > 0).all()
    # the first point, from the paper's x0, takes more iterations than a warm one: more cycles
    assert evaluations[0] > np.median(evaluations) and cost[0] > np.median(cost)


_FIRST_CHUNK_SCRIPT = """
import coopik
from coopik import paper
from coopik.run import tracker
from coopik.solvers.lm_loops import local_run, local_track

def compiled():
    return len(local_track.signatures) + len(local_run.signatures)

warm_up, after = tracker.warm_up, []
def recording(*args, **kwargs):
    warm_up(*args, **kwargs)
    after.append(compiled())
tracker.warm_up = recording
robot = coopik.CooperativeRobot.youbots()
coopik.track_path(robot, coopik.paths.circular(20), paper.RELATIVE, paper.x0(1), {algorithm!r}, collision=True)
print(after[0], compiled())
"""


@pytest.mark.parametrize("algorithm", ["hybrid", "lm"])
def test_a_run_with_goals_compiles_its_drivers_before_the_first_timed_point(algorithm):
    # a fresh process: the drivers the goal rows specialise are loaded in the warm-up, not in
    # the first chunk, whose points would otherwise each carry a share of that loading
    import subprocess
    import sys

    out = subprocess.run(
        [sys.executable, "-c", _FIRST_CHUNK_SCRIPT.format(algorithm=algorithm)],
        capture_output=True,
        text=True,
        check=True,
        timeout=300,
    ).stdout.split()
    warmed, used = map(int, out[-2:])
    assert warmed == used
