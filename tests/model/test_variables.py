"""Tests of coopik.model.variables: the decision vector's layout, names, bounds, and x <-> q."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from model_support import ARM_URDF, DATA
from model_support import write as _write

import coopik
from coopik.exceptions import BoundsError, JointNotFound
from coopik.model.variables import DecisionVariables, is_finite_limit


def test_to_q_from_q_round_trip_on_the_youbots(youbot_pair):
    X = youbot_pair.sample(50, np.random.default_rng(3))
    for x in X:
        q = youbot_pair.to_q(x)
        assert q.shape == (youbot_pair.model.nq,)
        np.testing.assert_allclose(youbot_pair.from_q(q), x, atol=1e-12)
    # every youBot joint is bounded and 1-DOF: q is x itself
    np.testing.assert_allclose(youbot_pair.to_q(X[0]), X[0], atol=1e-15)


def test_bounds_argument_gives_the_continuous_joint_its_range(tmp_path):
    path = _write(tmp_path, "arm.urdf", ARM_URDF)
    robot = coopik.CooperativeRobot.from_file(path, ["tip"], bounds={"spin": (-2.5, 2.5)})
    assert robot.joint_names == ["spin", "elbow"]
    lower, upper = robot.bounds
    np.testing.assert_allclose(lower, [-2.5, -1.0])
    np.testing.assert_allclose(upper, [2.5, 1.0])
    # a continuous joint is one angle in x, cos/sin in q, and the round trip holds
    assert robot.model.nq == 3 and robot.dof == 2
    for x in robot.sample(20, 0):
        q = robot.to_q(x)
        np.testing.assert_allclose(q[:2], [math.cos(x[0]), math.sin(x[0])], atol=1e-15)
        np.testing.assert_allclose(robot.from_q(q), x, atol=1e-12)
    # and the kinematics follows the URDF: spin about z, elbow about y, tool 0.3 m along x
    x = np.array([0.7, 0.4])
    expected = [0.3 * math.cos(0.4) * math.cos(0.7), 0.3 * math.cos(0.4) * math.sin(0.7), 0.3 - 0.3 * math.sin(0.4)]
    np.testing.assert_allclose(robot.positions(x)[0, 0], expected, atol=1e-12)


def test_bounds_for_a_joint_the_model_does_not_have_raise_joint_not_found(tmp_path):
    path = _write(tmp_path, "arm.urdf", ARM_URDF)
    with pytest.raises(JointNotFound) as err:
        coopik.CooperativeRobot.from_file(path, ["tip"], bounds={"spin": (-3, 3), "wrist": (0, 1)})
    assert "wrist" in str(err.value) and "spin" in str(err.value)  # names it and lists the valid ones


@pytest.mark.parametrize("value", [(1.0, -1.0), (0.0, math.inf), "ab", (1.0, 2.0, 3.0)])
def test_malformed_bounds_raise_bounds_error_naming_the_joint(tmp_path, value):
    path = _write(tmp_path, "arm.urdf", ARM_URDF)
    with pytest.raises(BoundsError, match="spin"):
        coopik.CooperativeRobot.from_file(path, ["tip"], bounds={"spin": value})


def test_a_planar_and_a_floating_base_map_x_y_theta_and_roll_pitch_yaw_to_q():
    for name, kind, width in (("planar_base_arm.urdf", "planar", 3), ("floating_base_arm.urdf", "floating", 6)):
        model = pin.buildModelFromUrdf(str(DATA / name))
        variables = DecisionVariables(model, {})
        assert variables.layout[0].how == kind and variables.dof == model.nv
        coordinates = ("x", "y", "theta") if kind == "planar" else ("x", "y", "z", "roll", "pitch", "yaw")
        assert variables.names[:width] == [f"base_planar:{k}" for k in coordinates]
        rng = np.random.default_rng(4)
        for _ in range(10):
            x = rng.uniform(-1.0, 1.0, variables.dof)
            np.testing.assert_allclose(variables.from_q(variables.to_q(x)), x, atol=1e-12)
            # the tangent map turns a change of x into Pinocchio's v
            dx = 1e-7 * rng.standard_normal(variables.dof)
            v = pin.difference(model, variables.to_q(x), variables.to_q(x + dx))
            np.testing.assert_allclose(v, variables.tangent_map(x) @ dx, atol=1e-12)
        assert not variables.angular[:2].any()


def test_pinocchio_stores_no_limit_as_a_huge_number_which_is_no_limit():
    assert is_finite_limit(1.5) and is_finite_limit(-3.0)
    assert not is_finite_limit(np.inf) and not is_finite_limit(-1.7976931348623157e308)
    assert not is_finite_limit(float("nan"))


def test_a_revolute_joint_without_limits_in_the_model_is_a_bounds_error_naming_it():
    model = pin.Model()
    j = model.addJoint(0, pin.JointModelRZ(), pin.SE3.Identity(), "hinge")
    model.lowerPositionLimit[:] = -np.inf
    model.upperPositionLimit[:] = np.inf
    model.addFrame(pin.Frame("tip", j, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    with pytest.raises(BoundsError, match="hinge"):
        coopik.CooperativeRobot(model, ["tip"])
    robot = coopik.CooperativeRobot(model, ["tip"], bounds={"hinge": (-1.0, 2.0)})
    np.testing.assert_array_equal(robot.bounds[0], [-1.0])
    assert math.isclose(robot.bounds[1][0], 2.0)
