"""Tests of coopik.task.loader: reading task files (YAML syntax, repeated keys, empty files)."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from task_support import BASE, alias_bomb, task_error, write

from coopik.exceptions import TaskError, TaskProblem
from coopik.task import load_task, loader, read_yaml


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


def test_duplicate_key_is_named_with_its_line(tmp_path):
    assert "line 9: key 'robot' appears twice" in task_error(write(tmp_path, BASE + "robot:\n  model: youbots\n"))


def test_duplicate_key_keeps_its_field_and_line_as_data(tmp_path):
    with pytest.raises(TaskError) as info:
        load_task(write(tmp_path, BASE.replace("  initial: neutral\n", "  initial: neutral\n  initial: [0]\n")))
    assert info.value.problems == (TaskProblem("task.initial", 6, "key 'initial' appears twice in the same mapping"),)
    assert info.value.file == str(tmp_path / "task.yaml")


def test_a_file_level_error_names_the_file_and_has_no_field(tmp_path):
    with pytest.raises(TaskError) as info:
        read_yaml(tmp_path / "nope.yaml", "study")
    assert "nope.yaml: study file not found" in str(info.value)
    assert (info.value.file, info.value.problems) == (str(tmp_path / "nope.yaml"), ())


def test_yaml_1_2_floats_without_a_dot_are_numbers(tmp_path):
    data, root = read_yaml(write(tmp_path, "a: 1e-4\nb: -2E+3\nc: 1.0e-4\n"), "task")
    assert data == {"a": 1e-4, "b": -2e3, "c": 1e-4}
    assert root.start_mark.line == 0


@pytest.mark.parametrize(
    "example", sorted((Path(__file__).resolve().parents[2] / "examples" / "tasks").glob("*.yaml")), ids=lambda p: p.name
)
def test_every_shipped_example_task_loads(example) -> None:
    task = load_task(example)
    assert task.task.path is not None or task.task.object is not None


def test_aliases_that_expand_past_the_cap_are_refused_at_load_naming_the_cap_and_line(tmp_path):
    start = time.perf_counter()
    with pytest.raises(TaskError) as info:
        read_yaml(write(tmp_path, alias_bomb()), "task")
    assert time.perf_counter() - start < 2.0
    (problem,) = info.value.problems
    assert problem.field.startswith("laughs[") and problem.line is not None
    assert f"more than {loader.MAX_ALIAS_NODES} values" in problem.message
    assert "coopik.task.loader.MAX_ALIAS_NODES" in problem.message


def test_aliases_within_the_cap_load_as_the_values_they_stand_for(tmp_path):
    text = BASE.replace("[[0.0, -0.5, 0.0]]", "[&r [0.0, -0.5, 0.0]]").replace(
        "    type: circular\n", "    type: waypoints\n    waypoints: [[0.5, 0.0, 0.3], &w [0.6, 0.0, 0.3], *w, *w]\n"
    )
    task = load_task(write(tmp_path, text))
    assert task.task.relative == [[0.0, -0.5, 0.0]]
    assert task.task.path.waypoints[1:] == [[0.6, 0.0, 0.3]] * 3


def test_the_alias_cap_is_read_when_a_file_is_loaded_so_raising_it_lets_a_file_through(tmp_path, monkeypatch):
    file = write(tmp_path, alias_bomb(levels=4))  # 9**4 = 6561 numbers: about 15,700 values through aliases
    with pytest.raises(TaskError, match="MAX_ALIAS_NODES"):
        monkeypatch.setattr(loader, "MAX_ALIAS_NODES", 1000)
        read_yaml(file, "task")
    monkeypatch.setattr(loader, "MAX_ALIAS_NODES", 20_000)
    data, _ = read_yaml(file, "task")
    assert len(data["task"]["relative"]) == 9


@pytest.mark.parametrize("depth", [150, 3000])  # past the cap; past where PyYAML's recursion ends
def test_values_nested_past_the_depth_cap_are_a_task_error_not_a_recursion_error(tmp_path, depth):
    text = BASE.replace("[[0.0, -0.5, 0.0]]", "[" * depth + "]" * depth)
    with pytest.raises(TaskError, match=rf"values nested more than {loader.MAX_DEPTH} levels deep") as info:
        read_yaml(write(tmp_path, text), "task")
    assert "coopik.task.loader.MAX_DEPTH" in str(info.value)


def test_brackets_nested_a_hundred_thousand_deep_are_refused_at_once_naming_the_line(tmp_path):
    # PyYAML's scanner alone is quadratic in the nesting: 3000 levels took it 1.8 s, these hours
    text = BASE.replace("[[0.0, -0.5, 0.0]]", "[" * 100_000 + "]" * 100_000)
    start = time.perf_counter()
    with pytest.raises(TaskError, match=rf"line \d+: values nested more than {loader.MAX_DEPTH} levels deep"):
        read_yaml(write(tmp_path, text), "task")
    assert time.perf_counter() - start < 1.0


def test_a_task_nested_as_deep_as_the_cap_allows_is_read(tmp_path):
    data, _ = read_yaml(write(tmp_path, "a: " + "[" * 99 + "]" * 99 + "\n"), "task")
    value, depth = data["a"], 1
    while value:
        value, depth = value[0], depth + 1
    assert depth == 99
