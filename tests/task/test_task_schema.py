"""Tests of coopik.task.schema: the sections, and task.path as the union of the registered path types."""

from __future__ import annotations

import pytest
from task_support import BASE, task_error, write

from coopik import paths
from coopik.exceptions import TaskError
from coopik.task import PATH_TYPES, Task, load_task


def test_xacro_args_scalars_become_text(tmp_path):
    file = write(
        tmp_path, BASE.replace("model: youbots", "model: youbots\n  xacro_args: {gui: false, scale: 2, name: a}")
    )
    assert load_task(file).robot.xacro_args == {"gui": "false", "scale": "2", "name": "a"}


def test_malformed_bounds_pair_is_named_by_joint(tmp_path):
    message = task_error(
        write(tmp_path, BASE.replace("model: youbots", "model: youbots\n  bounds: {mm1_base_x: [1.0]}"))
    )
    assert "robot.bounds.mm1_base_x: expected at least 2 items, got 1" in message


def test_the_path_types_of_a_task_are_the_registered_ones():
    assert PATH_TYPES == paths.path_types()


@pytest.mark.parametrize("name", paths.names())
def test_every_paper_path_type_is_a_task_path_with_its_defaults(tmp_path, name):
    task = Task.from_dict({"robot": {"model": "youbots"}, "task": {"path": {"type": name}}}, source=tmp_path / "t.yaml")
    assert isinstance(task.task.path, paths.path_type(name).spec)
    assert task.task.path.points == 200


def test_sections_refuse_unknown_keys_and_non_finite_numbers(tmp_path):
    message = task_error(
        write(tmp_path, BASE.replace("points: 200", "points: 200\n    z: .inf") + "output: {dri: x}\n")
    )
    assert "task.path.z" in message and "finite" in message
    assert "output.dri: unknown key 'dri'; allowed keys here: dir" in message


def test_the_task_section_lists_orientation_and_collision_among_its_keys(tmp_path):
    message = task_error(write(tmp_path, BASE + "  orientaton: [null, null]\n"))
    assert "task.orientaton: unknown key 'orientaton'" in message
    assert "relative, initial, path, object, orientation, collision" in message


OBJECT = BASE.replace("  relative: [[0.0, -0.5, 0.0]]\n", "").replace(
    "  path:\n    type: circular\n    points: 200\n",
    "  object:\n    path: {type: circular, points: 20}\n    yaw: YAW\n    grasps: [[0.0, 0.25, 0.0], [0.0, -0.25, 0.0]]\n",
)


@pytest.mark.parametrize(
    "yaw, got",
    [
        ("tangnet", "got 'tangnet'"),
        ("true", "got True"),
        ("'0.3'", "got '0.3'"),
        (".nan", "got nan"),
        ("{a: 1}", "got {'a': 1}"),
    ],
)
def test_a_wrong_object_yaw_is_one_problem_saying_what_was_expected(tmp_path, yaw, got):
    with pytest.raises(TaskError) as caught:
        load_task(write(tmp_path, OBJECT.replace("YAW", yaw)))
    (problem,) = caught.value.problems  # not one per branch of the schema's union
    assert problem.field == "task.object.yaw" and problem.line == 7
    assert problem.message.startswith("expected 'tangent' (the object's x axis along the path), one heading [rad]")
    assert got in problem.message


def test_a_wrong_item_of_a_yaw_list_is_named_by_its_index(tmp_path):
    with pytest.raises(TaskError) as caught:
        load_task(write(tmp_path, OBJECT.replace("YAW", "[0.1, x, 0.3]")))
    (problem,) = caught.value.problems
    assert "item 1 is 'x', not a finite number" in problem.message


@pytest.mark.parametrize("yaw, value", [("tangent", "tangent"), ("0.5", 0.5), ("1", 1), ("[0.1, 2]", [0.1, 2])])
def test_a_right_object_yaw_is_taken_as_written(tmp_path, yaw, value):
    assert load_task(write(tmp_path, OBJECT.replace("YAW", yaw))).task.object.yaw == value


@pytest.mark.parametrize("folder", ["''", "'   '"])
def test_an_empty_output_dir_is_refused_rather_than_writing_among_the_task_files(tmp_path, folder):
    with pytest.raises(TaskError) as caught:
        load_task(write(tmp_path, BASE + f"output: {{dir: {folder}}}\n"))
    (problem,) = caught.value.problems
    assert (problem.field, problem.line) == ("output.dir", 9)
    assert "an empty folder would put the results among the task file's own files" in problem.message
    assert "leave output.dir out" in problem.message


def test_an_output_dir_of_dot_is_still_the_task_files_folder_on_purpose(tmp_path):
    assert load_task(write(tmp_path, BASE + "output: {dir: .}\n")).output_dir() == tmp_path
