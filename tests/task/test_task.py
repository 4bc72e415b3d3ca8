"""Tests of coopik.task.taskfile: the example task files, and what a Task resolves to and refuses.

The shared helpers (BASE, write, task_error) are in task_support.py.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from task_support import BASE, task_error, write

from coopik import paper, paths
from coopik.exceptions import TaskError
from coopik.model.shipped import SHIPPED
from coopik.task import Task, load_task

REPO = Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples" / "tasks"


@pytest.fixture(scope="module")
def robot():
    # Loading the youBot pair costs ~0.5 s: once for the module.
    return load_task(EXAMPLES / "circular.yaml").build_robot()


# ---- the shipped examples ----------------------------------------------------------------


@pytest.mark.parametrize("name", paths.names())
def test_paper_example_task_loads_with_the_paper_setup(name, robot):
    task = load_task(EXAMPLES / f"{name}.yaml")
    assert task.source == EXAMPLES / f"{name}.yaml"
    assert task.robot.model == "youbots"
    assert task.solver.algorithm == "sde"
    assert task.solver.seed == 1
    assert isinstance(task.solver.settings, dict) and isinstance(task.solver.objective, dict)
    assert task.output_dir().resolve() == REPO / "results" / name
    np.testing.assert_array_equal(task.relative_array(robot), paper.RELATIVE)


@pytest.mark.parametrize("name", paths.names())
def test_paper_example_task_path_is_the_200_point_paper_path(name):
    points = load_task(EXAMPLES / f"{name}.yaml").path_points()
    assert points.shape == (200, 3)
    np.testing.assert_array_equal(points, paths.get(name)(200))


@pytest.mark.parametrize("name", paths.names())
def test_paper_example_task_initial_is_the_part1_x0_inside_the_bounds(name, robot):
    x = load_task(EXAMPLES / f"{name}.yaml").initial_x(robot)
    assert x.shape == (16,)
    np.testing.assert_array_equal(x, paper.PART1_X0)
    assert robot.in_bounds(x).all()


def test_waypoints_example_is_40_points_at_equal_arc_length_inside_the_paper_box(robot):
    task = load_task(EXAMPLES / "waypoints.yaml")
    assert task.task.path.mode == "arclength"
    p = task.path_points()
    assert p.shape == (40, 3)
    assert np.all((p[:, 0] >= 0.4) & (p[:, 0] <= 0.8) & (p[:, 1] >= -0.2) & (p[:, 1] <= 0.2))
    assert np.all(p[:, 2] == 0.35)
    np.testing.assert_array_equal(task.initial_x(robot), paper.PART1_X0)


# ---- defaults and resolution -------------------------------------------------------------


def test_minimal_task_takes_the_defaults(tmp_path, robot):
    task = load_task(write(tmp_path, BASE, "mini.yaml"))
    assert (task.solver.algorithm, task.solver.seed, task.solver.settings, task.solver.objective) == (
        "hybrid",
        0,
        {},
        {},
    )
    assert task.output_dir() == tmp_path / "results" / "mini"
    assert task.robot.end_effectors is None  # the youbots default [mm1_tool, mm2_tool] applies
    np.testing.assert_array_equal(task.initial_x(robot), robot.neutral)


def test_initial_mapping_sets_named_joints_and_leaves_the_others_neutral(tmp_path, robot):
    file = write(tmp_path, BASE.replace("initial: neutral", "initial: {mm1_arm_joint_2: 0.5, mm2_base_y: -0.5}"))
    x = load_task(file).initial_x(robot)
    expected = robot.neutral
    expected[robot.joint_names.index("mm1_arm_joint_2")] = 0.5
    expected[robot.joint_names.index("mm2_base_y")] = -0.5
    np.testing.assert_array_equal(x, expected)


def test_initial_vector_is_used_as_given(tmp_path, robot):
    file = write(tmp_path, BASE.replace("initial: neutral", f"initial: {paper.PART1_X0.tolist()!r}"))
    np.testing.assert_array_equal(load_task(file).initial_x(robot), paper.PART1_X0)


def test_paper_path_options_z_center_radius_are_passed_through(tmp_path):
    file = write(
        tmp_path, BASE.replace("points: 200", "points: 20\n    z: 0.3\n    center: [0.5, 0.1]\n    radius: 0.1")
    )
    np.testing.assert_array_equal(
        load_task(file).path_points(), paths.circular(20, center=(0.5, 0.1), radius=0.1, z=0.3)
    )


def test_csv_path_is_read_relative_to_the_task_file(tmp_path):
    (tmp_path / "data").mkdir()
    paths.to_csv(tmp_path / "data" / "p.csv", paths.rose(30))
    file = write(
        tmp_path,
        BASE.replace(
            "type: circular\n    points: 200", "type: csv\n    file: data/p.csv\n    points: 12\n    mode: arclength"
        ),
    )
    np.testing.assert_array_equal(
        load_task(file).path_points(), paths.from_csv(tmp_path / "data" / "p.csv", 12, "arclength")
    )


def test_from_dict_validates_a_mapping_like_a_file(tmp_path):
    data = {"robot": {"model": "youbots"}, "task": {"path": {"type": "rose", "points": 5}}}
    task = Task.from_dict(data, source=tmp_path / "t.yaml")
    assert task.path_points().shape == (5, 3)
    assert task.output_dir() == tmp_path / "results" / "t"
    with pytest.raises(TaskError, match=r"task\.path\.points"):
        Task.from_dict({"robot": {"model": "youbots"}, "task": {"path": {"type": "rose", "points": 1}}})


def test_with_overrides_returns_a_modified_copy(tmp_path):
    task = load_task(write(tmp_path, BASE))
    new = task.with_overrides(algorithm="de", seed=7, points=25, out=tmp_path / "elsewhere")
    assert (new.solver.algorithm, new.solver.seed, new.task.path.points) == ("de", 7, 25)
    assert new.path_points().shape == (25, 3)
    assert new.output_dir() == tmp_path / "elsewhere"
    assert new.source == task.source
    assert (task.solver.algorithm, task.solver.seed, task.task.path.points) == ("hybrid", 0, 200)
    assert task.with_overrides() == task


def test_with_overrides_relative_out_is_relative_to_the_current_folder(tmp_path, monkeypatch):
    task = load_task(write(tmp_path, BASE))
    monkeypatch.chdir(tmp_path.parent)
    assert task.with_overrides(out="runs/x").output_dir() == tmp_path.parent / "runs" / "x"


def test_with_overrides_bad_points_names_the_field(tmp_path):
    task = load_task(write(tmp_path, BASE))
    with pytest.raises(TaskError, match=r"task\.path\.points: .*greater than or equal to 2.*command-line override"):
        task.with_overrides(points=1)


# ---- one TaskError per bad field ---------------------------------------------------------


def test_bad_joint_name_in_initial_lists_the_joint_names(tmp_path, robot):
    task = load_task(write(tmp_path, BASE.replace("initial: neutral", "initial:\n    mm1_arm_joint_9: 0.1")))
    with pytest.raises(TaskError) as info:
        task.initial_x(robot)
    message = str(info.value)
    assert "line 6: task.initial.mm1_arm_joint_9: unknown joint 'mm1_arm_joint_9'" in message
    assert "robot.joint_names are: " + ", ".join(robot.joint_names) in message


def test_initial_vector_of_wrong_length_gives_the_expected_length(tmp_path, robot):
    task = load_task(write(tmp_path, BASE.replace("initial: neutral", "initial: [0.0, 0.0]")))
    with pytest.raises(TaskError, match=r"task\.initial: expected 16 numbers.*got 2"):
        task.initial_x(robot)


def test_initial_value_outside_the_bounds_names_the_joint_and_bounds(tmp_path, robot):
    task = load_task(write(tmp_path, BASE.replace("initial: neutral", "initial: {mm1_arm_joint_2: 3.0}")))
    with pytest.raises(
        TaskError,
        match=r"task\.initial\.mm1_arm_joint_2: 3\.0 for joint mm1_arm_joint_2 is outside its bounds \[0\.0, 2\.70526",
    ):
        task.initial_x(robot)


def test_initial_non_number_item_is_named_by_index(tmp_path):
    message = task_error(write(tmp_path, BASE.replace("initial: neutral", "initial: [0.0, zero]")))
    assert "task.initial[1]: expected a finite number" in message


def test_initial_unknown_word_lists_the_accepted_forms(tmp_path):
    assert "task.initial: expected 'neutral', a list of numbers" in task_error(
        write(tmp_path, BASE.replace("initial: neutral", "initial: home"))
    )


def test_wrong_relative_count_names_task_relative(tmp_path, robot):
    task = load_task(write(tmp_path, BASE.replace("relative: [[0.0, -0.5, 0.0]]", "relative: []")))
    with pytest.raises(TaskError, match=r"line 4: task\.relative: expected 1 vector\(s\).*got 0"):
        task.relative_array(robot)
    with pytest.raises(TaskError, match=r"task\.relative"):
        task.initial_x(robot)
    with pytest.raises(TaskError, match=r"task\.relative"):
        task.check(robot)


def test_missing_model_file_names_robot_model(tmp_path):
    file = write(tmp_path, BASE.replace("model: youbots", "model: robots/missing.urdf.xacro\n  end_effectors: [a, b]"))
    message = task_error(file)
    assert "line 2: robot.model: robot description file not found" in message
    assert str(tmp_path / "robots" / "missing.urdf.xacro") in message


def test_unknown_model_name_names_robot_model_at_build_time(tmp_path):
    task = load_task(write(tmp_path, BASE.replace("model: youbots", "model: no_such_robot\n  end_effectors: [a]")))
    with pytest.raises(
        TaskError, match=r"line 2: robot\.model: 'no_such_robot' is neither a file nor an example-robot-data robot"
    ):
        task.build_robot()


def test_end_effectors_are_required_unless_the_model_is_a_shipped_one(tmp_path):
    message = task_error(write(tmp_path, BASE.replace("model: youbots", "model: ur5")))
    assert "robot.end_effectors: required when robot.model is not a model shipped with coopik" in message
    assert ", ".join(SHIPPED) in message


@pytest.mark.parametrize("name", list(SHIPPED))
def test_a_shipped_model_without_end_effectors_takes_its_default_frames(tmp_path, name):
    task = load_task(write(tmp_path, BASE.replace("model: youbots", f"model: {name}")))
    assert task.robot.end_effectors is None
    robot = task.build_robot()
    assert robot.end_effectors == list(SHIPPED[name].end_effectors)
    assert robot.spec["model"] == name  # the name, for the robot loader to resolve


def test_a_shipped_model_name_wins_over_a_file_of_that_name_beside_the_task(tmp_path):
    (tmp_path / "youbots").write_text("not a robot")
    assert load_task(write(tmp_path, BASE)).build_robot().dof == 16


def test_unknown_end_effector_frame_names_robot_end_effectors(tmp_path):
    task = load_task(
        write(tmp_path, BASE.replace("model: youbots", "model: youbots\n  end_effectors: [mm1_tool, mm3_tool]"))
    )
    with pytest.raises(TaskError, match=r"line 3: robot\.end_effectors: .*no frame named 'mm3_tool'"):
        task.build_robot()


def test_bounds_for_an_unknown_joint_name_robot_bounds(tmp_path):
    task = load_task(
        write(tmp_path, BASE.replace("model: youbots", "model: youbots\n  bounds: {mm3_base_x: [-1.0, 1.0]}"))
    )
    with pytest.raises(TaskError, match=r"line 3: robot\.bounds: .*'mm3_base_x'.*not a decision variable"):
        task.build_robot()


def test_missing_csv_file_names_task_path_file(tmp_path):
    task = load_task(write(tmp_path, BASE.replace("type: circular\n    points: 200", "type: csv\n    file: nope.csv")))
    with pytest.raises(TaskError, match=r"line 8: task\.path\.file: .*nope\.csv: path file not found"):
        task.path_points()


def test_waypoints_that_cannot_be_resampled_name_task_path_waypoints(tmp_path):
    path = "type: waypoints\n    waypoints: [[0.5, 0.0, 0.3], [0.5, 0.0, 0.3]]\n    points: 5\n    mode: arclength"
    task = load_task(write(tmp_path, BASE.replace("type: circular\n    points: 200", path)))
    with pytest.raises(TaskError, match=r"line 8: task\.path\.waypoints: the waypoints all coincide") as info:
        task.path_points()
    assert info.value.problems[0].field == "task.path.waypoints"


def test_a_population_algorithm_on_joints_without_bounds_names_the_file_the_joints_and_the_fix(tmp_path):
    example = Path(__file__).resolve().parents[2] / "examples" / "tasks" / "planar_bases.yaml"
    text = example.read_text().replace("../models/", f"{example.parent.parent}/models/") + "solver: {algorithm: sde}\n"
    task = load_task(write(tmp_path, text))
    robot = task.build_robot()
    with pytest.raises(TaskError) as caught:
        task.initial_x(robot)
    (problem,) = caught.value.problems
    assert caught.value.file == str(tmp_path / "task.yaml") and problem.field == "robot.bounds"
    assert problem.line == text.splitlines().index("robot:") + 1
    assert "solver.algorithm 'sde' draws its population within the bounds" in problem.message
    assert "r1_base:x, r1_base:y, r1_base:theta, r2_base:x" in problem.message
    assert "give each one under robot.bounds" in problem.message and "hybrid or lm" in problem.message
    # the default solver needs no bounds: the same file with hybrid is fine
    task.with_overrides(algorithm="hybrid").initial_x(robot)
