"""Tests of task.timing and the team's base limits in task files: loaded, refused with field and line, resolved."""

from __future__ import annotations

import pytest
from task_support import BASE, task_error, write

from coopik.exceptions import TaskError
from coopik.task import load_task

TIMING = (
    "  timing: {object_speed: 0.1, acceleration: {default: 1.5, mm1_base_x: 0.5}, velocity: {mm2_arm_joint_1: 1.0}}\n"
)
TEAM = """\
robot:
  team:
    - {model: youbot, prefix: a_, base: planar, base_velocity: [0.3, 0.6]}
  end_effectors: [a_tool]
task:
  path: {type: circular, points: 4}
"""


def test_a_task_without_timing_is_untimed(tmp_path, youbot_pair):
    task = load_task(write(tmp_path, BASE))
    assert task.task.timing is None and task.timing_options(youbot_pair) is None


def test_task_timing_resolves_to_retimes_options(tmp_path, youbot_pair):
    task = load_task(write(tmp_path, BASE + TIMING))
    assert task.timing_options(youbot_pair) == {
        "object_speed": 0.1,
        "acceleration": {"default": 1.5, "mm1_base_x": 0.5},
        "velocity": {"mm2_arm_joint_1": 1.0},
        "rate": 100.0,
    }


@pytest.mark.parametrize(
    "timing, field, line",
    [
        ("  timing: {object_speed: -0.1}\n", "task.timing.object_speed", 9),
        ("  timing: {rate: '100'}\n", "task.timing.rate", 9),
        ("  timing:\n    acceleration: {default: 0}\n", "task.timing.acceleration.default", 10),
        ("  timing: {speed: 0.1}\n", "task.timing.speed", 9),
    ],
)
def test_bad_timing_values_are_refused_with_their_field_and_line(tmp_path, timing, field, line):
    message = task_error(write(tmp_path, BASE + timing))
    assert f"line {line}: {field}" in message


def test_an_unknown_joint_in_task_timing_names_its_entry_and_line(tmp_path, youbot_pair):
    task = load_task(write(tmp_path, BASE + "  timing:\n    velocity:\n      mm1_wheel: 1.0\n"))
    with pytest.raises(TaskError) as err:
        task.timing_options(youbot_pair)
    assert "line 11: task.timing.velocity.mm1_wheel: unknown joint 'mm1_wheel'" in str(err.value)


def test_a_team_members_base_limits_reach_its_robot(tmp_path):
    robot = load_task(write(tmp_path, TEAM)).build_robot()
    member = robot.spec["team"][0]
    assert member["base_velocity"] == [0.3, 0.6] and "base_acceleration" not in member  # the default is not recorded


def test_a_team_members_base_limits_must_be_two_positive_numbers(tmp_path):
    message = task_error(write(tmp_path, TEAM.replace("[0.3, 0.6]", "[0.3, -1.0]")))
    assert "line 3: robot.team[0].base_velocity[1]" in message
