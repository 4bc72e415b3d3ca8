"""Tests of coopik.task.goals: task.orientation and task.collision in task files, checked and run.

The quick runs (3 points) check what the task runner passes and what the result holds, not
whether the solver met the goals (the 200-point acceptance is the solver's).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
from task_support import BASE, task_error, write

from coopik import TrackingResult, paper
from coopik.cli import commands as cli
from coopik.cli import track as cli_track
from coopik.exceptions import TaskError
from coopik.goals import DEFAULT_CLEARANCE, CollisionSettings, Orientation
from coopik.task import load_task

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "tasks"
FACING = "  orientation:\n    - {axis: z, direction: [0.0, -1.0, 0.0], frame: world}\n    - {axis: z, direction: [0.0, 1.0, 0.0]}\n"
OBJECT = """\
robot:
  model: youbots
task:
  object:
    path: {type: circular, points: 5}
    yaw: 0.5
    grasps: [[0.0, 0.25, 0.0], [0.0, -0.25, 0.0]]
"""


def _with(goals: str, base: str = BASE) -> str:
    """``base`` with ``goals`` (indented lines of the task section) added to its task section."""
    return base + goals


def _problems(tmp_path, goals: str, base: str = BASE):
    with pytest.raises(TaskError) as info:
        load_task(write(tmp_path, _with(goals, base)))
    return info.value


# ---- accepted ------------------------------------------------------------------------------


def test_a_task_without_goals_asks_for_none(tmp_path):
    task = load_task(write(tmp_path, BASE))
    assert task.task.orientation is None and task.task.collision is None
    assert task.goal_options(task.build_robot()) == {
        "orientation": None,
        "collision": None,
        "max_step": None,
        "planner": "multistart",
    }


def test_orientation_targets_are_orientations_master_first_and_null_is_free(tmp_path):
    task = load_task(
        write(tmp_path, _with("  orientation:\n    - null\n    - {axis: -x, direction: [0, 0, 2], weight: 0.5}\n"))
    )
    free, target = task.orientation_targets()
    assert free is None
    assert target == Orientation(axis="-x", direction=(0, 0, 2), weight=0.5)
    assert task.collision_settings() is None


def test_a_full_rotation_and_an_axis_of_three_numbers_are_accepted(tmp_path):
    rotation = "[[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]"
    goals = (
        f"  orientation:\n    - {{rotation: {rotation}}}\n    - {{axis: [0.0, 1.0, 1.0], direction: [1.0, 0.0, 0.0]}}\n"
    )
    first, second = load_task(write(tmp_path, _with(goals))).orientation_targets()
    np.testing.assert_array_equal(np.array(first.rotation), [[1, 0, 0], [0, 0, -1], [0, 1, 0]])
    np.testing.assert_allclose(second.tool_axis(), [0.0, 2**-0.5, 2**-0.5])


def test_only_nulls_ask_for_no_orientation(tmp_path):
    assert load_task(write(tmp_path, _with("  orientation: [null, null]\n"))).orientation_targets() is None


@pytest.mark.parametrize(
    "text, expected",
    [
        ("true", CollisionSettings()),
        ("false", False),
        ("null", None),
        ("{clearance: 0.05}", CollisionSettings(clearance=0.05)),
        (
            "{disabled: [[mm1_base_link, mm2_base_link]]}",
            CollisionSettings(disabled=(("mm1_base_link", "mm2_base_link"),)),
        ),
    ],
)
def test_collision_true_is_the_defaults_false_is_off_and_a_mapping_its_values(tmp_path, text, expected):
    assert load_task(write(tmp_path, _with(f"  collision: {text}\n"))).collision_settings() == expected


def test_the_srdf_is_relative_to_the_task_file(tmp_path):
    (tmp_path / "robots").mkdir()
    (tmp_path / "robots" / "pair.srdf").write_text("<robot name='pair'/>")
    settings = load_task(write(tmp_path, _with("  collision: {srdf: robots/pair.srdf}\n"))).collision_settings()
    assert settings.srdf == str((tmp_path / "robots" / "pair.srdf").resolve())
    assert settings.clearance == DEFAULT_CLEARANCE


def test_frame_object_is_accepted_with_a_held_object(tmp_path):
    goals = "  orientation:\n    - {axis: z, direction: [0.0, -1.0, 0.0], frame: object}\n    - null\n"
    task = load_task(write(tmp_path, _with(goals, OBJECT)))
    assert task.orientation_targets()[0].frame == "object"
    assert task.object_poses().rotations.shape == (5, 3, 3)


def test_overrides_keep_the_goals(tmp_path):
    task = load_task(write(tmp_path, _with(FACING + "  collision: true\n"))).with_overrides(points=3, seed=4)
    assert task.orientation_targets()[1] == Orientation(axis="z", direction=(0.0, 1.0, 0.0))
    assert task.collision_settings() == CollisionSettings()


# ---- refused at load, each problem at its field ------------------------------------------------------

WRONG = [
    ("  orientation: {axis: z}\n", "task.orientation", "expected a list of one target"),
    ("  orientation:\n    - {axis: z, direction: [0.0, 1.0, 0.0]}\n", "task.orientation", "expected 2 entries"),
    ("  orientation: [null, z]\n", "task.orientation[1]", "expected a mapping"),
    ("  orientation: [null, {axis: z, direction: [0, 1, 0], frmae: world}]\n", "task.orientation[1].frmae", "unknown"),
    ("  orientation: [null, {axis: w, direction: [0.0, 1.0, 0.0]}]\n", "task.orientation[1].axis", "'axis' must be"),
    ("  orientation: [null, {axis: z, direction: [0.0, 1.0]}]\n", "task.orientation[1].direction", "3 finite"),
    ("  orientation: [null, {axis: z, direction: [0, 0, 0]}]\n", "task.orientation[1].direction", "zero vector"),
    ("  orientation: [null, {axis: z, direction: [0, '1.0', 0]}]\n", "task.orientation[1].direction[1]", "a number"),
    ("  orientation: [null, {axis: z, direction: [0, true, 0]}]\n", "task.orientation[1].direction[1]", "a number"),
    ("  orientation: [null, {axis: z}]\n", "task.orientation[1].direction", "exactly one of"),
    (
        "  orientation: [null, {rotation: [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}]\n",
        "task.orientation[1].rotation",
        "not a rotation matrix",
    ),
    ("  orientation: [null, {rotation: [[1, 0, 0], [0, 1, 0]]}]\n", "task.orientation[1].rotation", "3x3"),
    ("  orientation: [null, {axis: z, direction: [0, 1, 0], weight: -1}]\n", "task.orientation[1].weight", "> 0"),
    ("  orientation: [null, {axis: z, direction: [0, 1, 0], frame: base}]\n", "task.orientation[1].frame", "world"),
    (
        "  orientation: [null, {axis: z, direction: [0, 1, 0], frame: object}]\n",
        "task.orientation[1].frame",
        "task.object",
    ),
    ("  collision: {clearance: -0.01}\n", "task.collision.clearance", "finite number >= 0"),
    ("  collision: {clearance: '0.02'}\n", "task.collision.clearance", "finite number >= 0"),
    ("  collision: {clerance: 0.02}\n", "task.collision.clerance", "unknown collision key"),
    ("  collision: 0.02\n", "task.collision", "expected true"),
    ("  collision: {disabled: [[mm1_base_link]]}\n", "task.collision.disabled[0]", "pair of link names"),
    # a malformed entry after good ones is named at its own index, with its own line
    (
        "  collision:\n    disabled:\n      - [mm1_base_link, mm2_base_link]\n      - [mm1_base_link, 3]\n",
        "task.collision.disabled[1]",
        "got ['mm1_base_link', 3]",
    ),
    (
        "  collision: {disabled: [[mm1_base_link, mm2_base_link], [a, b], [mm1_base_link, mm2_base_link, c]]}\n",
        "task.collision.disabled[2]",
        "pair of link names",
    ),
    ("  collision: {disabled: mm1_base_link}\n", "task.collision.disabled", "list of"),
    ("  collision: {srdf: missing.srdf}\n", "task.collision.srdf", "SRDF file not found"),
]


@pytest.mark.parametrize("goals, field, fragment", WRONG, ids=[w[1] + ":" + w[2] for w in WRONG])
def test_a_wrong_goal_is_refused_at_load_naming_its_field_and_line(tmp_path, goals, field, fragment):
    error = _problems(tmp_path, goals)
    (problem,) = error.problems
    assert problem.field == field and fragment in problem.message
    assert problem.line is not None and problem.line >= 9  # the goals come after BASE's 8 lines
    assert str(error).startswith(f"{tmp_path / 'task.yaml'}, line {problem.line}: {field}: ")


def test_every_wrong_goal_is_listed_with_its_own_line(tmp_path):
    goals = "  orientation:\n    - {axis: q, direction: [0.0, 1.0, 0.0]}\n    - {axis: z, direction: [0.0, 1.0]}\n"
    error = _problems(tmp_path, goals + "  collision: {clearance: -1.0}\n")
    assert [(p.field, p.line) for p in error.problems] == [
        ("task.orientation[0].axis", 10),
        ("task.orientation[1].direction", 11),
        ("task.collision.clearance", 12),
    ]


def test_the_count_follows_the_given_end_effectors(tmp_path):
    base = BASE.replace("model: youbots", "model: youbots\n  end_effectors: [mm1_tool]").replace(
        "relative: [[0.0, -0.5, 0.0]]", "relative: []"
    )
    assert "task.orientation: expected 1 entries" in task_error(write(tmp_path, _with(FACING, base)))


def test_a_disabled_pair_naming_an_unknown_link_is_named_once_the_robot_is_known(tmp_path):
    task = load_task(write(tmp_path, _with("  collision: {disabled: [[mm1_base_link, mm3_base_link]]}\n")))
    with pytest.raises(TaskError, match=r"line 9: task\.collision\.disabled\[0\]: .*mm3_base_link") as info:
        task.check(task.build_robot())
    assert info.value.problems[0].field == "task.collision.disabled[0]"


# ---- the examples ------------------------------------------------------------------------------


def test_circle_facing_points_each_approach_axis_horizontally_at_the_other_gripper():
    task = load_task(EXAMPLES / "circle_facing.yaml")
    master, follower = task.orientation_targets()
    facing = paper.RELATIVE[0] / np.linalg.norm(paper.RELATIVE[0])  # from gripper 1 towards gripper 2
    assert master == Orientation(axis="z", direction=tuple(facing))
    assert follower == Orientation(axis="z", direction=tuple(-facing))
    assert task.collision_settings() is None
    assert (task.solver.algorithm, task.path_points().shape) == ("hybrid", (200, 3))
    np.testing.assert_array_equal(task.relative_array(), paper.RELATIVE)


def test_circle_collision_shortens_the_paper_relative_vector_to_a_quarter_metre():
    task = load_task(EXAMPLES / "circle_collision.yaml")
    assert task.collision_settings() == CollisionSettings(clearance=0.02)
    assert task.orientation_targets() is None
    relative = task.relative_array()
    assert np.linalg.norm(relative) == pytest.approx(0.25)
    np.testing.assert_allclose(relative / 0.25, paper.RELATIVE / np.linalg.norm(paper.RELATIVE))
    assert (task.solver.algorithm, task.path_points().shape) == ("hybrid", (200, 3))


def _args(task, out, *flags):
    argv = ["track", str(task), "--points", "3", "--out", str(out), "--no-progress", "--no-html", "--no-plots", *flags]
    return cli.build_parser().parse_args(argv)


def _track(task, out, *flags):
    args = _args(task, out, *flags)
    job = cli_track.check(args)
    return job, cli_track.run(args, job, cli_track.Live())


def _header(folder: Path) -> list[str]:
    with (folder / "metrics.csv").open() as f:
        return next(csv.reader(f))


def test_circle_facing_runs_with_its_targets_and_reports_the_orientation_errors(tmp_path, capsys):
    job, result = _track(EXAMPLES / "circle_facing.yaml", tmp_path / "run")
    assert [t.direction for t in job.goals["orientation"]] == [(0.0, -1.0, 0.0), (0.0, 1.0, 0.0)]
    assert result.completed == 3 and result.orientation_errors.shape == (3, 2)
    assert result.clearance.shape == (3,)  # on by default: the youBots have collision geometry
    assert np.isfinite(result.orientation_errors).all()
    assert result.goals["orientation"][1]["direction"] == [0.0, 1.0, 0.0]
    assert {"orientation_error_mm1_tool", "orientation_error_mm2_tool"} <= set(_header(tmp_path / "run"))
    assert "RMS error [rad]" in cli_track.summary_table(result)
    # a cut run resumes with its goals
    saved = TrackingResult.load(tmp_path / "run")
    saved.keep_first(1)
    saved.save(tmp_path / "run")
    _, resumed = _track(EXAMPLES / "circle_facing.yaml", tmp_path / "run", "--resume")
    assert resumed.completed == 3 and np.isfinite(resumed.orientation_errors).all()
    np.testing.assert_array_equal(resumed.x[:1], result.x[:1])


def test_circle_collision_runs_with_its_clearance_and_reports_it(tmp_path):
    job, result = _track(EXAMPLES / "circle_collision.yaml", tmp_path / "run")
    assert job.goals == {
        "orientation": None,
        "collision": CollisionSettings(clearance=0.02),
        "max_step": None,
        "planner": "multistart",
    }
    assert result.completed == 3 and result.clearance.shape == (3,) and result.orientation_errors is None
    assert np.isfinite(result.clearance).all()
    assert result.asked_clearance == 0.02
    assert "clearance" in _header(tmp_path / "run")
    assert "clearance: least" in cli_track.summary_table(result)


def test_a_held_object_task_with_targets_in_its_frame_is_tracked_with_the_object(tmp_path):
    goals = "  orientation:\n    - {axis: z, direction: [0.0, -1.0, 0.0], frame: object}\n    - null\n"
    file = write(tmp_path, _with(goals, OBJECT))
    job, result = _track(file, tmp_path / "run")
    assert job.poses is not None and job.grasps.shape == (2, 3)
    assert result.orientation_errors.shape == (3, 2) and np.isnan(result.orientation_errors[:, 1]).all()
    # the goal's world direction is turned with the object: its -y axis in the world
    directions = np.array(result.goals["directions"])[:, 0]
    np.testing.assert_allclose(directions, -job.poses.rotations[:, :, 1], atol=1e-12)


def test_a_malformed_disabled_entry_is_refused_on_its_own_line(tmp_path):
    goals = "  collision:\n    disabled:\n      - [mm1_base_link, mm2_base_link]\n      - mm1_arm_link_1\n"
    (problem,) = _problems(tmp_path, goals).problems
    assert (problem.field, problem.line) == ("task.collision.disabled[1]", 12)
