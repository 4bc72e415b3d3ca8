"""Continuity as part of "found": step limits, jumps, and the planner that avoids them where it can."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import coopik
from coopik.exceptions import SettingsError
from coopik.run.continuity import DEFAULT_MAX_STEP, find_jumps, step_limits
from coopik.task import load_task

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "tasks"


def test_default_step_limits_follow_the_kind_of_each_variable(youbot_pair):
    limits = step_limits(youbot_pair)
    angular = np.asarray(youbot_pair.angular)
    assert np.all(limits.allowed[angular] == DEFAULT_MAX_STEP["angle"])
    assert np.all(limits.allowed[~angular] == DEFAULT_MAX_STEP["length"])
    assert not angular[youbot_pair.joint_names.index("mm1_base_x")]


def test_a_joint_name_overrides_its_kind_and_false_checks_nothing(youbot_pair):
    limits = step_limits(youbot_pair, {"angle": 0.1, "mm2_base_theta": 1.5})
    j = youbot_pair.joint_names.index("mm2_base_theta")
    assert limits.allowed[j] == 1.5
    assert limits.allowed[youbot_pair.joint_names.index("mm1_base_theta")] == 0.1
    assert step_limits(youbot_pair, False) is None


@pytest.mark.parametrize("bad", [{"elbow": 0.1}, {"angle": 0.0}, {"angle": -1}, {"angle": True}, 0.3, "0.3"])
def test_bad_step_limits_are_refused_naming_the_field(youbot_pair, bad):
    with pytest.raises(SettingsError) as err:
        step_limits(youbot_pair, bad)
    assert err.value.field == "max_step"


def test_a_jump_names_the_variable_whose_step_is_largest_against_its_limit():
    allowed = np.array([0.2, 0.5])
    x = np.array([[0.0, 0.0], [0.1, 0.4], [0.35, 0.5], [0.36, 1.6]])
    jumps = find_jumps(x, None, allowed)
    assert jumps.joint.tolist() == [-1, -1, 0, 1]  # 0.25 > 0.2 at point 2; 1.1 > 0.5 at point 3
    assert jumps.step[2:].tolist() == pytest.approx([0.25, 1.1])


def test_the_move_from_x0_is_not_judged_but_a_chunk_is_judged_against_the_point_before_it():
    allowed = np.array([0.1])
    assert find_jumps(np.array([[5.0]]), None, allowed).joint.tolist() == [-1]
    assert find_jumps(np.array([[5.0]]), np.array([0.0]), allowed).joint.tolist() == [0]


def _carry(task_file: Path, planner: str, robot=None):
    task = load_task(task_file)
    robot = robot or task.build_robot()
    options = task.goal_options(robot) | {"planner": planner}
    poses, grasps = task.object_poses(), np.array(task.task.object.grasps)
    return coopik.track_object(robot, poses, grasps, task.initial_x(robot), progress=False, **options)


def _steps_after_first(result) -> float:
    return float(np.abs(np.diff(result.x, axis=0)).max())


@pytest.mark.slow
def test_the_bar_carried_once_around_the_circle_is_one_continuous_motion_with_the_paper_bounds():
    result = _carry(EXAMPLES / "carry_bar_circle.yaml", "multistart")
    assert result.found.all()
    assert result.errors.max() < 1e-6 and np.nanmax(result.orientation_errors) < 1e-6
    assert _steps_after_first(result) <= 0.2
    assert result.jumps == []
    lower, upper = result.robot().bounds
    assert np.all((result.x >= lower) & (result.x <= upper))


@pytest.mark.slow
def test_greedy_tracking_of_the_same_carry_jumps_at_a_heading_bound_and_says_so():
    result = _carry(EXAMPLES / "carry_bar_circle.yaml", "greedy")
    assert result.jumps, "point-by-point tracking from x0 runs a base heading into its bound"
    for jump in result.jumps:
        assert jump["step"] > jump["allowed"]
        assert not result.found[jump["point"]]
    assert any(j["joint"].endswith("base_theta") and j["step"] > 3.0 for j in result.jumps)


@pytest.mark.slow
def test_twice_around_has_no_continuous_motion_with_bounded_headings_and_one_without_bounds():
    bounded = _carry(EXAMPLES / "carry_bar_circle_twice.yaml", "multistart")
    assert bounded.jumps and not bounded.found.all()
    assert {j["point"] for j in bounded.jumps} == set(np.flatnonzero(bounded.jump_joint >= 0).tolist())
    free = coopik.CooperativeRobot.youbots(xacro_args={"base_heading": "continuous"})
    unbounded = _carry(EXAMPLES / "carry_bar_circle_twice.yaml", "multistart", robot=free)
    assert unbounded.found.all() and unbounded.jumps == []
    assert _steps_after_first(unbounded) <= 0.2


def test_the_shipped_heading_option_turns_the_base_without_bounds_and_keeps_the_paper_model_by_default():
    paper = coopik.CooperativeRobot.youbots()
    free = coopik.CooperativeRobot.youbots(xacro_args={"base_heading": "continuous"})
    j = paper.joint_names.index("mm1_base_theta")
    assert paper.bounds[0][j] == pytest.approx(-np.pi) and paper.bounds[1][j] == pytest.approx(np.pi)
    assert free.joint_names == paper.joint_names
    assert not np.isfinite(free.bounds[0][j]) and not np.isfinite(free.bounds[1][j])
    x = paper.middle.copy()
    x[j] = 3.0
    y = x.copy()
    y[j] = 3.0 + 2 * np.pi  # one more turn: the same pose, a value only the continuous base may take
    assert np.allclose(free.positions(y[None]), paper.positions(x[None]), atol=1e-12)


def test_a_saved_run_keeps_its_jumps_per_point_and_in_the_summary(tmp_path, youbot_pair):
    from coopik import paper

    path = coopik.paths.circular(6)
    result = coopik.track_path(
        youbot_pair, path, paper.RELATIVE, paper.x0(1), progress=False, out=tmp_path, max_step={"length": 1e-4}
    )
    assert result.jumps, "the base moves more than 0.1 mm between the circle's points"
    loaded = coopik.TrackingResult.load(tmp_path)
    assert loaded.jumps == result.jumps
    assert np.array_equal(loaded.found, result.found)
    import json

    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["jumps"] == result.jumps
    assert summary["continuity"]["max_step"]["length"] == 1e-4
