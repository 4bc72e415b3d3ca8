"""Tests of coopik.task: the example task files and the error for each bad field."""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np
import pytest

from coopik import paths
from coopik.exceptions import TaskError
from coopik.task import PATH_TYPES, Task, load_task

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = REPO / "examples" / "tasks"
PAPER = ["sinusoidal", "circular", "trapezoidal", "rose"]
HALF_PI = math.pi / 2
X0_PART1 = [0, 0, 0, 0, HALF_PI, -HALF_PI, HALF_PI, 0, 0, -0.5, 0, 0, HALF_PI, -HALF_PI, HALF_PI, 0]

BASE = """\
robot:
  model: youbots
task:
  relative: [[0.0, -0.5, 0.0]]
  initial: neutral
  path:
    type: circular
    points: 200
"""


@pytest.fixture(scope="module")
def robot():
    # Loading the youBot pair costs ~0.5 s: once for the module.
    return load_task(EXAMPLES / "circular.yaml").build_robot()


def write(tmp_path: Path, text: str, name: str = "task.yaml") -> Path:
    file = tmp_path / name
    file.write_text(textwrap.dedent(text))
    return file


def task_error(file: Path) -> str:
    with pytest.raises(TaskError) as info:
        load_task(file)
    return str(info.value)


# ---- the shipped examples ----------------------------------------------------------------


@pytest.mark.parametrize("name", PAPER)
def test_paper_example_task_loads_with_the_paper_setup(name, robot):
    task = load_task(EXAMPLES / f"{name}.yaml")
    assert task.source == EXAMPLES / f"{name}.yaml"
    assert task.robot.model == "youbots"
    assert task.solver.algorithm == "sde"
    assert task.solver.seed == 1
    assert isinstance(task.solver.settings, dict) and isinstance(task.solver.objective, dict)
    assert task.output_dir().resolve() == REPO / "results" / name
    np.testing.assert_array_equal(task.relative_array(robot), [[0.0, -0.5, 0.0]])


@pytest.mark.parametrize("name", PAPER)
def test_paper_example_task_path_is_the_200_point_paper_path(name):
    points = load_task(EXAMPLES / f"{name}.yaml").path_points()
    assert points.shape == (200, 3)
    np.testing.assert_array_equal(points, paths.get(name)(200))


@pytest.mark.parametrize("name", PAPER)
def test_paper_example_task_initial_is_the_part1_x0_inside_the_bounds(name, robot):
    x = load_task(EXAMPLES / f"{name}.yaml").initial_x(robot)
    assert x.shape == (16,)
    np.testing.assert_array_equal(x, X0_PART1)
    assert robot.in_bounds(x).all()


def test_waypoints_example_is_40_points_at_equal_arc_length_inside_the_paper_box(robot):
    task = load_task(EXAMPLES / "waypoints.yaml")
    assert task.task.path.mode == "arclength"
    p = task.path_points()
    assert p.shape == (40, 3)
    assert np.all((p[:, 0] >= 0.4) & (p[:, 0] <= 0.8) & (p[:, 1] >= -0.2) & (p[:, 1] <= 0.2))
    assert np.all(p[:, 2] == 0.35)
    np.testing.assert_array_equal(task.initial_x(robot), X0_PART1)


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
    file = write(tmp_path, BASE.replace("initial: neutral", f"initial: {X0_PART1!r}"))
    np.testing.assert_array_equal(load_task(file).initial_x(robot), X0_PART1)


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


def test_xacro_args_scalars_become_text(tmp_path):
    file = write(
        tmp_path, BASE.replace("model: youbots", "model: youbots\n  xacro_args: {gui: false, scale: 2, name: a}")
    )
    assert load_task(file).robot.xacro_args == {"gui": "false", "scale": "2", "name": "a"}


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


def test_missing_task_file_is_a_task_error_naming_it(tmp_path):
    with pytest.raises(TaskError, match=r"nope\.yaml: task file not found"):
        load_task(tmp_path / "nope.yaml")


def test_empty_task_file_is_a_task_error(tmp_path):
    assert "the task file is empty" in task_error(write(tmp_path, "# only a comment\n"))


def test_non_mapping_top_level_is_a_task_error(tmp_path):
    assert "top level must be a mapping" in task_error(write(tmp_path, "- robot\n- task\n"))


def test_yaml_syntax_error_gives_the_line(tmp_path):
    message = task_error(write(tmp_path, BASE.replace("initial: neutral", "initial: [0, 1")))
    assert "task.yaml, line 6" in message and "YAML syntax error" in message


def test_unknown_top_level_key_is_named_with_its_line_and_the_allowed_keys(tmp_path):
    message = task_error(write(tmp_path, BASE + "solvr: {seed: 1}\n"))
    assert "task.yaml, line 9: solvr: unknown key 'solvr'" in message
    assert "robot, task, solver, output" in message


def test_unknown_nested_key_is_named_by_its_dotted_path(tmp_path):
    message = task_error(write(tmp_path, BASE.replace("  initial: neutral\n", "  initial: neutral\n  relativ: []\n")))
    assert "line 6: task.relativ: unknown key 'relativ'" in message
    assert "relative, initial, path" in message


def test_unknown_key_in_a_path_lists_that_path_types_keys(tmp_path):
    message = task_error(write(tmp_path, BASE.replace("points: 200", "points: 200\n    radious: 0.1")))
    assert "line 9: task.path.radious: unknown key" in message
    assert "type, points, z, center, radius" in message


def test_unknown_key_in_solver_is_rejected(tmp_path):
    assert "solver.algoritm: unknown key" in task_error(write(tmp_path, BASE + "solver:\n  algoritm: de\n"))


def test_wrong_type_for_points_names_the_field_and_line(tmp_path):
    message = task_error(write(tmp_path, BASE.replace("points: 200", "points: many")))
    assert "line 8: task.path.points: Input should be a valid integer, got 'many'" in message


def test_points_below_2_is_rejected(tmp_path):
    assert "task.path.points: Input should be greater than or equal to 2" in task_error(
        write(tmp_path, BASE.replace("points: 200", "points: 1"))
    )


def test_quoted_number_is_not_accepted_as_a_number(tmp_path):
    assert "task.path.z: Input should be a valid number, got '0.3'" in task_error(
        write(tmp_path, BASE.replace("points: 200", "points: 200\n    z: '0.3'"))
    )


def test_unknown_path_type_lists_the_valid_ones(tmp_path):
    message = task_error(write(tmp_path, BASE.replace("type: circular", "type: spiral")))
    assert "line 7: task.path.type: unknown path type 'spiral'" in message
    assert ", ".join(PATH_TYPES) in message


def test_missing_path_type_is_named(tmp_path):
    message = task_error(write(tmp_path, BASE.replace("    type: circular\n", "")))
    assert "task.path.type: required key 'type' is missing" in message


def test_missing_path_is_named(tmp_path):
    message = task_error(write(tmp_path, BASE.replace("  path:\n    type: circular\n    points: 200\n", "")))
    assert "task.path: required key 'path' is missing" in message


def test_waypoint_with_two_coordinates_is_named_by_index(tmp_path):
    file = write(
        tmp_path,
        BASE.replace(
            "type: circular\n    points: 200",
            "type: waypoints\n    waypoints:\n      - [0.4, 0.0, 0.35]\n      - [0.5, 0.1]",
        ),
    )
    assert "line 10: task.path.waypoints[1]: expected at least 3 items, got 2" in task_error(file)


def test_several_problems_are_all_reported(tmp_path):
    message = task_error(write(tmp_path, BASE.replace("points: 200", "points: x\n    z: y")))
    assert "2 problems" in message and "task.path.points" in message and "task.path.z" in message


def test_duplicate_key_is_named_with_its_line(tmp_path):
    assert "line 9: key 'robot' appears twice" in task_error(write(tmp_path, BASE + "robot:\n  model: youbots\n"))


def test_task_error_keeps_field_and_line_as_data(tmp_path):
    with pytest.raises(TaskError) as info:
        load_task(write(tmp_path, BASE.replace("type: circular", "type: spiral")))
    field, line, _ = info.value.problems[0]
    assert (field, line) == ("task.path.type", 7)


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


def test_end_effectors_are_required_unless_model_is_youbots(tmp_path):
    message = task_error(write(tmp_path, BASE.replace("model: youbots", "model: ur5")))
    assert "robot.end_effectors: required when robot.model is not 'youbots'" in message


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


def test_malformed_bounds_pair_is_named_by_joint(tmp_path):
    message = task_error(
        write(tmp_path, BASE.replace("model: youbots", "model: youbots\n  bounds: {mm1_base_x: [1.0]}"))
    )
    assert "robot.bounds.mm1_base_x: expected at least 2 items, got 1" in message


def test_missing_csv_file_names_task_path_file(tmp_path):
    task = load_task(write(tmp_path, BASE.replace("type: circular\n    points: 200", "type: csv\n    file: nope.csv")))
    with pytest.raises(TaskError, match=r"line 8: task\.path\.file: .*nope\.csv: path file not found"):
        task.path_points()
