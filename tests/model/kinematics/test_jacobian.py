"""Tests of coopik.model.kinematics.jacobian: the compiled end-effector Jacobians.

Three independent references: Pinocchio's ``computeFrameJacobian`` (LOCAL_WORLD_ALIGNED),
called here directly rather than through coopik's Pinocchio backend; central finite
differences of the positions and of the rotations (their rotation vector in numpy, no Pinocchio);
and the Pinocchio backend's own ``jacobians``, which the local solver falls back on.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import coopik
from coopik.model.kinematics.jacobian import fk_jacobians

DATA = Path(__file__).resolve().parents[2] / "data"
JACOBIAN_JOINTS = DATA / "jacobian_joints.urdf"  # every joint kind of the kernel, branched, with a spin joint
JACOBIAN_JOINTS_BOUNDS = {"c_z": (-3.0, 3.0), "c_unaligned": (-3.0, 3.0)}  # its continuous joints
PR2_CONTINUOUS = ("l_forearm_roll_joint", "l_wrist_roll_joint", "r_forearm_roll_joint", "r_wrist_roll_joint")

TOL = 1e-10  # Jacobian entries [m/rad, m/m, rad/rad], rotation entries and positions [m] against Pinocchio
N_CONFIGS = 50


def _silently(load):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load()


# name -> loader(backend): every model the Jacobians are held against Pinocchio on
MODELS = {
    "youbot_pair": lambda backend: coopik.CooperativeRobot.youbots(backend=backend),
    "tiago_dual": lambda backend: coopik.CooperativeRobot.from_example_robot_data(
        "tiago_dual", ["arm_left_tool_link", "arm_right_tool_link"], backend=backend
    ),
    "pr2": lambda backend: coopik.CooperativeRobot.from_example_robot_data(
        "pr2",
        ["l_gripper_tool_frame", "r_gripper_tool_frame"],
        bounds={n: (-3.0, 3.0) for n in PR2_CONTINUOUS},
        backend=backend,
    ),
    "panda": lambda backend: coopik.CooperativeRobot.from_example_robot_data(
        "panda", ["panda_hand_tcp"], backend=backend
    ),
    # the fingers add an aligned and an unaligned prismatic joint of a real model
    "panda_fingers": lambda backend: coopik.CooperativeRobot.from_example_robot_data(
        "panda", ["panda_hand_tcp", "panda_leftfinger", "panda_rightfinger"], backend=backend
    ),
    "jacobian_joints": lambda backend: coopik.CooperativeRobot.from_file(
        JACOBIAN_JOINTS, ["tip", "side", "spin_tool"], bounds=JACOBIAN_JOINTS_BOUNDS, backend=backend
    ),
}


@pytest.fixture(scope="module", params=sorted(MODELS))
def robot(request) -> coopik.CooperativeRobot:
    """Each model of MODELS on the compiled backend (the youBots from the shared fixture)."""
    if request.param == "youbot_pair":
        return request.getfixturevalue("youbot_pair")
    return _silently(lambda: MODELS[request.param]("auto"))


def _pinocchio_reference(robot: coopik.CooperativeRobot, X: np.ndarray):
    """Positions, rotations and LOCAL_WORLD_ALIGNED frame Jacobians of X, straight from Pinocchio."""
    model, data = robot.model, robot.model.createData()
    N, n_ee = X.shape[0], robot.n_ee
    pos, rot, jac = np.empty((N, n_ee, 3)), np.empty((N, n_ee, 3, 3)), np.empty((N, n_ee, 6, robot.dof))
    for n, x in enumerate(X):
        q = robot.to_q(x)
        pin.framesForwardKinematics(model, data, q)
        for k, fid in enumerate(robot.frame_ids):
            pos[n, k] = data.oMf[fid].translation
            rot[n, k] = data.oMf[fid].rotation
        for k, fid in enumerate(robot.frame_ids):
            jac[n, k] = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED) @ robot.tangent_map(x)
    return pos, rot, jac


# ---- against Pinocchio -------------------------------------------------------------------------


def test_compiled_jacobians_equal_pinocchio_frame_jacobians(robot):
    assert robot.backend == "compiled"
    X = robot.sample(N_CONFIGS, 11)
    _, _, J = robot.jacobians(X)
    _, _, J_ref = _pinocchio_reference(robot, X)
    assert J.shape == (N_CONFIGS, robot.n_ee, 6, robot.dof)
    np.testing.assert_allclose(J, J_ref, rtol=0, atol=TOL)


def test_compiled_jacobian_pass_returns_pinocchio_positions_and_rotations(robot):
    X = robot.sample(N_CONFIGS, 12)
    pos, rot, _ = robot.jacobians(X)
    pos_ref, rot_ref, _ = _pinocchio_reference(robot, X)
    np.testing.assert_allclose(pos, pos_ref, rtol=0, atol=TOL)
    np.testing.assert_allclose(rot, rot_ref, rtol=0, atol=TOL)


def test_fk_jacobians_kernel_called_directly_equals_robot_jacobians(robot):
    # the kernel on the robot's packed tree, also for a population longer than one block of lanes
    X = robot.sample(3 * N_CONFIGS + 1, 13)
    out = fk_jacobians(np.ascontiguousarray(X), *robot.tree_arrays)
    for got, want in zip(out, robot.jacobians(X)):
        np.testing.assert_array_equal(got, want)


def test_jacobian_of_one_configuration_equals_its_row_in_a_population(robot):
    X = robot.sample(N_CONFIGS, 14)
    _, _, J = robot.jacobians(X)
    for n in (0, N_CONFIGS // 2, N_CONFIGS - 1):
        np.testing.assert_array_equal(robot.jacobians(X[n])[2][0], J[n])


def test_synthetic_model_holds_every_joint_kind_the_jacobian_kernel_covers():
    # what makes the jacobian_joints rows above prove something about each kind of joint
    robot = MODELS["jacobian_joints"]("auto")
    kinds = {robot.model.names[j]: robot.model.joints[j].shortname() for j in range(1, robot.model.njoints)}
    assert kinds == {
        "p_unaligned": "JointModelPrismaticUnaligned",
        "r_unaligned": "JointModelRevoluteUnaligned",
        "c_z": "JointModelRUBZ",
        "p_x": "JointModelPX",
        "c_unaligned": "JointModelRevoluteUnboundedUnaligned",
        "r_x": "JointModelRX",
        "r_side": "JointModelRY",
        "r_spin": "JointModelRZ",
    }
    assert robot.backend == "compiled"
    assert robot.model.nq == robot.dof + 2  # both continuous joints hold (cos, sin) in q
    spin = robot.tree.spin
    assert spin.tolist() == [name == "r_spin" for name in robot.joint_names]


def test_spin_joint_column_turns_the_frame_without_moving_it():
    # hand-computed: the frame sits on r_spin's axis, so its linear column is zero and its
    # angular column is that axis (z of the joint) in world axes
    robot = MODELS["jacobian_joints"]("auto")
    i, e = robot.joint_names.index("r_spin"), robot.end_effectors.index("spin_tool")
    X = robot.sample(10, 15)
    _, _, J = robot.jacobians(X)
    model, data = robot.model, robot.model.createData()
    for n, x in enumerate(X):
        pin.forwardKinematics(model, data, robot.to_q(x))
        axis = data.oMi[model.getJointId("r_spin")].rotation[:, 2]
        np.testing.assert_allclose(J[n, e, :3, i], 0.0, atol=1e-15)
        np.testing.assert_allclose(J[n, e, 3:, i], axis, atol=1e-14)


# ---- finite differences (no Pinocchio) ---------------------------------------------------------

H = 1e-6  # [m or rad] central-difference step


def _perturbed(X: np.ndarray, h: float) -> np.ndarray:
    """(N, D, D): X[n] + h e_j for every n and j."""
    N, D = X.shape
    return X[:, None, :] + h * np.eye(D)[None]


def test_linear_rows_match_central_differences_of_the_positions(robot):
    X = robot.sample(10, 16)
    N, D = X.shape
    _, _, J = robot.jacobians(X)
    plus = robot.positions(_perturbed(X, H).reshape(N * D, D)).reshape(N, D, robot.n_ee, 3)
    minus = robot.positions(_perturbed(X, -H).reshape(N * D, D)).reshape(N, D, robot.n_ee, 3)
    fd = ((plus - minus) / (2 * H)).transpose(0, 2, 3, 1)  # (N, n_ee, 3, D)
    np.testing.assert_allclose(J[:, :, :3, :], fd, rtol=0, atol=1e-7)


def _rotation_vector(R: np.ndarray) -> np.ndarray:
    """(..., 3): the rotation vector (axis times angle) of rotations (..., 3, 3) below pi."""
    v = 0.5 * np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], axis=-1)
    sin = np.linalg.norm(v, axis=-1, keepdims=True)
    cos = 0.5 * (np.trace(R, axis1=-2, axis2=-1)[..., None] - 1.0)
    angle = np.arctan2(sin, cos)
    return v * np.where(sin > 0, angle / np.where(sin > 0, sin, 1.0), 1.0)


def test_rotation_vector_helper_inverts_rodrigues_formula():
    rng = np.random.default_rng(0)
    w = rng.normal(size=(20, 3)) * rng.uniform(1e-7, 3.0, size=(20, 1)) / np.sqrt(3)
    w = w[np.linalg.norm(w, axis=1) < 3.0]
    theta = np.linalg.norm(w, axis=1)
    a = w / theta[:, None]
    K = np.zeros((w.shape[0], 3, 3))  # [a]_x
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -a[:, 2], a[:, 1], -a[:, 0]
    K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = a[:, 2], -a[:, 1], a[:, 0]
    theta = theta[:, None, None]
    R = np.eye(3) + np.sin(theta) * K + (1 - np.cos(theta)) * K @ K  # Rodrigues
    np.testing.assert_allclose(_rotation_vector(R), w, rtol=0, atol=1e-12)


def test_angular_rows_match_central_differences_of_the_rotations(robot):
    # R(x + h e_j) R(x - h e_j)^T = exp(2 h [w_j]) for the world angular velocity w_j
    X = robot.sample(10, 17)
    N, D = X.shape
    _, _, J = robot.jacobians(X)
    _, Rp = robot.placements(_perturbed(X, H).reshape(N * D, D))
    _, Rm = robot.placements(_perturbed(X, -H).reshape(N * D, D))
    delta = Rp @ np.swapaxes(Rm, -1, -2)  # (N D, n_ee, 3, 3)
    w = _rotation_vector(delta).reshape(N, D, robot.n_ee, 3) / (2 * H)
    np.testing.assert_allclose(J[:, :, 3:, :], w.transpose(0, 2, 3, 1), rtol=0, atol=1e-7)


# ---- the Pinocchio backend ---------------------------------------------------------------------


@pytest.mark.parametrize("name", ["youbot_pair", "jacobian_joints"])
def test_pinocchio_backend_jacobians_equal_the_compiled_ones(name, youbot_pair):
    compiled = youbot_pair if name == "youbot_pair" else MODELS[name]("auto")
    reference = MODELS[name]("pinocchio")
    assert (compiled.backend, reference.backend) == ("compiled", "pinocchio")
    X = compiled.sample(N_CONFIGS, 18)
    for got, want in zip(compiled.jacobians(X), reference.jacobians(X)):
        np.testing.assert_allclose(got, want, rtol=0, atol=TOL)
