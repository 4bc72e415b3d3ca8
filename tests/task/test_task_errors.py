"""Tests of coopik.task.errors: every problem named by its dotted field and line, and kept as data."""

from __future__ import annotations

import time

import pytest
import yaml
from task_support import BASE, alias_bomb, task_error, write

from coopik import paths
from coopik.exceptions import TaskError, TaskProblem
from coopik.task import PATH_TYPES, load_task, loader
from coopik.task.errors import dotted, line_of, short
from coopik.task.errors import task_error as make_task_error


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


def test_task_error_keeps_field_and_line_as_data(tmp_path):
    with pytest.raises(TaskError) as info:
        load_task(write(tmp_path, BASE.replace("type: circular", "type: spiral")))
    field, line, _ = info.value.problems[0]
    assert (field, line) == ("task.path.type", 7)


def test_task_error_problems_are_task_problems(tmp_path):
    with pytest.raises(TaskError) as info:
        load_task(write(tmp_path, BASE.replace("points: 200", "points: x\n    z: y")))
    assert info.value.problems == (
        TaskProblem("task.path.points", 8, "Input should be a valid integer, got 'x'"),
        TaskProblem("task.path.z", 9, "Input should be a valid number, got 'y'"),
    )
    assert info.value.file == str(tmp_path / "task.yaml")


@pytest.mark.parametrize(
    "loc, text",
    [
        ((), "<top level>"),
        (("task", "path", "points"), "task.path.points"),
        (("task", "relative", 0, 2), "task.relative[0][2]"),
    ],
)
def test_dotted_writes_a_location_as_the_user_does(loc, text):
    assert dotted(loc) == text


def test_line_of_gives_the_deepest_key_or_item_present():
    root = yaml.compose(BASE)
    assert line_of(root, ("task", "path", "points")) == 8
    assert line_of(root, ("task", "relative", 0)) == 4
    assert line_of(root, ("task", "path", "radius")) == 6  # absent: the deepest present key, path
    assert line_of(None, ("task",)) is None


def test_one_problem_reads_file_line_field_message_and_several_are_listed():
    one = make_task_error("t.yaml", [(("solver", "seed"), 3, "bad")])
    assert str(one) == "t.yaml, line 3: solver.seed: bad"
    two = make_task_error("t.yaml", [(("solver", "seed"), 3, "bad"), (("output",), None, "worse")])
    assert str(two) == "t.yaml: 2 problems:\n  line 3: solver.seed: bad\n  output: worse"
    assert two.problems == (TaskProblem("solver.seed", 3, "bad"), TaskProblem("output", None, "worse"))


@pytest.mark.parametrize("name", paths.path_types())
def test_an_unknown_key_in_any_path_type_lists_that_types_keys(tmp_path, name):
    text = BASE.replace("type: circular\n    points: 200", f"type: {name}\n    radious: 0.1")
    message = task_error(write(tmp_path, text))
    assert "task.path.radious: unknown key 'radious'" in message
    assert "allowed keys here: " + ", ".join(paths.path_type(name).spec.model_fields) in message


def test_a_goal_problem_is_kept_as_data_with_its_field_and_line(tmp_path):
    file = write(tmp_path, BASE + "  collision: {clearance: -0.5}\n")
    with pytest.raises(TaskError) as info:
        load_task(file)
    assert info.value.file == str(file)
    assert info.value.problems == (
        TaskProblem("task.collision.clearance", 9, "'clearance' must be a finite number >= 0 [m], got -0.5"),
    )


def test_a_message_quoting_an_alias_bomb_is_written_at_once_and_stays_short(tmp_path, monkeypatch):
    # past the load-time cap, validation quotes values that stand for 9**8 numbers each
    monkeypatch.setattr(loader, "MAX_ALIAS_NODES", 10**12)
    start = time.perf_counter()
    message = task_error(write(tmp_path, alias_bomb()))
    assert time.perf_counter() - start < 2.0
    assert "task.relative[0]: expected at most 3 items, got 9" in message
    assert max(len(line) for line in message.splitlines()) < 200


@pytest.mark.parametrize("value", [[[[[[1] * 9] * 9] * 9] * 9] * 9, "x" * 10**6, {i: [i] * 100 for i in range(100)}])
def test_short_quotes_any_value_in_at_most_60_characters(value):
    assert len(short(value)) <= 60
