"""Tests of mimic joints: a follower (URDF ``<mimic joint="L" multiplier="m" offset="o"/>``,
``q_f = m q_L + o``) is computed from its leader, never a decision variable.

The fixture tests/data/mimic_gripper.urdf: a sliding arm with a two-finger gripper whose
finger_left is the one actuated joint; finger_right = -finger_left + 0.01 (prismatic, opposite),
finger_left_distal = 10 finger_left + 0.1 (revolute, on its leader's chain) and
finger_right_distal = 10 finger_right - 0.1 (continuous, a follower of a follower: -10
finger_left). References: Pinocchio on the model with the followers set by hand, central finite
differences (numpy only), ``pin.computeFrameJacobian`` times ``tangent_map``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import coopik
from coopik.exceptions import BoundsError, JointNotFound, ModelError

DATA = Path(__file__).resolve().parents[1] / "data"
GRIPPER = DATA / "mimic_gripper.urdf"
LEADER = "finger_left"
# follower -> (multiplier, offset) on finger_left, the chain composed for finger_right_distal
RELATIONS = {"finger_left_distal": (10.0, 0.1), "finger_right": (-1.0, 0.01), "finger_right_distal": (-10.0, 0.0)}
NO_RELATIVE = np.zeros((0, 3))
TOL = 1e-12
H = 1e-6  # central-difference step [m or rad]


@pytest.fixture(scope="module")
def gripper() -> coopik.CooperativeRobot:
    """Both fingertips as end-effectors (tip_left master)."""
    return coopik.CooperativeRobot.from_file(GRIPPER, ["tip_left", "tip_right"])


@pytest.fixture(scope="module")
def right_only() -> coopik.CooperativeRobot:
    """tip_right only: the leader finger_left is off its chain, yet moves it through the mimics."""
    return coopik.CooperativeRobot.from_file(GRIPPER, ["tip_right"])


def _joint_value(model: pin.Model, q: np.ndarray, name: str) -> float:
    joint = model.joints[model.getJointId(name)]
    return q[joint.idx_q] if joint.nq == 1 else math.atan2(q[joint.idx_q + 1], q[joint.idx_q])


def _q_by_hand(model: pin.Model, values: dict[str, float]) -> np.ndarray:
    """A configuration of ``model`` from joint values, each 1-DOF joint set by name (no coopik)."""
    q = pin.neutral(model)
    for name, value in values.items():
        joint = model.joints[model.getJointId(name)]
        if joint.nq == 1:
            q[joint.idx_q] = value
        else:
            q[joint.idx_q], q[joint.idx_q + 1] = math.cos(value), math.sin(value)
    return q


def _with_followers(names: list[str], x: np.ndarray) -> dict[str, float]:
    values = dict(zip(names, x))
    for follower, (m, o) in RELATIONS.items():
        values[follower] = m * values[LEADER] + o
    return values


def _rotation_vector(R: np.ndarray) -> np.ndarray:
    """(..., 3): axis times angle of rotations (..., 3, 3) below pi."""
    v = 0.5 * np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], axis=-1)
    sin = np.linalg.norm(v, axis=-1, keepdims=True)
    cos = 0.5 * (np.trace(R, axis1=-2, axis2=-1)[..., None] - 1.0)
    angle = np.arctan2(sin, cos)
    return v * np.where(sin > 0, angle / np.where(sin > 0, sin, 1.0), 1.0)


# ---- decision variables -------------------------------------------------------------------------


def test_followers_are_not_decision_variables(gripper):
    assert gripper.joint_names == ["slide", "shoulder", "elbow", "wrist", LEADER]
    assert gripper.dof == 5 and gripper.model.nv == 8 and gripper.backend == "compiled"
    assert set(gripper.mimic) == set(RELATIONS)
    for follower, (m, o) in RELATIONS.items():
        leader, got_m, got_o = gripper.mimic[follower]
        assert leader == LEADER and got_m == m and got_o == pytest.approx(o, abs=1e-15)
    lower, upper = gripper.bounds
    assert lower.shape == upper.shape == (5,) and gripper.sample(3, 0).shape == (3, 5)
    assert gripper.angular.tolist() == [False, True, True, True, False]


def test_to_q_sets_each_follower_from_its_leader_and_from_q_drops_it(gripper):
    for x in gripper.sample(20, 1):
        q = gripper.to_q(x)
        assert q.shape == (gripper.model.nq,)
        lead = x[gripper.joint_names.index(LEADER)]
        assert _joint_value(gripper.model, q, LEADER) == lead
        assert _joint_value(gripper.model, q, "finger_right") == pytest.approx(-lead + 0.01, abs=1e-15)
        assert _joint_value(gripper.model, q, "finger_left_distal") == pytest.approx(10 * lead + 0.1, abs=1e-15)
        assert _joint_value(gripper.model, q, "finger_right_distal") == pytest.approx(-10 * lead, abs=1e-14)
        np.testing.assert_array_equal(gripper.from_q(q), x)


def test_tangent_map_rows_of_followers_are_their_multipliers(gripper):
    x = gripper.sample(1, 2)[0]
    T = gripper.tangent_map(x)
    assert T.shape == (gripper.model.nv, gripper.dof)
    lead = gripper.joint_names.index(LEADER)
    for j in range(1, gripper.model.njoints):
        name, iv = gripper.model.names[j], gripper.model.joints[j].idx_v
        expected = np.zeros(gripper.dof)
        if name in RELATIONS:
            expected[lead] = RELATIONS[name][0]
        else:
            expected[gripper.joint_names.index(name)] = 1.0
        np.testing.assert_array_equal(T[iv], expected)


# ---- kinematics ---------------------------------------------------------------------------------


def test_positions_equal_pinocchio_fk_with_the_followers_set_by_hand(gripper):
    X = gripper.sample(50, 3)
    pos, rot = gripper.placements(X)
    np.testing.assert_array_equal(gripper.positions(X), pos)
    model, data = gripper.model, gripper.model.createData()
    for n, x in enumerate(X):
        q_hand = _q_by_hand(model, _with_followers(gripper.joint_names, x))
        np.testing.assert_allclose(gripper.to_q(x), q_hand, rtol=0, atol=1e-14)
        pin.framesForwardKinematics(model, data, gripper.to_q(x))
        for k, fid in enumerate(gripper.frame_ids):
            np.testing.assert_allclose(pos[n, k], data.oMf[fid].translation, rtol=0, atol=TOL)
            np.testing.assert_allclose(rot[n, k], data.oMf[fid].rotation, rtol=0, atol=TOL)


def test_the_leader_moves_both_fingertips(gripper):
    # opening finger_left moves tip_left up y and tip_right down y: in the palm frame the
    # fingertips' y are +- the finger strokes plus the distal links' turn
    x = gripper.middle.copy()
    x[:4] = 0.0  # arm straight: palm axes = world axes turned by the wrist's 0.3 rad about x
    lead = gripper.joint_names.index(LEADER)
    for value in (0.012, 0.02, 0.034):
        x[lead] = value
        p = gripper.positions(x)[0]
        y_left = 0.02 + value + 0.03 * math.sin(10 * value + 0.1)
        y_right = -0.02 + (0.01 - value) + 0.03 * math.sin(-10 * value)
        R = pin.rpy.rpyToMatrix(0.3, 0.0, 0.0)
        palm = np.array([0.0, 0.0, 0.4]) + np.array([0.75, 0.0, 0.0])
        left = palm + R @ np.array([0.05 + 0.04 + 0.03 * math.cos(10 * value + 0.1), y_left, 0.0])
        right = palm + R @ np.array([0.05 + 0.04 + 0.03 * math.cos(-10 * value), y_right, 0.0])
        np.testing.assert_allclose(p, [left, right], rtol=0, atol=1e-14)


def test_compiled_jacobians_equal_pinocchio_frame_jacobians_times_the_tangent_map(gripper):
    X = gripper.sample(30, 4)
    _, _, J = gripper.jacobians(X)
    assert J.shape == (30, 2, 6, gripper.dof)
    model, data = gripper.model, gripper.model.createData()
    for n, x in enumerate(X):
        q = gripper.to_q(x)
        T = gripper.tangent_map(x)
        for k, fid in enumerate(gripper.frame_ids):
            ref = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED) @ T
            np.testing.assert_allclose(J[n, k], ref, rtol=0, atol=TOL)


def test_compiled_jacobians_equal_central_differences(gripper):
    # the leader's column gathers its own motion and its followers' (tip_left: the finger's
    # slide and 10 x the distal's turn; tip_right: -1 x the slide and -10 x the turn)
    X = gripper.sample(10, 5)
    N, D = X.shape
    _, _, J = gripper.jacobians(X)
    steps = H * np.eye(D)[None]
    plus, minus = (X[:, None, :] + steps).reshape(N * D, D), (X[:, None, :] - steps).reshape(N * D, D)
    (pp, Rp), (pm, Rm) = gripper.placements(plus), gripper.placements(minus)
    fd = ((pp - pm) / (2 * H)).reshape(N, D, 2, 3).transpose(0, 2, 3, 1)
    np.testing.assert_allclose(J[:, :, :3], fd, rtol=0, atol=1e-8)
    w = _rotation_vector(Rp @ np.swapaxes(Rm, -1, -2)).reshape(N, D, 2, 3) / (2 * H)
    np.testing.assert_allclose(J[:, :, 3:], w.transpose(0, 2, 3, 1), rtol=0, atol=1e-8)
    lead = gripper.joint_names.index(LEADER)
    # the distal links turn by 10 rad per metre of the leader, one each way
    np.testing.assert_allclose(np.linalg.norm(J[:, :, 3:, lead], axis=-1), 10.0, rtol=1e-12)
    np.testing.assert_allclose(J[:, 0, 3:, lead], -J[:, 1, 3:, lead], rtol=0, atol=1e-12)


def test_pinocchio_backend_equals_the_compiled_one():
    compiled = coopik.CooperativeRobot.from_file(GRIPPER, ["tip_left", "tip_right"])
    reference = coopik.CooperativeRobot.from_file(GRIPPER, ["tip_left", "tip_right"], backend="pinocchio")
    assert reference.backend == "pinocchio" and reference.joint_names == compiled.joint_names
    X = compiled.sample(20, 6)
    for got, want in zip(compiled.jacobians(X), reference.jacobians(X)):
        np.testing.assert_allclose(got, want, rtol=0, atol=TOL)


def test_plain_models_carry_no_follower_nodes(youbot_pair):
    ji, jf, _, _ = youbot_pair.tree_arrays
    assert ji.shape[1] == 6 and jf.shape[1] == 17
    assert not ji[:, 5].any() and (jf[:, 15] == 1.0).all() and (jf[:, 16] == 0.0).all()
    assert youbot_pair.mimic == {} and youbot_pair.dof == youbot_pair.model.nv


def test_panda_second_finger_follows_the_first():
    # a real model: panda_finger_joint2 mimics panda_finger_joint1
    robot = coopik.CooperativeRobot.from_example_robot_data(
        "panda", ["panda_hand_tcp", "panda_leftfinger", "panda_rightfinger"]
    )
    assert "panda_finger_joint2" in robot.mimic and "panda_finger_joint2" not in robot.joint_names
    assert robot.dof == robot.model.nv - 1
    X = robot.sample(10, 7)
    pos, rot, J = robot.jacobians(X)
    model, data = robot.model, robot.model.createData()
    for n, x in enumerate(X):
        q = robot.to_q(x)
        assert _joint_value(model, q, "panda_finger_joint2") == _joint_value(model, q, "panda_finger_joint1")
        pin.framesForwardKinematics(model, data, q)
        for k, fid in enumerate(robot.frame_ids):
            np.testing.assert_allclose(pos[n, k], data.oMf[fid].translation, rtol=0, atol=TOL)
            ref = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED) @ robot.tangent_map(x)
            np.testing.assert_allclose(J[n, k], ref, rtol=0, atol=TOL)


# ---- a leader off the chains, the solver, the viewer --------------------------------------------


def test_a_leader_off_the_chains_is_decided_through_its_followers(right_only):
    assert right_only.joint_names == ["slide", "shoulder", "elbow", "wrist", LEADER]
    assert set(right_only.mimic) == {"finger_right", "finger_right_distal"}
    assert right_only.locked_joints == ["finger_left_distal"]
    x = right_only.middle
    lead = right_only.joint_names.index(LEADER)
    moved = x.copy()
    moved[lead] += 0.01
    assert np.linalg.norm(right_only.positions(moved) - right_only.positions(x)) > 0.005


def test_full_q_sets_every_follower_for_the_viewer(right_only):
    full, data = right_only.full_model, right_only.full_model.createData()
    fid = full.getFrameId("tip_right")
    for x in right_only.sample(10, 8):
        q = right_only.full_q(x)
        assert q.shape == (full.nq,)
        lead = x[right_only.joint_names.index(LEADER)]
        assert _joint_value(full, q, LEADER) == lead
        for follower, (m, o) in RELATIONS.items():  # finger_left_distal is locked, and follows too
            assert _joint_value(full, q, follower) == pytest.approx(m * lead + o, abs=1e-14)
        pin.framesForwardKinematics(full, data, q)
        np.testing.assert_allclose(right_only.positions(x)[0, 0], data.oMf[fid].translation, rtol=0, atol=TOL)


def test_lm_reaches_a_target_that_only_the_mimic_relation_reaches():
    # the arm held still by its bounds: tip_right moves only through finger_left's followers
    arm = {"slide": 0.2, "shoulder": 0.3, "elbow": -0.4, "wrist": 0.5}
    robot = coopik.CooperativeRobot.from_file(GRIPPER, ["tip_right"], bounds={n: (v, v) for n, v in arm.items()})
    lead = robot.joint_names.index(LEADER)
    x_true = np.array([*arm.values(), 0.03])
    target = robot.positions(x_true)[0, 0]
    x_prev = x_true.copy()
    x_prev[lead] = 0.015
    assert np.linalg.norm(robot.positions(x_prev)[0, 0] - target) > 0.01
    sol = coopik.solve_ik(robot, target, NO_RELATIVE, x_prev, "lm")
    assert sol.found and sol.errors.max() <= 1e-9
    assert sol.x[lead] == pytest.approx(0.03, abs=1e-7)
    np.testing.assert_array_equal(sol.x[:4], x_true[:4])
    # the pose Pinocchio gives the full model at the viewer's configuration is the target
    full, data = robot.full_model, robot.full_model.createData()
    q = robot.full_q(sol.x)
    assert _joint_value(full, q, "finger_right") == pytest.approx(0.01 - sol.x[lead], abs=1e-15)
    pin.framesForwardKinematics(full, data, q)
    np.testing.assert_allclose(data.oMf[full.getFrameId("tip_right")].translation, target, rtol=0, atol=1e-9)


def test_a_saved_trajectory_holds_the_leader_only(right_only, tmp_path):
    x0 = right_only.middle
    start = right_only.positions(x0)[0, 0]
    path = start + np.linspace(0.0, 0.01, 3)[:, None] * np.array([0.0, 0.0, 1.0])
    res = coopik.track_path(right_only, path, NO_RELATIVE, x0, "lm", progress=False)
    assert res.x.shape == (3, right_only.dof) and res.found.all()
    res.save(tmp_path / "run")
    header = (tmp_path / "run" / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert header[1:] == right_only.joint_names and "finger_right" not in header
    loaded = coopik.TrackingResult.load(tmp_path / "run")
    np.testing.assert_array_equal(loaded.x, res.x)


# ---- bounds -------------------------------------------------------------------------------------


def test_the_followers_limits_narrow_the_leaders_bounds(gripper, right_only):
    lead = gripper.joint_names.index(LEADER)
    # own [0, 0.04]; finger_right = -q + 0.01 in [-0.03, 0] (m < 0: the ends swap) -> [0.01, 0.04];
    # finger_left_distal = 10 q + 0.1 <= 0.45 -> q <= 0.035, also when locked (tip_right only)
    for robot in (gripper, right_only):
        lower, upper = robot.bounds
        assert lower[lead] == pytest.approx(0.01, abs=1e-15) and upper[lead] == pytest.approx(0.035, abs=1e-15)
    # an override on a follower replaces the follower's limits; on the leader, the leader's own
    robot = coopik.CooperativeRobot.from_file(GRIPPER, ["tip_left", "tip_right"], bounds={"finger_right": (-0.02, 0.0)})
    assert robot.bounds[0][lead] == pytest.approx(0.01) and robot.bounds[1][lead] == pytest.approx(0.03)
    robot = coopik.CooperativeRobot.from_file(GRIPPER, ["tip_left", "tip_right"], bounds={LEADER: (0.02, 0.03)})
    assert robot.bounds[0][lead] == pytest.approx(0.02) and robot.bounds[1][lead] == pytest.approx(0.03)


def test_bounds_that_the_followers_cannot_meet_are_refused():
    with pytest.raises(BoundsError, match="finger_right.*finger_left"):
        coopik.CooperativeRobot.from_file(GRIPPER, ["tip_left"], bounds={"finger_right": (-0.5, -0.4)})
    with pytest.raises(JointNotFound, match="mimic followers: .*finger_right"):
        coopik.CooperativeRobot.from_file(GRIPPER, ["tip_left"], bounds={"no_such_joint": (0.0, 1.0)})


def test_describe_lists_the_followers(gripper):
    text = gripper.describe()
    assert "decision variables (D = 5)" in text
    assert "finger_right         mimics finger_left x -1 + 0.01" in text
    assert "finger_left_distal   mimics finger_left x 10 + 0.1" in text
    assert "finger_right_distal  mimics finger_left x -10" in text


# ---- relations refused --------------------------------------------------------------------------


def _two_joint_urdf(tmp_path, mimic_a: str, mimic_b: str) -> Path:
    path = tmp_path / "pair.urdf"
    path.write_text(f"""<?xml version="1.0"?>
<robot name="pair">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tip"/>
  <joint name="a" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>{mimic_a}</joint>
  <joint name="b" type="revolute"><parent link="l1"/><child link="l2"/><axis xyz="0 1 0"/>
    <origin xyz="1 0 0" rpy="0 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>{mimic_b}</joint>
  <joint name="t" type="fixed"><parent link="l2"/><child link="tip"/><origin xyz="1 0 0" rpy="0 0 0"/></joint>
</robot>
""")
    return path


def test_a_cycle_of_mimic_joints_is_refused_naming_them(tmp_path):
    path = _two_joint_urdf(tmp_path, '<mimic joint="b"/>', '<mimic joint="a" multiplier="2"/>')
    with pytest.raises(ModelError, match="cycle: (a -> b -> a|b -> a -> b)"):
        coopik.CooperativeRobot.from_file(path, ["tip"])


def test_a_mimic_of_a_missing_joint_is_refused_naming_it(tmp_path):
    path = _two_joint_urdf(tmp_path, "", '<mimic joint="nope"/>')
    with pytest.raises(ModelError, match="'b' mimics 'nope'"):
        coopik.CooperativeRobot.from_file(path, ["tip"])


def test_a_follower_on_its_leaders_chain_moves_with_it(tmp_path):
    # b = 2 a + 0.5, b a child of a: the tip's one column gathers both joints' motion
    path = _two_joint_urdf(tmp_path, "", '<mimic joint="a" multiplier="2" offset="0.5"/>')
    robot = coopik.CooperativeRobot.from_file(path, ["tip"])
    assert robot.joint_names == ["a"] and robot.mimic == {"b": ("a", 2.0, 0.5)}
    # b in [-1, 1] holds a in [-0.75, 0.25]
    np.testing.assert_allclose(robot.bounds, ([-0.75], [0.25]))
    x = np.array([0.1])
    model, data = robot.model, robot.model.createData()
    q = _q_by_hand(model, {"a": 0.1, "b": 0.7})
    np.testing.assert_allclose(robot.to_q(x), q, rtol=0, atol=1e-15)
    pin.framesForwardKinematics(model, data, q)
    np.testing.assert_allclose(robot.positions(x)[0, 0], data.oMf[robot.frame_ids[0]].translation, rtol=0, atol=TOL)
    J = robot.jacobians(x)[2][0, 0]
    ref = pin.computeFrameJacobian(model, data, q, robot.frame_ids[0], pin.LOCAL_WORLD_ALIGNED)
    np.testing.assert_allclose(J[:, 0], ref[:, 0] + 2.0 * ref[:, 1], rtol=0, atol=TOL)
