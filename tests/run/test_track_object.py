"""coopik.track_object: a held object's poses and grasps tracked, per-point offsets through track_path."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import coopik
from coopik import paper, poses
from coopik.exceptions import InputError, TaskError
from coopik.task import load_task

BAR = [[0.0, 0.25, 0.0], [0.0, -0.25, 0.0]]  # the grippers at the bar's ends, on its y axis [m]
REPO_TASK = Path(__file__).resolve().parents[2] / "examples" / "tasks" / "rose_object.yaml"


def test_a_bar_carried_along_the_rose_turning_with_its_tangent_reaches_every_point(free_heading_pair) -> None:
    # the tangent turns three times: only bases whose heading is unbounded follow it without a jump
    rose = poses.from_path(coopik.paths.rose(200), yaw="tangent")
    res = coopik.track_object(free_heading_pair, rose, BAR, paper.x0(1), progress=False)
    assert res.found.all() and res.errors.max() <= 1e-6
    targets = poses.grasp_targets(rose, BAR)
    np.testing.assert_allclose(res.positions, targets, atol=1e-6)
    ends = res.positions[:, 1] - res.positions[:, 0]
    np.testing.assert_allclose(np.linalg.norm(ends, axis=1), 0.5, atol=1e-6)  # the bar keeps its length
    heading = np.unwrap(np.arctan2(ends[:, 1], ends[:, 0]))
    assert np.ptp(heading) > 2 * np.pi  # and turns with the rose (its tangent turns three times)


def test_an_object_that_never_turns_is_the_papers_fixed_relative_vector(youbot_pair) -> None:
    path = coopik.paths.circular(30)
    fixed = poses.from_path(path, rotation=np.eye(3))
    grasps = poses.world_offsets_as_grasps(paper.RELATIVE)
    held = coopik.track_object(youbot_pair, fixed, grasps, paper.x0(1), "lm", progress=False)
    plain = coopik.track_path(youbot_pair, path, paper.RELATIVE, paper.x0(1), "lm", progress=False)
    np.testing.assert_array_equal(held.x, plain.x)
    np.testing.assert_array_equal(held.targets, plain.targets)


def test_a_population_algorithm_takes_the_per_point_offsets_too(youbot_pair) -> None:
    turning = poses.from_path(coopik.paths.circular(3), yaw=[0.0, 0.3, 0.6])
    settings = coopik.make_settings("sde", max_generations=50)
    res = coopik.track_object(youbot_pair, turning, BAR, paper.x0(1), "sde", settings, progress=False)
    desired = poses.grasp_targets(turning, BAR)
    np.testing.assert_allclose(res.targets, desired, atol=1e-15)
    assert res.relative.shape == (3, 1, 3)


def test_a_run_with_per_point_offsets_saves_loads_and_resumes(youbot_pair, tmp_path) -> None:
    rose = poses.from_path(coopik.paths.rose(40), yaw="tangent")
    out = tmp_path / "run"
    full = coopik.track_object(youbot_pair, rose, BAR, paper.x0(1), progress=False, out=out)
    loaded = coopik.TrackingResult.load(out)
    np.testing.assert_array_equal(loaded.relative, full.relative)
    np.testing.assert_array_equal(loaded.targets, full.targets)
    again = coopik.track_object(youbot_pair, rose, BAR, paper.x0(1), progress=False, out=out, resume=True)
    np.testing.assert_array_equal(again.x, full.x)


@pytest.mark.parametrize(
    ("poses_arg", "grasps", "match"),
    [
        ("not poses", BAR, "ObjectPoses"),
        (None, [[0.0, 0.0, 0.0]], "one grasp per end-effector"),
        (None, [[0.0, 0.0]], "grasps must have shape"),
    ],
)
def test_bad_poses_or_grasps_raise_input_errors_naming_the_argument(youbot_pair, poses_arg, grasps, match) -> None:
    given = poses.from_path(coopik.paths.circular(5)) if poses_arg is None else poses_arg
    with pytest.raises(InputError, match=match):
        coopik.track_object(youbot_pair, given, grasps, paper.x0(1), progress=False)


def test_a_per_point_relative_of_the_wrong_length_is_refused(youbot_pair) -> None:
    with pytest.raises(InputError, match=r"relative per point must have shape \(5, 1, 3\)"):
        coopik.track_path(youbot_pair, coopik.paths.circular(5), np.zeros((4, 1, 3)), paper.x0(1), progress=False)


def test_the_rose_object_example_task_gives_the_same_targets_as_the_python_call(youbot_pair) -> None:
    task = load_task(REPO_TASK)
    path, relative = task.path_points(), task.relative_array(youbot_pair)
    rose = poses.from_path(coopik.paths.rose(200), yaw="tangent")
    expected_path, expected_relative = poses.master_and_relative(rose, BAR)
    np.testing.assert_array_equal(path, expected_path)
    np.testing.assert_array_equal(relative, expected_relative)


def _task(tmp_path, task_section: str) -> str:
    file = tmp_path / "t.yaml"
    file.write_text("robot:\n  model: youbots\ntask:\n" + task_section)
    return str(file)


@pytest.mark.parametrize(
    ("section", "field"),
    [
        ("  relative: [[0.0, -0.5, 0.0]]\n", "task.path: required key 'path' is missing"),
        (
            "  path: {type: circular, points: 5}\n  object:\n    path: {type: rose, points: 5}\n"
            "    grasps: [[0, 0.25, 0], [0, -0.25, 0]]\n",
            "task.object: give either task.path",
        ),
        (
            "  relative: [[0.0, -0.5, 0.0]]\n  object:\n    path: {type: rose, points: 5}\n"
            "    grasps: [[0, 0.25, 0], [0, -0.25, 0]]\n",
            "task.relative: with task.object",
        ),
        (
            "  object:\n    path: {type: rose, points: 5}\n    yaw: sideways\n    grasps: [[0, 0, 0]]\n",
            "task.object.yaw",
        ),
    ],
)
def test_object_task_mistakes_name_their_field(tmp_path, section, field) -> None:
    with pytest.raises(TaskError, match=field.replace("(", r"\(")):
        load_task(_task(tmp_path, section))


def test_an_object_task_with_a_grasp_per_end_effector_too_few_names_the_grasps(tmp_path, youbot_pair) -> None:
    task = load_task(_task(tmp_path, "  object:\n    path: {type: rose, points: 5}\n    grasps: [[0, 0, 0]]\n"))
    with pytest.raises(TaskError, match="task.object.grasps: expected 2 grasp point"):
        task.relative_array(youbot_pair)
