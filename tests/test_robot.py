"""Tests of coopik.robot: the youBot pair against the paper's DH chain, limits, x <-> q, errors.

The reference forward kinematics below is written from reconstruction.md §2 alone
(eqs. 3, 6-8, 24, Table 1, bTm of §2.3); it shares no code with coopik or Pinocchio.
"""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import coopik
from coopik import paper
from coopik.exceptions import BoundsError, CoopikError, FrameNotFound, JointNotFound, ModelError

# ---- an independent implementation of the paper's kinematics ------------------------------

DH_A = np.array([0.033, 0.155, 0.135, 0.0, 0.0])  # [m], Table 1
DH_ALPHA = np.array([math.pi / 2, 0.0, 0.0, math.pi / 2, 0.0])  # [rad]
DH_D = np.array([0.147, 0.0, 0.0, 0.0, 0.2175])  # [m]
B_T_M = np.array([0.1662, 0.0, 0.0989])  # [m], bTm with the world frame on the floor (§2.3)


def _dh(theta: np.ndarray, d: float, a: float, alpha: float) -> np.ndarray:
    """Standard DH, eq. 3: Rz(θ) Tz(d) Tx(a) Rx(α), for a vector of θ: (N, 4, 4)."""
    c, s = np.cos(theta), np.sin(theta)
    ca, sa = math.cos(alpha), math.sin(alpha)
    T = np.zeros(theta.shape + (4, 4))
    T[:, 0, 0], T[:, 0, 1], T[:, 0, 2], T[:, 0, 3] = c, -s * ca, s * sa, a * c
    T[:, 1, 0], T[:, 1, 1], T[:, 1, 2], T[:, 1, 3] = s, c * ca, -c * sa, a * s
    T[:, 2, 1], T[:, 2, 2], T[:, 2, 3] = sa, ca, d
    T[:, 3, 3] = 1.0
    return T


def _planar(xb: np.ndarray, yb: np.ndarray, thb: np.ndarray) -> np.ndarray:
    """wTb, eq. 6: (N, 4, 4)."""
    c, s = np.cos(thb), np.sin(thb)
    T = np.zeros(xb.shape + (4, 4))
    T[:, 0, 0], T[:, 0, 1], T[:, 0, 3] = c, -s, xb
    T[:, 1, 0], T[:, 1, 1], T[:, 1, 3] = s, c, yb
    T[:, 2, 2] = 1.0
    T[:, 3, 3] = 1.0
    return T


def paper_wTe(x8: np.ndarray) -> np.ndarray:
    """Eq. 8, wTe = wTb bTm mTe with mTe of eq. 24, for X (N, 8) = [xb, yb, θb, θ1..θ5]: (N, 4, 4)."""
    x8 = np.atleast_2d(x8)
    bTm = np.eye(4)
    bTm[:3, 3] = B_T_M
    T = _planar(x8[:, 0], x8[:, 1], x8[:, 2]) @ bTm
    for j in range(5):
        T = T @ _dh(x8[:, 3 + j], DH_D[j], DH_A[j], DH_ALPHA[j])
    return T


def test_independent_reference_gives_the_candle_pose_of_the_reconstruction():
    # guards the reference itself: §2.1 says the candle pose puts the EE at (0.033, 0, 0.6545) in frame m
    x = np.array([[0, 0, 0, 0, math.pi / 2, 0, math.pi / 2, 0]])
    p = paper_wTe(x)[0, :3, 3] - B_T_M
    np.testing.assert_allclose(p, [0.033, 0.0, 0.6545], atol=1e-9)


# ---- forward kinematics ------------------------------------------------------------------------


def test_positions_match_the_paper_dh_chain_on_1000_random_configurations(youbot_pair):
    X = youbot_pair.sample(1000, np.random.default_rng(20210))
    P = youbot_pair.positions(X)
    assert P.shape == (1000, 2, 3)
    ref1 = paper_wTe(X[:, :8])[:, :3, 3]
    ref2 = paper_wTe(X[:, 8:16])[:, :3, 3]
    assert np.abs(P[:, 0] - ref1).max() < 1e-9  # mm1_tool
    assert np.abs(P[:, 1] - ref2).max() < 1e-9  # mm2_tool


def test_each_end_effector_depends_only_on_its_own_eight_variables(youbot_pair):
    rng = np.random.default_rng(5)
    X = youbot_pair.sample(50, rng)
    Y = X.copy()
    Y[:, 8:] = youbot_pair.sample(50, rng)[:, 8:]
    P, Q = youbot_pair.positions(X), youbot_pair.positions(Y)
    np.testing.assert_array_equal(P[:, 0], Q[:, 0])
    assert np.abs(P[:, 1] - Q[:, 1]).max() > 1e-2


def test_placement_rotations_match_the_paper_dh_chain(youbot_pair):
    X = youbot_pair.sample(200, np.random.default_rng(1))
    _, R = youbot_pair.placements(X)
    np.testing.assert_allclose(R[:, 0], paper_wTe(X[:, :8])[:, :3, :3], atol=1e-9)
    np.testing.assert_allclose(R[:, 1], paper_wTe(X[:, 8:])[:, :3, :3], atol=1e-9)


def test_candle_pose_at_base_origin_puts_mm1_tool_at_01992_0_07534(youbot_pair):
    x = np.zeros(16)
    x[3:8] = [0.0, math.pi / 2, 0.0, math.pi / 2, 0.0]
    p = youbot_pair.positions(x)[0, 0]
    np.testing.assert_allclose(p, [0.1992, 0.0, 0.7534], atol=1e-4)


def test_part1_x0_gives_p1_05517_0_04009_and_p2_half_a_metre_to_minus_y(youbot_pair):
    p = youbot_pair.positions(paper.PART1_X0)[0]
    np.testing.assert_allclose(p[0], [0.5517, 0.0, 0.4009], atol=1e-4)
    np.testing.assert_allclose(p[1], [0.5517, -0.5, 0.4009], atol=1e-4)


def test_positions_accepts_one_vector_and_rejects_a_wrong_width(youbot_pair):
    assert youbot_pair.positions(paper.PART1_X0).shape == (1, 2, 3)
    with pytest.raises(coopik.exceptions.InputError, match="16"):
        youbot_pair.positions(np.zeros((3, 15)))
    with pytest.raises(coopik.exceptions.InputError, match="NaN"):
        youbot_pair.positions(np.full(16, np.nan))


def test_placements_rotations_are_orthonormal_and_equal_pinocchios(youbot_pair):
    X = youbot_pair.sample(100, np.random.default_rng(2))
    P, R = youbot_pair.placements(X)
    assert R.shape == (100, 2, 3, 3)
    eye = np.broadcast_to(np.eye(3), R.shape)
    np.testing.assert_allclose(R @ np.swapaxes(R, -1, -2), eye, atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)
    np.testing.assert_allclose(P, youbot_pair.positions(X), atol=0)
    model = youbot_pair.model
    data = model.createData()
    for n in range(X.shape[0]):
        pin.framesForwardKinematics(model, data, youbot_pair.to_q(X[n]))
        for k, name in enumerate(["mm1_tool", "mm2_tool"]):
            oMf = data.oMf[model.getFrameId(name)]
            np.testing.assert_allclose(R[n, k], oMf.rotation, atol=1e-12)
            np.testing.assert_allclose(P[n, k], oMf.translation, atol=1e-12)


# ---- names, limits, x <-> q --------------------------------------------------------------------

YOUBOT_NAMES = [
    f"{p}{j}"
    for p in ("mm1_", "mm2_")
    for j in ("base_x", "base_y", "base_theta", *(f"arm_joint_{i}" for i in range(1, 6)))
]
# §5.2 platform box and §5.1 Proposal B arm limits, per youBot
LOWER8 = [-2.0, -2.0, -math.pi, -2.949606, 0.0, -2.548181, -0.218166, -2.923426]
UPPER8 = [2.0, 2.0, math.pi, 2.949606, 2.705260, 2.635447, 3.359759, 2.923426]


def test_youbot_decision_variables_are_named_and_ordered_as_the_architecture_says(youbot_pair):
    assert youbot_pair.joint_names == YOUBOT_NAMES
    assert youbot_pair.dof == 16
    assert youbot_pair.end_effectors == ["mm1_tool", "mm2_tool"]
    assert youbot_pair.n_ee == 2


def test_youbot_bounds_are_proposal_b_arm_limits_and_the_2m_pi_platform_box(youbot_pair):
    lower, upper = youbot_pair.bounds
    np.testing.assert_allclose(lower, LOWER8 * 2, rtol=0, atol=1e-6)
    np.testing.assert_allclose(upper, UPPER8 * 2, rtol=0, atol=1e-6)


def test_proposal_b_limits_are_the_kuka_ranges_in_degrees_shifted_to_the_dh_zero(youbot_pair):
    lower, upper = youbot_pair.bounds
    deg_lo = [-169, 0, -146, -12.5, -167.5]
    deg_hi = [169, 155, 151, 192.5, 167.5]
    np.testing.assert_allclose(lower[3:8], np.deg2rad(deg_lo), atol=1e-6)
    np.testing.assert_allclose(upper[3:8], np.deg2rad(deg_hi), atol=1e-6)


def test_bounds_returns_copies_that_cannot_change_the_robot(youbot_pair):
    lower, _ = youbot_pair.bounds
    lower[:] = 0.0
    assert youbot_pair.bounds[0][0] == -2.0


def test_middle_is_the_centre_of_the_bounds_and_part1_x0_lies_inside(youbot_pair):
    lower, upper = youbot_pair.bounds
    np.testing.assert_allclose(youbot_pair.middle, (lower + upper) / 2)
    assert youbot_pair.in_bounds(paper.PART1_X0)[0]


def test_to_q_from_q_round_trip_on_the_youbots(youbot_pair):
    X = youbot_pair.sample(50, np.random.default_rng(3))
    for x in X:
        q = youbot_pair.to_q(x)
        assert q.shape == (youbot_pair.model.nq,)
        np.testing.assert_allclose(youbot_pair.from_q(q), x, atol=1e-12)
    # every youBot joint is bounded and 1-DOF: q is x itself
    np.testing.assert_allclose(youbot_pair.to_q(X[0]), X[0], atol=1e-15)


# ---- other models, bad input -------------------------------------------------------------------

ARM_URDF = """\
<?xml version="1.0"?>
<robot name="small_arm">
  <link name="base"/>
  <link name="l1"/>
  <link name="l2"/>
  <link name="tip"/>
  <joint name="spin" type="continuous">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="l2"/><child link="tip"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
  </joint>
</robot>
"""


def _write(tmp_path, name: str, text: str):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_every_model_error_is_a_coopik_error():
    for cls in (ModelError, FrameNotFound, JointNotFound, BoundsError):
        assert issubclass(cls, CoopikError)


def test_missing_file_raises_model_error_naming_the_file(tmp_path):
    path = tmp_path / "no_such_robot.urdf"
    with pytest.raises(ModelError, match="no_such_robot.urdf"):
        coopik.CooperativeRobot.from_file(path, ["tip"])


def test_malformed_xml_raises_model_error_naming_the_file(tmp_path):
    text = ARM_URDF.replace('<robot name="small_arm">', '<robot name="small_arm"')  # unclosed tag
    path = _write(tmp_path, "broken.urdf", text)
    with pytest.raises(ModelError, match="broken.urdf"):
        coopik.CooperativeRobot.from_file(path, ["tip"], bounds={"spin": (-3, 3)})


def test_joint_naming_a_missing_link_raises_model_error_naming_joint_and_link(tmp_path):
    path = _write(tmp_path, "ghost.urdf", ARM_URDF.replace('<child link="l2"/>', '<child link="ghost_link"/>'))
    with pytest.raises(ModelError) as err:
        coopik.CooperativeRobot.from_file(path, ["tip"], bounds={"spin": (-3, 3)})
    message = str(err.value)
    assert "ghost.urdf" in message and "elbow" in message and "ghost_link" in message


def test_xacro_with_an_undefined_property_raises_model_error_naming_file_and_property(tmp_path):
    path = _write(
        tmp_path,
        "bad.urdf.xacro",
        """\
        <?xml version="1.0"?>
        <robot name="x" xmlns:xacro="http://www.ros.org/wiki/xacro">
          <link name="base"><visual><geometry><box size="${undefined_size} 1 1"/></geometry></visual></link>
        </robot>
        """,
    )
    with pytest.raises(ModelError) as err:
        coopik.CooperativeRobot.from_file(path, ["base"])
    assert "bad.urdf.xacro" in str(err.value) and "undefined_size" in str(err.value)


def test_xacro_args_on_a_plain_urdf_raise_model_error(tmp_path):
    path = _write(tmp_path, "arm.urdf", ARM_URDF)
    with pytest.raises(ModelError, match="xacro"):
        coopik.CooperativeRobot.from_file(path, ["tip"], xacro_args={"a": "1"}, bounds={"spin": (-3, 3)})


def test_unknown_end_effector_frame_raises_frame_not_found_listing_the_frames(tmp_path):
    path = _write(tmp_path, "arm.urdf", ARM_URDF)
    with pytest.raises(FrameNotFound) as err:
        coopik.CooperativeRobot.from_file(path, ["gripper"], bounds={"spin": (-3, 3)})
    message = str(err.value)
    assert "gripper" in message
    for link in ("base", "l1", "l2", "tip"):
        assert link in message


def test_unknown_youbot_frame_is_frame_not_found_and_a_coopik_error():
    with pytest.raises(CoopikError, match="mm3_tool"):
        coopik.CooperativeRobot.load("youbots", ["mm1_tool", "mm3_tool"])


def test_continuous_joint_without_bounds_loads_unbounded_and_only_a_population_solver_asks_for_bounds(tmp_path):
    path = _write(tmp_path, "arm.urdf", ARM_URDF)
    robot = coopik.CooperativeRobot.from_file(path, ["tip"])
    assert robot.unbounded() == ["spin"]
    assert robot.middle[0] == 0.0  # the neutral angle where there is no middle
    target = robot.positions(np.array([2.0, 0.4]))[0, 0]
    sol = coopik.solve_ik(robot, target, np.zeros((0, 3)), robot.middle, "lm")
    assert sol.found and sol.errors[0] < 1e-9
    with pytest.raises(BoundsError, match="spin"):
        coopik.solve_ik(robot, target, np.zeros((0, 3)), robot.middle, "sde")
    with pytest.raises(BoundsError, match="spin"):
        robot.sample(3)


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


def test_urdf_with_an_xml_encoding_declaration_loads(tmp_path):
    text = ARM_URDF.replace('<?xml version="1.0"?>', '<?xml version="1.0" encoding="utf-8"?>')
    path = _write(tmp_path, "declared.urdf", text)
    robot = coopik.CooperativeRobot.from_file(path, ["tip"], bounds={"spin": (-3, 3)})
    assert robot.dof == 2


def test_tiago_dual_from_example_robot_data_has_15_decision_variables():
    robot = coopik.CooperativeRobot.from_example_robot_data("tiago_dual", ["arm_left_tool_link", "arm_right_tool_link"])
    assert robot.dof == 15
    assert robot.n_ee == 2
    assert robot.joint_names[0] == "torso_lift_joint"
    lower, upper = robot.bounds
    assert np.all(np.isfinite(lower)) and np.all(np.isfinite(upper)) and np.all(lower < upper)
    assert robot.positions(robot.middle).shape == (1, 2, 3)


def test_unknown_example_robot_data_name_raises_model_error_listing_robots():
    with pytest.raises(ModelError, match="tiago_dual"):
        coopik.CooperativeRobot.from_example_robot_data("no_such_robot", ["tool"])


# ---- a single end-effector given as a string, wrong-width decision vectors -----------------------


def test_load_with_one_end_effector_given_as_a_string_gives_one_end_effector_and_its_chain():
    robot = coopik.CooperativeRobot.load("youbots", "mm1_tool")
    assert robot.n_ee == 1 and robot.end_effectors == ["mm1_tool"]
    assert robot.dof == 8 and all(name.startswith("mm1_") for name in robot.joint_names)
    assert robot.spec["end_effectors"] == ["mm1_tool"]
    x = paper.PART1_X0[:8]
    assert robot.positions(x).shape == (1, 1, 3)
    np.testing.assert_allclose(robot.positions(x)[0, 0], [0.5517, 0.0, 0.4009], atol=1e-4)
    assert coopik.CooperativeRobot.from_spec(robot.spec).n_ee == 1


@pytest.mark.parametrize("shape", [(3,), (15,), (17,), (1, 16)])
def test_to_q_with_a_vector_of_the_wrong_shape_raises_input_error(youbot_pair, shape):
    with pytest.raises(coopik.exceptions.InputError, match="16"):
        youbot_pair.to_q(np.zeros(shape))


# ---- lenient where the URDF spec is lenient; xacro arguments; unreadable files ------------------

DATA = Path(__file__).resolve().parent / "data"
CENTAURO_HANDS = ["ball1_tip", "ball2_tip"]  # the tips of its two 6-DOF arms


def test_centauro_loads_although_its_wheel_joints_have_no_position_limits():
    # centauro's four wheel joints are `revolute` with <limit effort velocity> only: lower and
    # upper are optional in the URDF spec; the wheels are off the arm chains and stay locked
    with pytest.warns(UserWarning, match="j_wheel_1") as record:
        robot = coopik.CooperativeRobot.from_example_robot_data("centauro", CENTAURO_HANDS)
    assert len([w for w in record if "j_wheel" in str(w.message)]) == 1  # one warning names them all
    assert all(f"j_wheel_{i}" in str(record[0].message) for i in range(1, 5))
    assert robot.dof == 13 and robot.joint_names[0] == "torso_yaw"
    assert {f"j_wheel_{i}" for i in range(1, 5)} <= set(robot.locked_joints)
    lower, upper = robot.bounds
    assert np.all(np.isfinite(lower)) and np.all(np.isfinite(upper)) and np.all(lower < upper)
    # the positions equal Pinocchio's own FK of the file, loaded without coopik
    files = {p.stem: p for p in coopik.robot.example_robot_data_dir().glob("*/urdf/*.urdf")}
    model = pin.buildModelFromUrdf(str(files["centauro"]))
    data = model.createData()
    for x in (robot.middle, robot.sample(1, 3)[0]):
        pin.framesForwardKinematics(model, data, robot.full_q(x))
        expected = [data.oMf[model.getFrameId(name)].translation for name in CENTAURO_HANDS]
        np.testing.assert_allclose(robot.positions(x)[0], expected, atol=1e-12)


BRANCHED_URDF = ARM_URDF.replace(
    "</robot>",
    """\
  <link name="wheel"/>
  <joint name="wheel_joint" type="revolute">
    <parent link="base"/><child link="wheel"/>
    <origin xyz="0 0.2 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit effort="1" velocity="1"/>
  </joint>
</robot>""",
)


def test_a_joint_off_the_chain_without_lower_and_upper_is_locked_with_one_warning_naming_it(tmp_path):
    path = _write(tmp_path, "branched.urdf", BRANCHED_URDF)
    with pytest.warns(UserWarning, match="wheel_joint"):
        robot = coopik.CooperativeRobot.from_file(path, ["tip"], bounds={"spin": (-3, 3)})
    assert robot.joint_names == ["spin", "elbow"] and robot.locked_joints == ["wheel_joint"]


NO_ELBOW_LIMITS = [
    ARM_URDF.replace('<limit lower="-1" upper="1" effort="1" velocity="1"/>', limit)
    for limit in ('<limit effort="1" velocity="1"/>', '<limit upper="1" effort="1" velocity="1"/>')
]


@pytest.mark.parametrize("text", NO_ELBOW_LIMITS, ids=["no-lower-no-upper", "no-lower"])
def test_a_joint_on_an_end_effector_chain_without_lower_or_upper_is_a_bounds_error_naming_it(tmp_path, text):
    path = _write(tmp_path, "no_limits.urdf", text)
    with pytest.raises(BoundsError) as err:
        coopik.robot.load_model_source(path, end_effectors=["tip"], bounds=["spin"])
    message = str(err.value)
    assert message.startswith(f"{path}: ") and "'elbow' (to 'tip')" in message and "'lower'" in message
    assert "spin" not in message.split("e.g.")[0]
    # the same joint is fine with its bounds given, or with the end-effector before it
    coopik.robot.load_model_source(path, end_effectors=["tip"], bounds={"spin": (-3, 3), "elbow": (-0.5, 0.5)})
    with pytest.warns(UserWarning, match="elbow"):
        coopik.robot.load_model_source(path, end_effectors=["l1"])


@pytest.mark.parametrize("text", NO_ELBOW_LIMITS[:1])
def test_from_file_refuses_a_chain_joint_without_limits_and_takes_its_bounds(tmp_path, text):
    path = _write(tmp_path, "no_limits.urdf", text)
    with pytest.raises(BoundsError, match="'elbow' \\(to 'tip'\\)"):
        coopik.CooperativeRobot.from_file(path, ["tip"], bounds={"spin": (-3, 3)})
    robot = coopik.CooperativeRobot.from_file(path, ["tip"], bounds={"spin": (-3, 3), "elbow": (-0.5, 0.5)})
    np.testing.assert_allclose(robot.bounds[1], [3.0, 0.5])


def test_a_joint_without_effort_stays_an_error_naming_the_joint(tmp_path):
    # the URDF spec requires effort and velocity (Pinocchio's parser refuses the file without them)
    path = _write(tmp_path, "no_effort.urdf", ARM_URDF.replace('effort="1" ', ""))
    with pytest.raises(ModelError) as err:
        coopik.CooperativeRobot.from_file(path, ["tip"], bounds={"spin": (-3, 3)})
    assert "no_effort.urdf" in str(err.value) and "elbow" in str(err.value) and "effort" in str(err.value)


TWO_ARGS = DATA / "two_args.urdf.xacro"


def test_declared_xacro_arguments_including_one_from_an_included_file_are_applied():
    robot = coopik.CooperativeRobot.from_file(TWO_ARGS, ["l_tip"], xacro_args={"prefix": "l_", "length": "2"})
    assert robot.joint_names == ["l_slide"]
    np.testing.assert_allclose(robot.bounds[1], [2.0])


def test_an_unknown_xacro_argument_is_a_model_error_listing_the_declared_ones():
    with pytest.raises(ModelError) as err:
        coopik.CooperativeRobot.from_file(TWO_ARGS, ["tip"], xacro_args={"prefx": "l_"})
    assert str(err.value) == f"{TWO_ARGS}: unknown xacro argument 'prefx'; the file declares: length, prefix"


def test_an_unknown_xacro_argument_of_a_file_declaring_none_says_so(tmp_path):
    path = _write(
        tmp_path, "plain.urdf.xacro", ARM_URDF.replace("<robot ", '<robot xmlns:xacro="http://www.ros.org/wiki/xacro" ')
    )
    with pytest.raises(ModelError) as err:
        coopik.robot.load_model_source(path, {"gui": "false"})
    assert str(err.value) == f"{path}: unknown xacro argument 'gui'; the file declares none"


@pytest.mark.parametrize("command", ["info", "urdf"])
def test_cli_with_an_unknown_xacro_argument_exits_2_with_one_line(capfd, tmp_path, command):
    from coopik import cli

    argv = [command, str(TWO_ARGS), "--xacro-arg", "prefx=1"] + (
        ["-o", str(tmp_path / "out.urdf")] if command == "urdf" else []
    )
    assert cli.main(argv) == 2
    out, err = capfd.readouterr()
    assert (
        err
        == f"coopik {command}: error: {TWO_ARGS}: unknown xacro argument 'prefx'; the file declares: length, prefix\n"
    )
    assert not (tmp_path / "out.urdf").exists()


def _truncated_real_urdf(tmp_path):
    files = {p.stem: p for p in coopik.robot.example_robot_data_dir().glob("*/urdf/*.urdf")}
    text = files["ur5_robot"].read_text()
    return _write(tmp_path, "ur5_truncated.urdf", text[: len(text) // 2])


def _not_xml(tmp_path):
    return _write(tmp_path, "notes.urdf", "This robot has two arms and four wheels.\n")


@pytest.mark.parametrize("make", [_truncated_real_urdf, _not_xml])
def test_a_truncated_or_non_xml_urdf_is_one_model_error_naming_the_file_and_no_chatter(capfd, tmp_path, make):
    path = make(tmp_path)
    with pytest.raises(ModelError) as err:
        coopik.CooperativeRobot.from_file(path, ["tool0"])
    message = str(err.value)
    assert message.startswith(f"{path}: not well-formed XML: ") and "line" in message and "\n" not in message
    assert capfd.readouterr() == ("", "")


@pytest.mark.parametrize("make", [_truncated_real_urdf, _not_xml])
def test_cli_info_on_a_truncated_or_non_xml_urdf_exits_2_with_exactly_one_line(capfd, tmp_path, make):
    from coopik import cli

    path = make(tmp_path)
    for argv in (["info", str(path)], ["info", str(path), "--end-effectors", "tool0"]):
        assert cli.main(argv) == 2
        out, err = capfd.readouterr()
        assert out == "" and err.count("\n") == 1, err
        assert err.startswith(f"coopik info: error: {path}: not well-formed XML: ")


@pytest.mark.parametrize("command", ["info", "urdf"])
def test_cli_help_of_info_and_urdf_says_model_files_are_trusted_like_code(capsys, command):
    from coopik import cli

    with pytest.raises(SystemExit):
        cli.main([command, "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "trusted" in text and "Python" in text


def test_a_urdf_pinocchio_refuses_is_one_model_error_with_its_reason_and_no_chatter(capfd, tmp_path):
    path = _write(tmp_path, "two_roots.urdf", '<robot name="r"><link name="a"/><link name="b"/></robot>')
    with pytest.raises(ModelError) as err:
        coopik.CooperativeRobot.from_file(path, ["a"])
    assert str(err.value).startswith(f"{path}: Pinocchio could not build a model: ") and "root" in str(err.value)
    assert capfd.readouterr() == ("", "")
