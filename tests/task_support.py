"""Helpers of the task-file tests: a base task file, writing a variant, the error it raises."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

from coopik.exceptions import TaskError
from coopik.task import load_task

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


def write(tmp_path: Path, text: str, name: str = "task.yaml") -> Path:
    file = tmp_path / name
    file.write_text(textwrap.dedent(text))
    return file


def coarse(task: Path, tmp_path: Path) -> Path:
    """A copy of ``task`` in ``tmp_path`` that judges no continuity (``task.max_step: false``).

    For tests that track a few points of a whole path: points that far apart are steps larger
    than the default allowed step, and the test is about something else.
    """
    text = task.read_text()
    assert "\ntask:\n" in text, f"{task} has no task section"
    copy = tmp_path / f"coarse_{task.name}"
    copy.write_text(text.replace("\ntask:\n", "\ntask:\n  max_step: false\n", 1))
    return copy


def task_error(file: Path) -> str:
    with pytest.raises(TaskError) as info:
        load_task(file)
    return str(info.value)


def alias_bomb(levels: int = 9) -> str:
    """A 10-line task file ("billion laughs") whose ``task.relative`` expands to 9**levels numbers through aliases."""
    names = "abcdefghijklmnopqrstuvwxyz"[:levels]
    anchors = [f"  - &{names[0]} [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    anchors += [f"  - &{n} [{', '.join([f'*{p}'] * 9)}]" for p, n in zip(names, names[1:])]
    return "robot:\n  model: youbots\nlaughs:\n" + "\n".join(anchors) + f"\ntask:\n  relative: *{names[-1]}\n"
