"""Tests of coopik.model.kinematics: the compiled batched FK held against Pinocchio.

The reference is ``PinocchioFK(robot.model, robot.frame_ids, robot.to_q)``, i.e. Pinocchio's
own ``framesForwardKinematics`` one configuration at a time.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import coopik
from coopik.exceptions import ModelError
from coopik.model.kinematics import PinocchioFK
from coopik.model.kinematics.tree import PRISMATIC, REVOLUTE, REVOLUTE_X, REVOLUTE_Y, REVOLUTE_Z

DATA = Path(__file__).resolve().parents[2] / "data"
GENERAL = DATA / "general_joints.urdf"  # every 1-DOF kind: unaligned revolute and prismatic, x, y, -z axes; two frames
PLANAR = DATA / "planar_base_arm.urdf"  # a planar base under a one-joint arm
FLOATING = DATA / "floating_base_arm.urdf"  # the same arm on a floating base
CONTINUOUS = DATA / "continuous_unaligned.urdf"  # GENERAL with r_unaligned continuous (no limits)

TOL = 1e-12  # [m] and rotation entries


def _assert_matches_pinocchio(robot: coopik.CooperativeRobot, n: int = 300, seed: int = 0) -> None:
    assert robot.backend == "compiled"
    X = robot.sample(n, np.random.default_rng(seed))
    ref = PinocchioFK(robot.model, robot.frame_ids, robot.to_q)
    P, R = robot.placements(X)
    P_ref, R_ref = ref.placements(X)
    assert P.shape == (n, robot.n_ee, 3) and R.shape == (n, robot.n_ee, 3, 3)
    assert np.abs(P - P_ref).max() < TOL
    assert np.abs(R - R_ref).max() < TOL
    assert np.abs(robot.positions(X) - P_ref).max() < TOL


def _silently(load):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load()


@pytest.fixture(scope="module")
def tiago_dual():
    return _silently(
        lambda: coopik.CooperativeRobot.from_example_robot_data(
            "tiago_dual", ["arm_left_tool_link", "arm_right_tool_link"]
        )
    )


PR2_CONTINUOUS = ("l_forearm_roll_joint", "l_wrist_roll_joint", "r_forearm_roll_joint", "r_wrist_roll_joint")


@pytest.fixture(scope="module")
def pr2():
    # a two-armed robot whose roll joints are continuous: they need bounds=
    return _silently(
        lambda: coopik.CooperativeRobot.from_example_robot_data(
            "pr2", ["l_gripper_tool_frame", "r_gripper_tool_frame"], bounds={n: (-3.0, 3.0) for n in PR2_CONTINUOUS}
        )
    )


# ---- example models ----------------------------------------------------------------------------


def test_compiled_fk_matches_pinocchio_on_the_youbot_pair(youbot_pair):
    _assert_matches_pinocchio(youbot_pair, n=500)


def test_compiled_fk_matches_pinocchio_on_tiago_dual(tiago_dual):
    _assert_matches_pinocchio(tiago_dual)


def test_pr2_continuous_joints_load_unbounded_and_take_given_bounds(pr2):
    plain = _silently(lambda: coopik.CooperativeRobot.from_example_robot_data("pr2", ["l_gripper_tool_frame"]))
    left = {n for n in PR2_CONTINUOUS if n in plain.joint_names}
    assert left and left <= set(plain.unbounded())
    lower, upper = pr2.bounds
    for name in PR2_CONTINUOUS:
        i = pr2.joint_names.index(name)
        assert (lower[i], upper[i]) == (-3.0, 3.0)


def test_compiled_fk_matches_pinocchio_on_pr2_with_continuous_joints(pr2):
    kinds = {pr2.model.joints[j].shortname() for j in range(1, pr2.model.njoints)}
    assert "JointModelRUBX" in kinds  # the continuous joints are on the chains
    assert pr2.model.nq == pr2.dof + len(PR2_CONTINUOUS)  # cos/sin per continuous joint
    _assert_matches_pinocchio(pr2)


def test_compiled_fk_matches_pinocchio_on_panda_single_end_effector():
    robot = coopik.CooperativeRobot.from_example_robot_data("panda", ["panda_hand"])
    assert robot.dof == 7 and robot.n_ee == 1
    _assert_matches_pinocchio(robot)


def test_compiled_fk_matches_pinocchio_on_ur5_robot():
    robot = coopik.CooperativeRobot.from_example_robot_data("ur5_robot", ["tool0"])
    assert robot.dof == 6
    _assert_matches_pinocchio(robot)


# ---- general joint kinds -----------------------------------------------------------------------


@pytest.fixture
def general():
    return coopik.CooperativeRobot.from_file(GENERAL, ["tip", "side"])


def test_general_urdf_exercises_every_branch_of_the_kernel(general):
    tree = general.tree
    assert set(tree.kind.tolist()) == {PRISMATIC, REVOLUTE, REVOLUTE_X, REVOLUTE_Y}
    assert tree.plain.any() and not tree.plain.all()  # both the identity and the rotated joint placement
    i = general.joint_names.index("r_unaligned")
    np.testing.assert_allclose(tree.axis[i], [0.6, 0.0, 0.8], atol=1e-15)


def test_compiled_fk_matches_pinocchio_on_unaligned_revolute_and_prismatic_joints(general):
    _assert_matches_pinocchio(general, n=500, seed=4)


def test_unaligned_prismatic_joint_moves_the_tip_along_its_axis(general):
    # independent of Pinocchio: only p_unaligned changes, so the tip translates by Δq * axis (world)
    x = general.middle
    y = x.copy()
    i = general.joint_names.index("p_unaligned")
    y[i] += 0.25
    delta = general.positions(y)[0, 0] - general.positions(x)[0, 0]
    model, data = general.model, general.model.createData()
    pin.framesForwardKinematics(model, data, general.to_q(x))
    axis_world = data.oMi[model.getJointId("p_unaligned")].rotation @ np.array([0.0, 0.6, -0.8])
    np.testing.assert_allclose(delta, 0.25 * axis_world, atol=1e-12)


def test_youbot_tree_uses_only_the_prismatic_and_cheap_z_revolute_kinds(youbot_pair):
    kinds = youbot_pair.tree.kind
    assert set(kinds.tolist()) == {PRISMATIC, REVOLUTE_Z}


def test_compiled_fk_matches_pinocchio_on_a_continuous_unaligned_joint():
    robot = coopik.CooperativeRobot.from_file(CONTINUOUS, ["tip", "side"], bounds={"r_unaligned": (-3.0, 3.0)})
    assert robot.model.joints[1].shortname() == "JointModelRevoluteUnboundedUnaligned"
    _assert_matches_pinocchio(robot)


# ---- unsupported joints: fallback --------------------------------------------------------------


def _assert_full_model_agrees(robot, X):
    model, data = robot.full_model, robot.full_model.createData()
    fid = model.getFrameId("tip")
    P = robot.positions(X)
    for n in range(X.shape[0]):
        pin.framesForwardKinematics(model, data, robot.full_q(X[n]))
        np.testing.assert_allclose(P[n, 0], data.oMf[fid].translation, atol=1e-12)


def test_planar_joint_is_compiled_with_the_child_frames_x_y_theta_as_unbounded_variables():
    robot = coopik.CooperativeRobot.from_file(PLANAR, ["tip"])
    assert robot.backend == "compiled"
    assert robot.joint_names == ["base_planar:x", "base_planar:y", "base_planar:theta", "shoulder"]
    assert robot.unbounded() == ["base_planar:x", "base_planar:y", "base_planar:theta"]
    assert robot.angular.tolist() == [False, False, True, True]
    # by hand: base at (a, b) turned by t, shoulder about the base's y, tool 0.3 m along x
    for a, b, t, q in [(0.3, 0.2, 0.0, 0.5), (-0.4, 0.7, 1.1, -0.9), (2.0, -3.0, -2.5, 0.0)]:
        reach = 0.1 + 0.3 * math.cos(q)
        p = robot.positions(np.array([a, b, t, q]))[0, 0]
        np.testing.assert_allclose(
            p, [a + reach * math.cos(t), b + reach * math.sin(t), 0.2 - 0.3 * math.sin(q)], atol=1e-12
        )
        np.testing.assert_allclose(robot.from_q(robot.to_q(np.array([a, b, t, q]))), [a, b, t, q], atol=1e-12)
    X = np.random.default_rng(9).uniform(-3, 3, (50, 4))
    _assert_full_model_agrees(robot, X)


def test_planar_and_floating_joints_give_the_same_jacobians_on_both_backends():
    for path in (PLANAR, FLOATING):
        compiled = coopik.CooperativeRobot.from_file(path, ["tip"])
        reference = coopik.CooperativeRobot.from_file(path, ["tip"], backend="pinocchio")
        X = np.random.default_rng(3).uniform(-1.2, 1.2, (30, compiled.dof))  # roll-pitch-yaw away from pitch = +-pi/2
        for a, b in zip(compiled.jacobians(X), reference.jacobians(X)):
            np.testing.assert_allclose(a, b, atol=1e-12)


def test_floating_joint_is_compiled_with_position_and_roll_pitch_yaw():
    robot = coopik.CooperativeRobot.from_file(FLOATING, ["tip"], bounds={"base_planar:z": (0.0, 0.0)})
    assert robot.backend == "compiled" and robot.dof == 7
    assert robot.joint_names[:6] == [f"base_planar:{k}" for k in ("x", "y", "z", "roll", "pitch", "yaw")]
    assert robot.bounds[0][2] == robot.bounds[1][2] == 0.0  # equal bounds hold a variable
    np.testing.assert_allclose(robot.positions(np.zeros(7))[0, 0], [0.4, 0.0, 0.2], atol=1e-12)
    # yaw alone turns the arm about the world z axis; R = Rz(yaw) Ry(pitch) Rx(roll)
    x = np.array([0.1, 0.2, 0.0, 0.0, 0.0, math.pi / 2, 0.0])
    np.testing.assert_allclose(robot.positions(x)[0, 0], [0.1, 0.2 + 0.4, 0.2], atol=1e-12)
    X = np.random.default_rng(4).uniform(-1.2, 1.2, (50, 7))
    _assert_full_model_agrees(robot, X)
    for x in X:
        np.testing.assert_allclose(robot.from_q(robot.to_q(x)), x, atol=1e-12)


def test_a_joint_type_the_kernel_does_not_cover_falls_back_to_pinocchio_with_a_warning():
    model = pin.Model()
    j = model.addJoint(0, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    model.addFrame(pin.Frame("tip", j, 0, pin.SE3(np.eye(3), np.array([0.3, 0.0, 0.0])), pin.FrameType.OP_FRAME))
    with pytest.warns(UserWarning, match="ball"):
        robot = coopik.CooperativeRobot(model, ["tip"], bounds={f"ball:{k}": (-1.0, 1.0) for k in range(3)})
    assert robot.backend == "pinocchio" and robot.tree is None and robot.dof == 3
    np.testing.assert_allclose(robot.positions(np.zeros(3))[0, 0], [0.3, 0.0, 0.0], atol=1e-12)
    with pytest.raises(ModelError, match="ball"):
        coopik.CooperativeRobot(model, ["tip"], backend="compiled")


def test_backend_pinocchio_on_request_and_unknown_backend_is_a_settings_error():
    robot = coopik.CooperativeRobot.from_file(GENERAL, ["tip"], backend="pinocchio")
    assert robot.backend == "pinocchio"
    with pytest.raises(coopik.exceptions.SettingsError, match="compiled"):
        coopik.CooperativeRobot.from_file(GENERAL, ["tip"], backend="gpu")


def test_compiled_fk_of_an_empty_population_has_shape_0(youbot_pair):
    assert youbot_pair.positions(np.empty((0, 16))).shape == (0, 2, 3)
