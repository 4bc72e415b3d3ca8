"""Tests of coopik.task.schema: the sections, and task.path as the union of the registered path types."""

from __future__ import annotations

import pytest
from task_support import BASE, task_error, write

from coopik import paths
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
