"""Tests of coopik.solvers: every algorithm behind solve_ik / track_path, and what lm and
hybrid promise (bounds, reach then least motion, restarts, the global rescue, determinism,
the Pinocchio fallback, resumable tracking, settings errors). The interface every algorithm
shares, and its registry: tests/test_solvers_base.py.

Independent references: end-effector errors recomputed from ``robot.positions``; a
minimum-motion IK solution computed here with numpy (checked first-order optimal; it agrees
with scipy's SLSQP to 1e-15, but scipy is not a test dependency); the closed-form IK of a
planar two-link arm (tests/data/planar_limited_arm.urdf).
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest

import coopik
import coopik.run.tracker
from coopik import paper
from coopik.exceptions import SettingsError
from coopik.solvers import PHASES, HybridSettings, LMSettings, LocalSolver, get_solver

DATA = Path(__file__).resolve().parents[1] / "data"
PLANAR_ARM = DATA / "planar_limited_arm.urdf"  # 2 links of 1 m about z; shoulder in [0.1, 2 pi - 0.1]
NO_RELATIVE = np.zeros((0, 3))  # one end-effector: no relative vectors

LOCAL_ALGORITHMS = [n for n in coopik.algorithms() if isinstance(get_solver(n), LocalSolver)]
FIRST_CIRCLE_POINT = coopik.paths.circular(200)[0]


@pytest.fixture(scope="module")
def planar_arm() -> coopik.CooperativeRobot:
    return coopik.CooperativeRobot.from_file(PLANAR_ARM, ["tip"])


def _planar_target(radius: float, angle: float) -> np.ndarray:
    return radius * np.array([math.cos(angle), math.sin(angle), 0.0])


def _planar_ik(radius: float, angle: float) -> list[np.ndarray]:
    """Closed-form IK of the 1 m + 1 m planar arm (shoulder angle mod 2 pi): both elbow branches."""
    elbow = math.acos((radius**2 - 2.0) / 2.0)
    return [np.array([(angle - s * elbow / 2) % (2 * math.pi), s * elbow]) for s in (1.0, -1.0)]


# The joint-limit local minimum of the planar arm: the shoulder starts 0.3 rad above its lower
# limit (0.1), the target lies at -0.3 rad, i.e. 0.4 rad below that limit across the 0.2 rad gap.
STALL_X_PREV = np.array([0.4, 0.0])
STALL_RADIUS, STALL_ANGLE = 1.99, -0.3
STALL_TARGET = _planar_target(STALL_RADIUS, STALL_ANGLE)


def _targets(target, relative) -> np.ndarray:
    return np.vstack([target, np.asarray(target) + np.asarray(relative)])


def _margin_inside(robot, x) -> float:
    """How far x lies inside the bounds (negative: outside) [m or rad]."""
    lower, upper = robot.bounds
    return float(min((x - lower).min(), (upper - x).min()))


# ---- the local solvers from x_prev ----------------------------------------------------------------


@pytest.mark.parametrize("algorithm", LOCAL_ALGORITHMS)
def test_local_solvers_reach_the_first_circle_point_to_1e_9_from_x_prev(youbot_pair, algorithm):
    sol = coopik.solve_ik(youbot_pair, FIRST_CIRCLE_POINT, paper.RELATIVE, paper.PART1_X0, algorithm=algorithm, rng=0)
    assert sol.found and sol.errors.max() < 1e-9
    assert sol.phase == "local"


# ---- lm keeps inside the bounds --------------------------------------------------------------------


def _near_limit_configurations(robot, n: int, seed: int, offset: float) -> np.ndarray:
    """n configurations with about half of the joints within ``offset`` of a limit."""
    rng = np.random.default_rng(seed)
    lower, upper = robot.bounds
    X = robot.sample(n, rng)
    at_limit = rng.random(X.shape) < 0.5
    low_side = rng.random(X.shape) < 0.5
    return np.where(at_limit, np.where(low_side, lower + offset, upper - offset), X)


@pytest.mark.parametrize("margin", [LMSettings().margin, 1e-3])
def test_lm_answers_to_cold_targets_of_near_limit_configurations_lie_inside_by_the_margin(youbot_pair, margin):
    X = _near_limit_configurations(youbot_pair, 20, seed=3, offset=1e-7)
    P = youbot_pair.positions(X)
    settings = LMSettings(margin=margin)
    for k in range(X.shape[0]):
        sol = coopik.solve_ik(
            youbot_pair, P[k, 0], P[k, 1:] - P[k, 0], youbot_pair.middle, algorithm="lm", settings=settings, rng=k
        )
        assert _margin_inside(youbot_pair, sol.x) >= margin * (1 - 1e-6), k
        assert sol.in_bounds


def test_lm_from_x_prev_on_its_limits_reaches_its_own_targets_inside_the_bounds(youbot_pair):
    # x_prev exactly on limits (allowed: bounds are inclusive). The solution x_prev itself is
    # not acceptable (it is not inside by the margin), and a solution just inside need not
    # exist (all the joints on limits may not be able to move inward together along the
    # solution manifold), so a restart may go far: only inside and found are promised.
    X = _near_limit_configurations(youbot_pair, 20, seed=4, offset=0.0)
    P = youbot_pair.positions(X)
    margin = LMSettings().margin
    for k in range(X.shape[0]):
        # random configurations on their limits may overlap themselves: the bounds, not collision, are tested
        sol = coopik.solve_ik(youbot_pair, P[k, 0], P[k, 1:] - P[k, 0], X[k], algorithm="lm", rng=k, collision=False)
        assert sol.found, k
        assert _margin_inside(youbot_pair, sol.x) >= margin * (1 - 1e-6), k


@pytest.mark.parametrize("algorithm", LOCAL_ALGORITHMS)
def test_unreachable_target_is_reported_not_found_with_x_stalled_on_a_limit_inside_the_bounds(youbot_pair, algorithm):
    # the master's base can go to x = 2 m and its arm reaches about 0.75 m beyond the base
    # centre: a master target at x = 2.92 m passes the loose reach check but no configuration
    # reaches it. The base must stall on its x limit, inside by the margin.
    lower, upper = youbot_pair.bounds
    target = np.array([upper[0] + 0.92, 0.0, 0.35])
    sol = coopik.solve_ik(youbot_pair, target, paper.RELATIVE, paper.PART1_X0, algorithm=algorithm, rng=0)
    assert not sol.found
    assert sol.errors.min() > 0.1
    margin = LMSettings().margin
    assert _margin_inside(youbot_pair, sol.x) >= margin * (1 - 1e-6)
    assert upper[0] - sol.x[0] == pytest.approx(margin, rel=1e-6)  # mm1_base_x on its upper limit


# ---- reach first, then least motion ----------------------------------------------------------------


# lm's refine phase stops once a step would shorten the motion by less than a millionth of it
MOTION_RTOL = 1e-6


def _minimum_motion(robot, targets, x_prev) -> np.ndarray:
    """argmin |x - x_prev| subject to p(x) = targets, near x_prev, by numpy alone.

    The fixed-point iteration x <- x_prev + J^+ (r + J (x - x_prev)) (Gauss-Newton on the
    Lagrange conditions, full steps, no filter); its fixed point reaches the targets with
    x - x_prev in the row space of J, which is checked, as is the bounds.
    """
    m = targets.size
    x = x_prev.copy()
    for _ in range(100):
        pos, _, jac = robot.jacobians(x)
        J = jac[0][:, :3, :].reshape(m, -1)
        step = x_prev + np.linalg.pinv(J) @ ((targets - pos[0]).ravel() + J @ (x - x_prev)) - x
        x = x + step
        if np.abs(step).max() < 1e-14:
            break
    pos, _, jac = robot.jacobians(x)
    J = jac[0][:, :3, :].reshape(m, -1)
    null_space = np.eye(x.size) - np.linalg.pinv(J) @ J
    assert np.abs(pos[0] - targets).max() < 1e-12
    assert np.linalg.norm(null_space @ (x - x_prev)) < 1e-12  # first-order optimal
    assert robot.in_bounds(x)[0]
    return x


def _nearby_target(robot, distance: float) -> tuple[np.ndarray, np.ndarray]:
    p0 = robot.positions(paper.PART1_X0)[0, 0]
    direction = np.array([0.6, -0.5, 0.6]) / np.linalg.norm([0.6, -0.5, 0.6])
    target = p0 + distance * direction
    return target, _targets(target, paper.RELATIVE)


def test_lm_reaches_a_target_1cm_away_to_1e_9(youbot_pair):
    target, targets = _nearby_target(youbot_pair, 0.01)
    sol = coopik.solve_ik(youbot_pair, target, paper.RELATIVE, paper.PART1_X0, algorithm="lm")
    assert sol.found and sol.errors.max() < 1e-9
    np.testing.assert_allclose(youbot_pair.positions(sol.x)[0], targets, rtol=0, atol=1e-9)


def test_lm_moves_no_more_than_the_numpy_minimum_motion_solution_for_a_1cm_move(youbot_pair):
    target, targets = _nearby_target(youbot_pair, 0.01)
    sol = coopik.solve_ik(youbot_pair, target, paper.RELATIVE, paper.PART1_X0, algorithm="lm")
    reference = np.linalg.norm(_minimum_motion(youbot_pair, targets, paper.PART1_X0) - paper.PART1_X0)
    assert sol.motion <= reference * (1 + MOTION_RTOL) + MOTION_RTOL


@pytest.mark.parametrize("distance", [0.01, 0.1])
def test_lm_refine_phase_moves_no_more_than_reaching_alone(youbot_pair, distance):
    target, _ = _nearby_target(youbot_pair, distance)
    default = coopik.solve_ik(youbot_pair, target, paper.RELATIVE, paper.PART1_X0, algorithm="lm")
    reach_only = coopik.solve_ik(
        youbot_pair, target, paper.RELATIVE, paper.PART1_X0, algorithm="lm", settings=LMSettings(refine_iterations=0)
    )
    assert default.found and reach_only.found
    assert default.motion <= reach_only.motion + 1e-12


def test_lm_moves_no_more_than_the_numpy_minimum_motion_solution_for_a_10cm_move(youbot_pair):
    # "reach first, then least motion": past a tiny move the reach phase alone leaves motion in
    # J's null space, which the refine phase is there to remove
    target, targets = _nearby_target(youbot_pair, 0.1)
    sol = coopik.solve_ik(youbot_pair, target, paper.RELATIVE, paper.PART1_X0, algorithm="lm")
    assert sol.found
    reference = np.linalg.norm(_minimum_motion(youbot_pair, targets, paper.PART1_X0) - paper.PART1_X0)
    assert sol.motion <= reference * (1 + MOTION_RTOL) + MOTION_RTOL


# ---- the joint-limit local minimum: lm stalls, hybrid's global phase solves it ---------------------


def test_lm_without_restarts_stalls_in_the_planar_arms_joint_limit_local_minimum(planar_arm):
    """From x_prev = (0.4, 0) the tip points at +0.4 rad; the target (radius 1.99 m) lies at
    -0.3 rad. Every descent step turns the shoulder down toward -0.3, but its lower limit 0.1
    stops it: with the shoulder there the elbow only reaches points within 1 m of the elbow
    joint, and the target is 1.14 m from it, so the error cannot vanish, and the only direction
    that lowers it points through the limit (a first-order stationary point of the bounded
    problem). Both solutions have the shoulder at 5.88 or 6.08 rad, at the other end of its
    range: reaching them means turning almost a full turn the other way, which first takes
    the tip away from the target, so no local descent from x_prev gets there.
    """
    sol = coopik.solve_ik(
        planar_arm, STALL_TARGET, NO_RELATIVE, STALL_X_PREV, algorithm="lm", settings=LMSettings(restarts=0)
    )
    assert not sol.found
    assert sol.errors[0] > 0.1
    assert sol.in_bounds and _margin_inside(planar_arm, sol.x) >= LMSettings().margin * (1 - 1e-6)
    lower, _ = planar_arm.bounds
    assert sol.x[0] - lower[0] == pytest.approx(LMSettings().margin, rel=1e-6)  # the shoulder on its limit
    assert sol.phase == "local"


def test_hybrid_without_restarts_solves_the_joint_limit_local_minimum_in_its_global_phase(planar_arm):
    sol = coopik.solve_ik(
        planar_arm, STALL_TARGET, NO_RELATIVE, STALL_X_PREV, algorithm="hybrid", settings=HybridSettings(restarts=0)
    )
    assert sol.found and sol.errors[0] < 1e-9 and sol.in_bounds
    assert sol.phase == "global"
    # one of the two closed-form solutions
    assert min(np.abs(sol.x - s).max() for s in _planar_ik(STALL_RADIUS, STALL_ANGLE)) < 1e-6


def test_lm_with_restarts_solves_the_joint_limit_local_minimum_by_a_restart(planar_arm):
    sol = coopik.solve_ik(
        planar_arm, STALL_TARGET, NO_RELATIVE, STALL_X_PREV, algorithm="lm", settings=LMSettings(restarts=20)
    )
    assert sol.found and sol.errors[0] < 1e-9
    assert sol.phase == "restart"
    assert min(np.abs(sol.x - s).max() for s in _planar_ik(STALL_RADIUS, STALL_ANGLE)) < 1e-6


# Restarts near x_prev first. The arm stretched out at shoulder angle 2 (a singular posture:
# the joints can only move the tip sideways) and a target 0.1 m inward along the arm: the first
# start cannot move at all. With the shoulder's range widened to [-6, 12] rad the target has six
# solutions, two per turn; the two of the turn x_prev is in move 0.71, the others about 6.
SINGULAR_X_PREV = np.array([2.0, 0.0])
SINGULAR_TARGET = _planar_target(1.9, 2.0)


@pytest.fixture(scope="module")
def multiturn_arm() -> coopik.CooperativeRobot:
    return coopik.CooperativeRobot.from_file(PLANAR_ARM, ["tip"], bounds={"shoulder": (-6.0, 12.0)})


def _nearest_motion() -> float:
    return min(np.linalg.norm(s - SINGULAR_X_PREV) for s in _planar_ik(1.9, 2.0))


def test_lm_first_start_at_a_singular_posture_cannot_move(multiturn_arm):
    sol = coopik.solve_ik(
        multiturn_arm, SINGULAR_TARGET, NO_RELATIVE, SINGULAR_X_PREV, algorithm="lm", settings=LMSettings(restarts=0)
    )
    assert not sol.found and sol.motion < 1e-9


def test_lm_first_restart_perturbs_x_prev_and_lands_on_the_nearest_solution(multiturn_arm):
    settings = LMSettings(restarts=1, near_restarts=1)
    for seed in range(10):
        sol = coopik.solve_ik(
            multiturn_arm, SINGULAR_TARGET, NO_RELATIVE, SINGULAR_X_PREV, algorithm="lm", settings=settings, rng=seed
        )
        assert sol.found and sol.phase == "restart", seed
        assert sol.motion == pytest.approx(_nearest_motion(), abs=1e-6), seed


def test_uniform_restarts_land_on_far_solutions_so_the_near_restart_check_discriminates(multiturn_arm):
    settings = LMSettings(restarts=1, near_restarts=0)
    motions = [
        coopik.solve_ik(
            multiturn_arm, SINGULAR_TARGET, NO_RELATIVE, SINGULAR_X_PREV, algorithm="lm", settings=settings, rng=seed
        ).motion
        for seed in range(10)
    ]
    assert max(motions) > 3.0


# ---- determinism ---------------------------------------------------------------------------------


@pytest.mark.parametrize("algorithm", LOCAL_ALGORITHMS)
def test_restarts_give_identical_x_for_the_same_seed_and_depend_on_the_seed(multiturn_arm, algorithm):
    settings = get_solver(algorithm).settings_class(restarts=20)

    def solve(seed):
        sol = coopik.solve_ik(
            multiturn_arm,
            SINGULAR_TARGET,
            NO_RELATIVE,
            SINGULAR_X_PREV,
            algorithm=algorithm,
            settings=settings,
            rng=seed,
        )
        assert sol.found and sol.phase == "restart"
        return sol.x

    runs = {seed: solve(seed) for seed in range(4)}
    for seed, x in runs.items():
        np.testing.assert_array_equal(solve(seed), x)
    assert len({tuple(x) for x in runs.values()}) > 1  # the restarts do draw from the seed


def test_hybrid_global_phase_gives_identical_x_for_the_same_seed(planar_arm):
    def solve(seed):
        return coopik.solve_ik(
            planar_arm,
            STALL_TARGET,
            NO_RELATIVE,
            STALL_X_PREV,
            algorithm="hybrid",
            settings=HybridSettings(restarts=0),
            rng=seed,
        )

    first = solve(3)
    assert first.phase == "global"
    np.testing.assert_array_equal(solve(3).x, first.x)


def test_hybrid_track_path_of_20_circle_points_is_identical_twice(youbot_pair):
    path = coopik.paths.circular(200)[:20]
    a, b = (
        coopik.track_path(youbot_pair, path, paper.RELATIVE, paper.PART1_X0, algorithm="hybrid", rng=9, progress=False)
        for _ in range(2)
    )
    for name in ("x", "errors", "found", "phase", "evaluations", "generations"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


# ---- the Pinocchio fallback -------------------------------------------------------------------------


@pytest.fixture(scope="module")
def youbot_pair_pinocchio() -> coopik.CooperativeRobot:
    robot = coopik.CooperativeRobot.youbots(backend="pinocchio")
    assert robot.backend == "pinocchio" and robot.tree_arrays is None
    return robot


@pytest.mark.parametrize("algorithm", LOCAL_ALGORITHMS)
def test_pinocchio_backend_solves_the_first_circle_point_like_the_compiled_backend(
    youbot_pair, youbot_pair_pinocchio, algorithm
):
    ref = coopik.solve_ik(youbot_pair, FIRST_CIRCLE_POINT, paper.RELATIVE, paper.PART1_X0, algorithm=algorithm, rng=0)
    sol = coopik.solve_ik(
        youbot_pair_pinocchio, FIRST_CIRCLE_POINT, paper.RELATIVE, paper.PART1_X0, algorithm=algorithm, rng=0
    )
    assert sol.found and sol.errors.max() < 1e-9
    np.testing.assert_allclose(sol.x, ref.x, rtol=0, atol=1e-9)


@pytest.mark.parametrize("algorithm", LOCAL_ALGORITHMS)
def test_pinocchio_backend_tracks_3_circle_points_like_the_compiled_backend(
    youbot_pair, youbot_pair_pinocchio, algorithm
):
    path = coopik.paths.circular(200)[:3]
    ref = coopik.track_path(
        youbot_pair, path, paper.RELATIVE, paper.PART1_X0, algorithm=algorithm, rng=0, progress=False
    )
    res = coopik.track_path(
        youbot_pair_pinocchio, path, paper.RELATIVE, paper.PART1_X0, algorithm=algorithm, rng=0, progress=False
    )
    assert res.found.all() and res.errors.max() < 1e-9
    assert res.phase.tolist() == ref.phase.tolist()
    np.testing.assert_allclose(res.x, ref.x, rtol=0, atol=1e-9)


# ---- tracking the paper's paths -------------------------------------------------------------------


@pytest.mark.parametrize("name", coopik.paths.names())
def test_hybrid_tracks_50_points_of_each_paper_path_to_1e_9_with_small_steps(youbot_pair, name):
    path = coopik.paths.get(name)(200)[:50]
    res = coopik.track_path(
        youbot_pair,
        path,
        paper.RELATIVE,
        paper.PART1_X0,
        algorithm="hybrid",
        rng=0,
        progress=False,
        objective=coopik.ProblemSettings(tolerance=1e-9),
    )
    assert res.completed == 50 and res.tolerance == 1e-9
    assert res.found.all()
    errors = np.linalg.norm(youbot_pair.positions(res.x) - res.targets, axis=2)
    assert errors.max() <= 1e-9
    assert youbot_pair.in_bounds(res.x).all()
    assert np.abs(np.diff(res.x, axis=0)).max() <= 0.02  # max joint step after the first point
    assert set(res.phase.tolist()) <= set(PHASES)


def test_resumed_hybrid_run_equals_an_uninterrupted_run(youbot_pair, tmp_path, monkeypatch):
    monkeypatch.setattr(coopik.run.tracker, "FIRST_CHUNK", 2)  # chunks of 2, 4, 8, ... points
    path = coopik.paths.circular(200)[:20]

    def track(**kwargs):
        return coopik.track_path(
            youbot_pair, path, paper.RELATIVE, paper.PART1_X0, algorithm="hybrid", rng=5, progress=False, **kwargs
        )

    reference = track()
    out = tmp_path / "run"

    def interrupt(k, sol):
        if k == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        track(out=out, on_point=interrupt)
    saved = coopik.TrackingResult.load(out).completed
    assert 5 < saved < 20
    seen = []
    resumed = track(out=out, resume=True, on_point=lambda k, sol: seen.append(k))
    assert seen == list(range(saved, 20))  # it continued, it did not start over
    for result in (resumed, coopik.TrackingResult.load(out)):
        for name in ("x", "errors", "found", "phase"):
            np.testing.assert_array_equal(getattr(result, name), getattr(reference, name), err_msg=name)


# ---- bad input ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "make, field",
    [
        (lambda: LMSettings(restarts=-1), "restarts"),
        (lambda: LMSettings(max_iterations=0), "max_iterations"),
        (lambda: LMSettings(margin=float("nan")), "margin"),
        (lambda: HybridSettings(restarts=-1), "restarts"),
        (lambda: HybridSettings(global_algorithm="nope"), "global_algorithm"),
        (lambda: HybridSettings(global_algorithm="lm"), "global_algorithm"),
        (lambda: HybridSettings(global_rounds=0), "global_rounds"),
        (lambda: HybridSettings(global_settings={"nope": 1}), "nope"),
    ],
)
def test_invalid_local_settings_raise_settings_error_naming_the_field(make, field):
    with pytest.raises(SettingsError, match=field):
        make()


def _asked_points(robot, x_start, x_prev, targets, kernel, seed) -> list[tuple[int, np.ndarray]]:
    """Every configuration the lm state machine asks for, with the start it belongs to (1-based)."""
    from coopik.solvers.lm_kernels import DONE, local_ask, local_state, local_tell

    D, m = robot.dof, 3 * targets.shape[0]
    state = local_state(D, m, np.clip(x_start, kernel.lower, kernel.upper))
    asked = []
    while state[0][0] != DONE:
        xt = local_ask(state, kernel, x_prev)
        if state[0][0] == DONE:
            break
        asked.append((max(int(state[0][3]), 1), xt.copy()))
        pos, _, jac = robot.jacobians(xt)
        residual = np.ascontiguousarray((targets - pos[0]).ravel())
        local_tell(state, kernel, x_prev, seed, residual, np.ascontiguousarray(jac[0][:, :3, :].reshape(m, D)))
    return asked


def test_restarts_are_drawn_around_x_prev_even_when_the_stalled_start_was_far_from_it(youbot_pair):
    from coopik.solvers.lm import local_kernel

    robot = youbot_pair
    x_prev = paper.x0(1)
    x_far = robot.sample(1, np.random.default_rng(5))[0]  # the first start: far from x_prev
    target = coopik.paths.circular(200)[0]
    targets = np.ascontiguousarray(np.vstack([target, target + paper.RELATIVE]))
    # one reach step per start: the far start stalls; then one restart, perturbed by 1e-3 of each range
    kernel = local_kernel(robot, 1e-9, LMSettings(max_iterations=1, restarts=1, near_restarts=1, near_scale=1e-3))
    asked = _asked_points(robot, x_far, x_prev, targets, kernel, seed=7)
    first = [x for start, x in asked if start == 1]
    restart = next(x for start, x in asked if start == 2)  # the restart's starting point
    stalled = first[-1]
    spread = np.abs(restart - x_prev) / kernel.span
    assert spread.max() < 6e-3  # within six standard deviations of x_prev, in every variable
    assert np.abs(stalled - x_prev).max() > 0.5  # and the stall was far from there
    assert np.linalg.norm(restart - x_prev) < 0.01 * np.linalg.norm(restart - stalled)


def test_a_step_crossing_a_lower_bound_pins_that_variable_on_it_and_the_others_still_meet_the_target(youbot_pair):
    from coopik.model.robot import youbots_xacro_path

    target = coopik.paths.circular(200)[0]
    x_prev = paper.x0(1)
    free = coopik.solve_ik(youbot_pair, target, paper.RELATIVE, x_prev, "lm")
    j = youbot_pair.joint_names.index("mm1_arm_joint_2")
    assert free.x[j] < x_prev[j] - 0.05  # the unbounded answer moves this joint down by 0.08 rad
    bound = 0.5 * (x_prev[j] + free.x[j])  # a lower bound half-way: the step toward it crosses it
    upper = float(youbot_pair.bounds[1][j])
    robot = coopik.CooperativeRobot.from_file(
        youbots_xacro_path(), list(youbot_pair.end_effectors), bounds={"mm1_arm_joint_2": (bound, upper)}
    )
    pinned = coopik.solve_ik(robot, target, paper.RELATIVE, x_prev, "lm")
    margin = LMSettings().margin
    assert pinned.found and pinned.errors.max() < 1e-9  # [m]: the target met exactly, the joint on its bound
    assert pinned.x[j] == pytest.approx(bound + margin, abs=1e-12)
    assert robot.in_bounds(pinned.x)[0]
    # what clipping the free answer afterwards would give misses the target by millimetres
    clipped = free.x.copy()
    clipped[j] = bound
    full = np.vstack([target, target + paper.RELATIVE])
    assert np.linalg.norm(robot.positions(clipped)[0] - full, axis=1).max() > 1e-3
    # the other variables moved to compensate: not the free answer with one joint changed
    others = np.arange(robot.dof) != j
    assert np.abs(pinned.x[others] - free.x[others]).max() > 1e-3


def _fresh_hybrid():
    """A hybrid solver of its own: the registry's instance remembers what this process warmed up."""
    from coopik.solvers.hybrid import HybridSolver

    return HybridSolver()


def test_hybrids_tracking_warm_up_leaves_the_global_search_for_the_first_miss(youbot_pair, monkeypatch):
    from coopik.solvers.population import PopulationSolver

    warmed = []
    monkeypatch.setattr(PopulationSolver, "_warm_up", lambda self, robot: warmed.append(self.name))
    solver = _fresh_hybrid()
    solver.warm_up(youbot_pair, rescue=False)
    assert warmed == []
    solver.warm_up(youbot_pair)
    assert warmed == ["sde"]


def test_the_first_miss_compiles_the_rescue_outside_its_points_time_and_says_so(planar_arm, monkeypatch):
    from coopik._core import numba_cache
    from coopik.problem.paper_objective import ProblemSettings

    solver = _fresh_hybrid()
    warm_up_rescue = solver._warm_up_rescue
    pause = 0.5  # [s] a stand-in for the compile

    def slow(robot, goals, settings):
        time.sleep(pause)
        warm_up_rescue(robot, goals, settings)

    monkeypatch.setattr(solver, "_warm_up_rescue", slow)
    monkeypatch.setattr(numba_cache, "indexed", lambda dispatchers: False)  # as on a fresh install
    told = []
    quiet = numba_cache.on_compile(told.append)
    try:
        settings = HybridSettings(restarts=0)
        path = np.array([STALL_TARGET, STALL_TARGET])  # the joint-limit local minimum: lm alone misses it
        solved = solver.track(
            planar_arm, path, NO_RELATIVE, STALL_X_PREV, ProblemSettings(tolerance=1e-9), settings,
            solver.point_seeds(0, 2),
        )  # fmt: skip
        again = solver.track(
            planar_arm, path, NO_RELATIVE, STALL_X_PREV, ProblemSettings(tolerance=1e-9), settings,
            solver.point_seeds(0, 2),
        )  # fmt: skip
    finally:
        quiet()
    assert solved.phase[0] == "global" and solved.found.all()
    assert solved.time.sum() < pause  # the rescue's own search, not its compile, in no point's time
    assert told == ["hybrid's rescue of a missed point"]  # once: the second track has it compiled
    np.testing.assert_array_equal(solved.x, again.x)


def test_the_first_miss_compiles_the_runs_own_global_search(planar_arm, monkeypatch):
    from coopik.problem.paper_objective import ProblemSettings
    from coopik.solvers.population import PopulationSolver

    warmed = []
    real = PopulationSolver._warm_up
    monkeypatch.setattr(PopulationSolver, "_warm_up", lambda self, robot: (warmed.append(self.name), real(self, robot)))
    solver = _fresh_hybrid()
    settings = HybridSettings(restarts=0, global_algorithm="de")
    path = np.array([STALL_TARGET, STALL_TARGET])
    solved = solver.track(
        planar_arm, path, NO_RELATIVE, STALL_X_PREV, ProblemSettings(tolerance=1e-9), settings, solver.point_seeds(0, 2)
    )
    assert solved.phase[0] == "global"
    assert warmed == ["de"]
