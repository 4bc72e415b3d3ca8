"""Tracking with goals: facing approach axes, a full rotation, an object frame, and no collisions (issue 10)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import coopik
from coopik import paper
from coopik.goals import Orientation, resolve_goals
from coopik.model.collision.reference import coal_distances
from coopik.poses import from_path
from coopik.solvers import lm_loops
from coopik.solvers.lm import LMSettings, goal_kernel, goal_targets, local_kernel

FACING = paper.RELATIVE[0] / np.linalg.norm(paper.RELATIVE[0])  # from gripper 1 towards gripper 2
SHORT = 0.5 * paper.RELATIVE  # the circular task's relative vector shortened to 0.25 m


def _facing() -> list[Orientation]:
    # the youBot's approach axis is its tool frame's z
    return [Orientation(axis="z", direction=tuple(FACING)), Orientation(axis="z", direction=tuple(-FACING))]


def _carry_facing(robot, poses, **options) -> coopik.TrackingResult:
    """A bar held at +-0.25 m on its y axis, both approach axes along that axis towards each other."""
    facing = [
        Orientation(direction=(0.0, -1.0, 0.0), frame="object"),
        Orientation(direction=(0.0, 1.0, 0.0), frame="object"),
    ]
    grasps = [[0.0, 0.25, 0.0], [0.0, -0.25, 0.0]]
    return coopik.track_object(robot, poses, grasps, paper.x0(1), progress=False, orientation=facing, **options)


def test_approach_axes_stay_horizontal_and_facing_each_other_along_the_whole_circle(youbot_pair) -> None:
    result = coopik.track_path(
        youbot_pair, coopik.paths.circular(200), paper.RELATIVE, paper.x0(1), progress=False, orientation=_facing()
    )
    assert result.found.all()
    assert result.errors.max() < 1e-6  # [m]
    assert result.orientation_errors.max() < 1e-6  # [rad]
    _, rot = youbot_pair.placements(result.x)
    np.testing.assert_allclose(rot[:, 0, :, 2], np.broadcast_to(FACING, (200, 3)), atol=1e-6)
    assert np.abs(rot[:, :, 2, 2]).max() < 1e-6  # horizontal


def test_the_short_circle_keeps_the_clearance_by_coal_at_every_point(youbot_pair) -> None:
    robot, path = youbot_pair, coopik.paths.circular(200)
    free = coopik.track_path(robot, path, SHORT, paper.x0(1), progress=False, collision=False)
    model = resolve_goals(robot, None, True).collision
    assert model.clearances(free.x)[0].min() < 0  # without avoidance the bases overlap
    result = coopik.track_path(robot, path, SHORT, paper.x0(1), progress=False, collision={"clearance": 0.02})
    coal = np.array([coal_distances(model.model, model.geometry, model.pairs, robot.to_q(x)).min() for x in result.x])
    assert (coal[result.found] >= 0.02).all()  # [m] the true geometry keeps the clearance
    assert (result.clearance[result.found] >= 0.02).all()
    assert result.found.sum() == 200 and result.errors.max() < 1e-6


def test_a_clearance_no_configuration_keeps_is_reported_not_found(youbot_pair) -> None:
    # grippers 1 cm apart cannot keep 2 cm between their collision boxes
    target = youbot_pair.positions(paper.x0(1))[0, 0] + np.array([0.1, 0.0, 0.0])
    relative = np.array([[0.0, -0.01, 0.0]])
    sol = coopik.solve_ik(youbot_pair, target, relative, paper.x0(1), "lm", collision={"clearance": 0.02})
    assert not sol.found and sol.clearance < 0.02
    plain = coopik.solve_ik(youbot_pair, target, relative, paper.x0(1), "lm", collision=False)
    assert plain.found and plain.clearance is None
    default = coopik.solve_ik(youbot_pair, target, relative, paper.x0(1), "lm")  # on by default for lm
    assert not default.found and default.clearance < 0.02


def test_a_full_gripper_rotation_is_reached_exactly(youbot_pair) -> None:
    robot, x = youbot_pair, paper.x0(1)
    pos, rot = robot.placements(x)
    target = pin.exp3(np.array([0.0, 0.0, 0.5])) @ rot[0, 0]  # turned 0.5 rad about the vertical
    sol = coopik.solve_ik(
        robot,
        pos[0, 0] + [0.05, 0.02, -0.03],
        paper.RELATIVE,
        x,
        "lm",
        orientation=[Orientation(rotation=target), None],
    )
    assert sol.found and sol.errors.max() < 1e-9
    assert sol.orientation_errors[0] < 1e-9 and np.isnan(sol.orientation_errors[1])
    np.testing.assert_allclose(robot.placements(sol.x)[1][0, 0], target, atol=1e-9)


def test_grippers_facing_along_the_object_y_axis_turn_with_the_rose_bar(free_heading_pair) -> None:
    # the tangent turns three times: only bases whose heading is unbounded follow it without a jump,
    # and at 60 points the bases swing 0.2-0.35 m per point round the petals' tips (120: 0.2 at most)
    poses = from_path(coopik.paths.rose(120), yaw="tangent")
    result = _carry_facing(free_heading_pair, poses)
    assert result.found.all() and result.orientation_errors.max() < 1e-9
    _, rot = free_heading_pair.placements(result.x)
    np.testing.assert_allclose(rot[:, 1, :, 2], poses.rotations[:, :, 1], atol=1e-9)


def test_the_kernel_rows_of_axis_goals_and_the_clearance_agree_with_pinocchio(youbot_pair) -> None:
    robot = coopik.CooperativeRobot.youbots(backend="pinocchio")  # the reference kinematics
    goals = resolve_goals(
        youbot_pair, [Orientation(axis="x", direction=(0, 0, 1)), Orientation(axis="y", direction=(1, 0, 0))], True
    )
    kernel = goal_kernel(local_kernel(youbot_pair, 1e-9, LMSettings()), goals)
    x = paper.x0(2) + np.random.default_rng(0).normal(scale=0.2, size=youbot_pair.dof)
    x = np.clip(x, youbot_pair.lower, youbot_pair.upper)
    x[9] = x[1] - 0.3  # the second base 0.3 m beside the first: their 0.38 m wide boxes overlap
    targets = goal_targets(youbot_pair.positions(paper.x0(1))[0], goals)
    tree = youbot_pair.tree_arrays
    _, buffers, rt, Jt = lm_loops._workspace(tree, robot.dof, targets.shape[0], x, kernel)
    lm_loops.local_residual(x, targets, tree, buffers, rt, Jt, kernel)
    pos, rot, jac = robot.jacobians(x)
    for g, (e, axis) in enumerate(zip(goals.frames, goals.axes)):
        rows = slice(3 * (2 + g), 3 * (3 + g))
        np.testing.assert_allclose(rt[rows], targets[2 + g] - rot[0, e] @ axis, atol=1e-12)
        # d(R a)/dx_j = w_j x (R a), w_j the frame's angular Jacobian column (Pinocchio's)
        expected = np.cross(jac[0, e, 3:].T, rot[0, e] @ axis).T
        np.testing.assert_allclose(Jt[rows], expected, atol=1e-9)
    clearance, _, gradient = goals.collision.clearance_gradients(x)
    assert clearance[0] < 0 and rt[-1] == pytest.approx(kernel.clearance - clearance[0], abs=1e-12)
    np.testing.assert_allclose(Jt[-1], gradient[0], atol=1e-12)


@pytest.mark.parametrize(
    ("weight", "tolerance", "orientation_tolerance"),
    [(1.0, 1e-3, 1e-8), (0.05, 1e-3, None), (20.0, 1e-9, None), (1.0, 1e-9, 1e-4)],
)
def test_lm_meets_the_angle_tolerance_whatever_the_weight_and_the_position_tolerance(
    youbot_pair, weight, tolerance, orientation_tolerance
) -> None:
    objective = coopik.ProblemSettings(tolerance=tolerance, orientation_tolerance=orientation_tolerance)
    targets = [
        Orientation(direction=tuple(FACING), weight=weight),
        Orientation(direction=tuple(-FACING), weight=weight),
    ]
    result = coopik.track_path(
        youbot_pair,
        coopik.paths.circular(30),
        paper.RELATIVE,
        paper.x0(1),
        "lm",
        progress=False,
        objective=objective,
        orientation=targets,
    )
    assert result.found.all()
    assert result.orientation_errors.max() < objective.angle_tolerance


def test_a_bar_carried_along_the_sinusoid_with_facing_grippers_and_no_collisions(youbot_pair) -> None:
    # examples/tasks/carry_bar.yaml, from Python
    poses = from_path(coopik.paths.sinusoidal(200), yaw="tangent")
    result = _carry_facing(youbot_pair, poses, collision={"clearance": 0.02})
    assert result.found.all() and result.errors.max() < 1e-9 and result.orientation_errors.max() < 1e-9
    assert result.clearance.min() >= 0.02
    assert result.max_step[1:].max() < 0.2  # no jump along the way: the sinusoid's tangent never turns round
