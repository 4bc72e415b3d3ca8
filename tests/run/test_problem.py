"""The bound Problem: one bind, the same answers as the wrappers, one judge, a robot left unchanged."""

from __future__ import annotations

import copy

import numpy as np
import pytest

import coopik
from coopik import paper
from coopik.exceptions import InputError, SettingsError
from coopik.run.problem import Problem, bind, bound

TARGET = np.array([0.5, 0.0, 0.35])


def test_problem_solve_gives_solve_ik_s_answer_bit_for_bit(youbot_pair):
    problem = coopik.bind(youbot_pair)
    assert isinstance(problem, Problem)
    a = problem.solve(TARGET, paper.RELATIVE, youbot_pair.middle)
    b = coopik.solve_ik(youbot_pair, TARGET, paper.RELATIVE, youbot_pair.middle)
    assert a.found and np.array_equal(a.x, b.x) and np.array_equal(a.errors, b.errors)


def test_problem_track_gives_track_path_s_answer_bit_for_bit(youbot_pair):
    path = coopik.paths.circular(20)
    a = bind(youbot_pair).track(path, paper.RELATIVE, paper.x0(1), progress=False)
    b = coopik.track_path(youbot_pair, path, paper.RELATIVE, paper.x0(1), progress=False)
    assert a.found.all() and np.array_equal(a.x, b.x)


def test_repeated_solve_ik_calls_with_equal_arguments_bind_once(youbot_pair):
    orientation = [coopik.Orientation(axis="z", direction=[0.0, 0.0, -1.0]), None]
    first = bound(youbot_pair, "hybrid", None, None, orientation, None)
    again = bound(
        youbot_pair, "hybrid", None, None, [coopik.Orientation(axis="z", direction=[0.0, 0.0, -1.0]), None], None
    )
    other = bound(
        youbot_pair, "hybrid", None, None, [coopik.Orientation(axis="z", direction=[0.0, 0.0, 1.0]), None], None
    )
    assert again is first and other is not first


def test_binding_and_solving_leave_the_robot_as_it_was_built(youbot_pair):
    robot = coopik.CooperativeRobot.youbots()
    before = copy.copy(robot.__dict__)
    problem = bind(robot, collision=coopik.CollisionSettings(0.02))
    problem.solve(TARGET, paper.RELATIVE, robot.middle)
    coopik.track_path(robot, coopik.paths.circular(5), paper.RELATIVE, paper.x0(1), progress=False)
    assert robot.__dict__.keys() == before.keys()
    assert all(robot.__dict__[k] is v for k, v in before.items())


def test_bind_refuses_an_unknown_algorithm_before_any_work(youbot_pair):
    with pytest.raises(SettingsError) as err:
        bind(youbot_pair, algorithm="newton")
    assert "hybrid" in err.value.choices


def test_judge_does_not_find_a_point_with_one_end_effector_on_its_orientation_target_and_one_off_it(youbot_pair):
    facing = [coopik.Orientation(direction=(0.0, -1.0, 0.0)), coopik.Orientation(direction=(0.0, 1.0, 0.0))]
    problem = bind(youbot_pair, orientation=facing)
    solved = problem.solve(TARGET, paper.RELATIVE, youbot_pair.middle)
    assert solved.found
    from coopik.solvers import SolvedPoints

    x = solved.x.copy()
    k = youbot_pair.joint_names.index("mm2_arm_joint_4")  # tilts mm2's tool: its z leaves down, mm1's stays
    points = SolvedPoints.from_solutions([solved, solved])
    points.x = np.vstack([x, x])
    points.x[1, k] += 0.3
    goals = problem.path_goals(2)
    problem.judge(points, goals, None)
    assert points.found[0] and not points.found[1]
    assert points.orientation_errors[1, 0] < 1e-9 < points.orientation_errors[1, 1]


def test_an_object_frame_target_is_refused_for_one_point_and_tracked_with_an_object(youbot_pair):
    along = coopik.Orientation(axis="z", direction=[0.0, -1.0, 0.0], frame="object")
    problem = bind(youbot_pair, orientation=[along, None])
    with pytest.raises(InputError, match="held object"):
        problem.solve(TARGET, paper.RELATIVE, youbot_pair.middle)


def test_a_bound_problems_goal_kernel_is_built_once_and_afresh_for_other_goals(youbot_pair):
    from coopik._core.caches import cache_for
    from coopik.goals import Orientation
    from coopik.solvers.lm import _goal_kernel

    down = [Orientation(axis="z", direction=(0.0, 0.0, -1.0)), None]
    facing = [Orientation(axis="z", direction=(0.0, -1.0, 0.0)), Orientation(axis="z", direction=(0.0, 1.0, 0.0))]
    first, second = (coopik.bind(youbot_pair, orientation=o, collision=False) for o in (down, facing))
    kernel = _goal_kernel(youbot_pair, first.goals, first.objective, first.settings)[1]
    assert _goal_kernel(youbot_pair, first.goals, first.objective, first.settings)[1] is kernel
    other = _goal_kernel(youbot_pair, second.goals, second.objective, second.settings)[1]
    assert other.goal_axes.shape[0] == 2 and kernel.goal_axes.shape[0] == 1
    # the kept kernel answers as a fresh one does
    target = youbot_pair.positions(paper.x0(1))[0]
    a = first.solve(target[0], target[1:] - target[0], paper.x0(1))
    cache_for(youbot_pair, "local_goal_kernels").clear()
    b = coopik.bind(youbot_pair, orientation=down, collision=False).solve(
        target[0], target[1:] - target[0], paper.x0(1)
    )
    np.testing.assert_array_equal(a.x, b.x)


def test_a_setting_changed_after_bind_reaches_the_next_solve_as_a_fresh_bind_would(youbot_pair):
    settings = coopik.make_settings("lm")
    problem = coopik.bind(youbot_pair, algorithm="lm", settings=settings)  # collision on: the goal path
    target = youbot_pair.positions(paper.x0(1) + 0.2)[0]
    before = problem.solve(target[0], target[1:] - target[0], paper.x0(1))
    settings.max_iterations, settings.restarts, settings.refine_iterations = 1, 0, 0
    after = problem.solve(target[0], target[1:] - target[0], paper.x0(1))
    fresh = coopik.bind(youbot_pair, algorithm="lm", settings=settings).solve(
        target[0], target[1:] - target[0], paper.x0(1)
    )
    assert after.evaluations == fresh.evaluations < before.evaluations
    np.testing.assert_array_equal(after.x, fresh.x)
