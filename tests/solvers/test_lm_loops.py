"""The compiled drivers of lm: the checked single-point call agrees with the checks in Python."""

from __future__ import annotations

import numpy as np
import pytest

import coopik
from coopik import paper
from coopik.exceptions import InputError
from coopik.solvers import lm_loops
from coopik.solvers.lm_kernels import PLAIN_FIELDS

TARGET = np.array([0.9, 0.3, 0.2])


def _solve(robot, target, relative, x_prev, algorithm="hybrid"):
    return coopik.solve_ik(robot, target, relative, x_prev, algorithm, rng=5)


@pytest.mark.parametrize("algorithm", ["lm", "hybrid"])
def test_arrays_and_lists_give_the_same_answer(youbot_pair, algorithm) -> None:
    # arrays take the compiled checked call, lists the Python checks: one answer
    fast = _solve(youbot_pair, TARGET, np.array(paper.RELATIVE), paper.x0(1), algorithm)
    slow = _solve(youbot_pair, TARGET.tolist(), paper.RELATIVE.tolist(), paper.x0(1).tolist(), algorithm)
    np.testing.assert_array_equal(fast.x, slow.x)
    np.testing.assert_array_equal(fast.errors, slow.errors)
    assert (fast.found, fast.evaluations, fast.phase) == (slow.found, slow.evaluations, slow.phase)
    assert fast.found and fast.errors.max() < 1e-9


# each bad input, and the status the checked call reports for it
STATUSES = {
    "target NaN": lm_loops.BAD_TARGET,
    "relative inf": lm_loops.BAD_RELATIVE,
    "x_prev NaN": lm_loops.BAD_X_PREV,
    "x_prev outside": lm_loops.OUT_OF_BOUNDS,
    "beyond reach": lm_loops.OUT_OF_REACH,
}


def _bad_inputs(robot):
    x_out = paper.x0(1)
    x_out[3] = robot.upper[3] + 0.1
    x_nan = paper.x0(1)
    x_nan[4] = np.nan
    return {
        "target NaN": ((np.array([np.nan, 0.0, 0.3]), np.array(paper.RELATIVE), paper.x0(1)), "target has NaN"),
        "relative inf": ((TARGET, np.array([[0.0, np.inf, 0.0]]), paper.x0(1)), "relative"),
        "x_prev NaN": ((TARGET, np.array(paper.RELATIVE), x_nan), "x_prev has NaN"),
        "x_prev outside": ((TARGET, np.array(paper.RELATIVE), x_out), "x_prev lies outside the bounds"),
        "beyond reach": ((np.array([20.0, 0.0, 0.3]), np.array(paper.RELATIVE), paper.x0(1)), "beyond the"),
    }


@pytest.mark.parametrize("case", list(STATUSES))
def test_a_bad_value_in_plain_arrays_raises_the_python_checks_message(youbot_pair, case) -> None:
    args, message = _bad_inputs(youbot_pair)[case]
    with pytest.raises(InputError, match=message):
        _solve(youbot_pair, *args)


def test_local_checked_reports_each_bad_input_without_solving(youbot_pair) -> None:
    from coopik.solvers.lm import LMSettings, local_kernel

    robot = youbot_pair
    kernel = local_kernel(robot, 1e-9, LMSettings())
    for case, (args, _) in _bad_inputs(robot).items():
        status, _, found, evaluations, *_ = lm_loops.local_checked(
            *args, *robot.tree_arrays, *kernel[:PLAIN_FIELDS], 0, robot.lower, robot.upper, robot.reach()
        )
        assert (status, found, evaluations) == (STATUSES[case], False, 0), case
    status, out, found, evaluations, *_ = lm_loops.local_checked(
        TARGET,
        np.array(paper.RELATIVE),
        paper.x0(1),
        *robot.tree_arrays,
        *kernel[:PLAIN_FIELDS],
        0,
        robot.lower,
        robot.upper,
        robot.reach(),
    )
    assert status == lm_loops.CHECKED and found and evaluations > 0
    D = robot.dof
    np.testing.assert_allclose(robot.positions(out[:D])[0][0], TARGET, atol=1e-9)
    assert out[D:].max() < 1e-9


def test_axis_goals_hold_both_approach_axes_horizontal_and_facing_each_other_along_the_circle(youbot_pair) -> None:
    from coopik.solvers.lm import LMSettings, local_kernel
    from coopik.solvers.lm_loops import local_track

    robot = youbot_pair
    z = np.array([0.0, 0.0, 1.0])  # the youBot's approach axis is its tool frame's z
    kernel = local_kernel(robot, 1e-9, LMSettings())._replace(
        goal_frames=np.array([0, 1], dtype=np.int64), goal_axes=np.array([z, z])
    )
    path = coopik.paths.circular(200)
    facing = paper.RELATIVE[0] / np.linalg.norm(paper.RELATIVE[0])  # from gripper 1 towards gripper 2
    goals = np.broadcast_to(np.array([facing, -facing]), (200, 2, 3))
    targets = np.ascontiguousarray(np.concatenate([path[:, None], path[:, None] + paper.RELATIVE, goals], axis=1))
    X = np.empty((200, robot.dof))
    evaluations, starts = np.zeros(200, dtype=np.int64), np.zeros(200, dtype=np.int64)
    cost = np.zeros(200)
    solved = local_track(targets, paper.x0(1), robot.tree_arrays, kernel, np.arange(200), X, evaluations, starts, cost)
    assert solved == 200
    pos, rot, _ = robot.jacobians(X)
    assert np.linalg.norm(pos - targets[:, :2], axis=2).max() < 1e-9
    axes = rot[:, :, :, 2]
    angle = np.arctan2(np.linalg.norm(np.cross(axes, goals), axis=2), (axes * goals).sum(axis=2))
    assert angle.max() < 1e-9  # [rad]
    assert robot.in_bounds(X).all()


def test_the_clearance_row_is_one_sided_so_a_point_far_from_collision_solves_bit_identically(youbot_pair) -> None:
    # the paper's circle from its part-1 start keeps the two youBots apart (0.04 m at the first
    # point): the row and its Jacobian stay zero, so the steps are those of a solve without it
    target = coopik.paths.circular(200)[0]
    plain = coopik.solve_ik(youbot_pair, target, paper.RELATIVE, paper.PART1_X0, "lm")
    asked = 0.01  # [m]
    guarded = coopik.solve_ik(
        youbot_pair, target, paper.RELATIVE, paper.PART1_X0, "lm", collision=coopik.CollisionSettings(clearance=asked)
    )
    assert guarded.clearance > 3 * asked
    assert plain.found and guarded.found
    np.testing.assert_array_equal(guarded.x, plain.x)
    assert guarded.evaluations == plain.evaluations
