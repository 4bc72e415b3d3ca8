"""Tests of coopik.model.robot: the youBot pair against the paper's DH chain, its variables and bounds, errors.

The reference forward kinematics below is written from reconstruction.md §2 alone
(eqs. 3, 6-8, 24, Table 1, bTm of §2.3); it shares no code with coopik or Pinocchio. The
loaders, the URDF checks, x <-> q and the chains have their own tests (test_description,
test_urdf_validation, test_variables, test_chains, test_shipped).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from model_support import ARM_URDF
from model_support import write as _write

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


# ---- the youBots' variables and bounds ------------------------------------------------------------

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


# ---- other models, one end-effector, bad input -------------------------------------------------


def test_every_model_error_is_a_coopik_error():
    for cls in (ModelError, FrameNotFound, JointNotFound, BoundsError):
        assert issubclass(cls, CoopikError)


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
