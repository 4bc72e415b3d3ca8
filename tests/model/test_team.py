"""Teams composed from several models (coopik.model.team, CooperativeRobot.team, robot.team in task files)."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import coopik
from coopik.cli.commands import main as cli_main
from coopik.exceptions import ModelError, TaskError
from coopik.model.team import TeamMember
from coopik.task import load_task

REPO = Path(__file__).resolve().parents[2]
TASKS = REPO / "examples" / "tasks"
YOUBOT_PAIR = [{"model": "youbot", "prefix": "mm1_"}, {"model": "youbot", "prefix": "mm2_", "pose": [0.0, -0.5, 0.0]}]


def _quiet(build):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        return build()


@pytest.fixture(scope="module")
def tiago_planar():
    return _quiet(
        lambda: coopik.CooperativeRobot.team(
            [{"model": "tiago_dual", "prefix": "tg_", "base": "planar"}],
            ["tg_arm_left_tool_link", "tg_arm_right_tool_link"],
        )
    )


def test_a_team_of_two_youbots_is_the_papers_pair_with_the_second_robots_pose_moved_into_the_world(youbot_pair):
    team = coopik.CooperativeRobot.team(YOUBOT_PAIR, ["mm1_tool", "mm2_tool"])
    assert team.joint_names == youbot_pair.joint_names
    np.testing.assert_array_equal(team.bounds[0], youbot_pair.bounds[0])
    X = youbot_pair.sample(200, 1)
    X_team = X.copy()
    X_team[:, youbot_pair.joint_names.index("mm2_base_y")] += 0.5  # the pose holds the -0.5 m the pair's x holds
    np.testing.assert_allclose(team.positions(X_team), youbot_pair.positions(X), atol=1e-12)


def test_a_team_of_three_youbots_equals_the_three_youbot_xacro():
    file = coopik.CooperativeRobot.from_file(
        REPO / "urdf" / "three_youbots.urdf.xacro", ["mm1_tool", "mm2_tool", "mm3_tool"]
    )
    team = coopik.CooperativeRobot.team(
        [{"model": "youbot", "prefix": p} for p in ("mm1_", "mm2_", "mm3_")], ["mm1_tool", "mm2_tool", "mm3_tool"]
    )
    assert team.dof == file.dof == 24 and team.joint_names == file.joint_names
    X = file.sample(100, 2)
    np.testing.assert_allclose(team.positions(X), file.positions(X), atol=1e-12)


def test_a_member_pose_turns_and_shifts_its_root_in_the_world():
    single = coopik.CooperativeRobot.team([{"model": "youbot", "prefix": "a_"}], ["a_tool"])
    turned = coopik.CooperativeRobot.team(
        [{"model": "youbot", "prefix": "a_", "pose": [1.0, 2.0, math.pi / 2]}], ["a_tool"]
    )
    X = single.sample(50, 3)
    p, q = single.positions(X)[:, 0], turned.positions(X)[:, 0]
    np.testing.assert_allclose(q, np.column_stack([1.0 - p[:, 1], 2.0 + p[:, 0], p[:, 2]]), atol=1e-12)


def test_base_planar_makes_a_fixed_base_model_mobile_with_unbounded_x_y_theta(tiago_planar):
    assert tiago_planar.joint_names[:3] == ["tg_base:x", "tg_base:y", "tg_base:theta"]
    assert tiago_planar.unbounded() == ["tg_base:x", "tg_base:y", "tg_base:theta"]
    x = tiago_planar.middle
    moved = x.copy()
    moved[:2] += [0.7, -0.3]
    np.testing.assert_allclose(
        tiago_planar.positions(moved) - tiago_planar.positions(x), [[[0.7, -0.3, 0.0]] * 2], atol=1e-12
    )


def test_tiago_dual_with_a_planar_base_tracks_the_papers_circle_with_its_grippers_relative_vector(tiago_planar):
    x0 = tiago_planar.middle
    p = tiago_planar.positions(x0)[0]
    res = coopik.track_path(tiago_planar, coopik.paths.circular(200), p[1:] - p[0], x0, progress=False)
    assert res.found.all() and res.errors.max() <= 1e-6
    assert res.in_bounds.all()


def test_members_with_colliding_names_are_a_model_error_asking_for_prefixes():
    with pytest.raises(ModelError, match="distinct prefixes"):
        coopik.CooperativeRobot.team([{"model": "youbot"}, {"model": "youbot"}], ["tool"])


def test_a_bad_base_or_pose_is_a_model_error_naming_the_member():
    with pytest.raises(ModelError, match="base must be one of fixed, planar, floating"):
        TeamMember("youbot", "mm1_", base="wheeled")
    with pytest.raises(ModelError, match="pose"):
        TeamMember("youbot", "mm1_", pose=(0.0, math.nan, 0.0))


def test_a_team_run_saved_to_disk_rebuilds_its_team_when_loaded(tmp_path):
    team = coopik.CooperativeRobot.team(YOUBOT_PAIR, ["mm1_tool", "mm2_tool"])
    x0 = team.middle
    p = team.positions(x0)[0]
    res = coopik.track_path(
        team,
        coopik.paths.circular(5, center=(p[0, 0] - 0.05, p[0, 1]), radius=0.05, z=float(p[0, 2])),
        p[1:] - p[0],
        x0,
        progress=False,
        out=tmp_path / "run",
    )
    again = coopik.TrackingResult.load(tmp_path / "run").robot()
    assert again.spec["team"][1]["pose"] == [0.0, -0.5, 0.0]
    np.testing.assert_allclose(again.positions(res.x), res.positions, atol=1e-12)


# ---- task files ------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["planar_bases", "floating_bases", "three_youbots", "team_youbot_tiago"])
def test_shipped_team_and_mobile_base_tasks_track_every_point_to_1e_9(name):
    task = load_task(TASKS / f"{name}.yaml")
    robot = _quiet(task.build_robot)
    res = coopik.track_path(
        robot,
        task.path_points(),
        task.relative_array(robot),
        task.initial_x(robot),
        task.solver.algorithm,
        rng=task.solver.seed,
        progress=False,
    )
    assert res.n_points == 200 and res.found.all() and res.errors.max() <= 1e-9, res.errors.max()
    if name == "floating_bases":  # z, roll and pitch held at zero by their bounds
        for var in ("r1_base:z", "r1_base:roll", "r1_base:pitch"):
            assert np.all(res.x[:, robot.joint_names.index(var)] == 0.0)


def _task(tmp_path, robot_section: str) -> Path:
    path = tmp_path / "team.yaml"
    path.write_text(robot_section + "task:\n  relative: [[0.0, -0.5, 0.0]]\n  path: {type: circular, points: 5}\n")
    return path


def test_a_task_with_both_model_and_team_is_a_task_error_saying_so(tmp_path):
    path = _task(tmp_path, "robot:\n  model: youbots\n  team:\n    - {model: youbot, prefix: a_}\n")
    with pytest.raises(TaskError, match="not both"):
        load_task(path)


def test_a_misspelt_team_member_key_is_a_task_error_naming_the_entry(tmp_path):
    path = _task(
        tmp_path, "robot:\n  team:\n    - {model: youbot, prefix: a_, basse: planar}\n  end_effectors: [a_tool]\n"
    )
    with pytest.raises(TaskError, match=r"robot\.team\[0\]\.basse"):
        load_task(path)


def test_a_team_member_file_that_is_not_there_is_a_task_error_at_its_entry(tmp_path):
    path = _task(
        tmp_path,
        "robot:\n  team:\n    - {model: youbot, prefix: a_}\n    - {model: nothere.urdf, prefix: b_}\n"
        "  end_effectors: [a_tool, b_tool]\n",
    )
    with pytest.raises(TaskError, match=r"robot\.team\[1\]\.model: robot description file not found"):
        load_task(path)


def test_coopik_info_on_a_team_task_lists_every_members_decision_variables(capsys):
    assert cli_main(["info", str(TASKS / "three_youbots.yaml")]) == 0
    out = capsys.readouterr().out
    assert "decision variables (D = 24)" in out and "mm3_arm_joint_5" in out


def test_team_prefixing_renames_the_joints_that_mimic_tags_name_so_each_members_fingers_follow_its_own_leader():
    from coopik.model.mimic import mimic_relations

    gripper = str(Path(__file__).resolve().parents[1] / "data" / "mimic_gripper.urdf")
    members = [TeamMember(gripper, "a_"), TeamMember(gripper, "b_", (0.0, 1.0, 0.0))]
    robot = coopik.CooperativeRobot.team(members, ["a_tip_left", "b_tip_left"])
    relations = mimic_relations(robot.source.xml)
    assert relations["a_finger_right"] == ("a_finger_left", -1.0, 0.01)
    assert relations["b_finger_right"] == ("b_finger_left", -1.0, 0.01)
    assert relations["b_finger_right_distal"][0] == "b_finger_right"
    # the followers are no decision variables, and each follows its own member's leader
    assert "a_finger_left" in robot.joint_names and "a_finger_right" not in robot.joint_names
    x = robot.middle.copy()
    x[robot.joint_names.index("a_finger_left")] = 0.02
    x[robot.joint_names.index("b_finger_left")] = 0.03
    q, full = robot.full_q(x), robot.full_model
    right = {p: q[full.joints[full.getJointId(f"{p}finger_right")].idx_q] for p in ("a_", "b_")}
    assert right == pytest.approx({"a_": -0.02 + 0.01, "b_": -0.03 + 0.01}, abs=1e-15)
