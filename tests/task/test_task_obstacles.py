"""task.obstacles and task.object.shape in task files: loaded as coopik.Obstacle, wrong entries named with their line."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from task_support import BASE, write

from coopik import Obstacle
from coopik.exceptions import TaskError
from coopik.task import load_task

OBSTACLES = """\
  obstacles:
    - {box: [0.2, 0.2, 0.3], pose: {xyz: [-0.25, 0.15, 0.15], rpy: [0.0, 0.0, 0.0]}}
    - {sphere: 0.1, pose: {xyz: [1.0, 0.0, 0.5]}}
    - {cylinder: {radius: 0.05, length: 0.8}, pose: {xyz: [0.0, 1.0, 0.4], quaternion: [0, 0, 0, 1]}}
    - {capsule: {radius: 0.05, length: 0.8}, pose: {xyz: [0.0, 1.0, 0.4]}}
    - {mesh: table.stl, scale: 1.0, pose: {xyz: [2.0, 0.0, 0.0]}}
"""
OBJECT = """\
robot:
  model: youbots
task:
  object:
    path: {type: circular, points: 5}
    yaw: 0.5
    grasps: [[0.0, 0.25, 0.0], [0.0, -0.25, 0.0]]
"""


@pytest.fixture
def table(tmp_path):
    trimesh.creation.box((1.0, 0.6, 0.05)).export(tmp_path / "table.stl")
    return tmp_path / "table.stl"


def test_the_issues_obstacles_load_as_obstacles_with_the_mesh_beside_the_task(tmp_path, table):
    task = load_task(write(tmp_path, BASE + OBSTACLES))
    options = task.goal_options(task.build_robot())
    box, sphere, cylinder, capsule, mesh = options["obstacles"]
    assert box == Obstacle.box((0.2, 0.2, 0.3), xyz=(-0.25, 0.15, 0.15))
    assert sphere == Obstacle.sphere(0.1, xyz=(1.0, 0.0, 0.5))
    np.testing.assert_allclose(cylinder.rotation, np.eye(3), atol=1e-12)  # (x, y, z, w) = (0, 0, 0, 1): none
    assert (capsule.kind, capsule.size) == ("capsule", (0.05, 0.8))
    assert (mesh.kind, mesh.path, mesh.size) == ("mesh", str(table), (1.0, 1.0, 1.0))
    assert options["collision"] is None  # not given: the default, on with obstacles


@pytest.mark.parametrize(
    "entry, field, fragment",
    [
        ("{sphere: -0.1}", "task.obstacles[0].sphere", "> 0"),
        ("{box: [0.2, 0.2]}", "task.obstacles[0].box", "3 finite numbers"),
        ("{cylinder: 0.1}", "task.obstacles[0].cylinder", "radius"),
        ("{box: [0.2, 0.2, 0.2], pose: {xyz: [0, 0]}}", "task.obstacles[0].pose.xyz", "3 finite numbers"),
        (
            "{box: [0.2, 0.2, 0.2], pose: {rpy: [0, 0, 0], quaternion: [0, 0, 0, 1]}}",
            "task.obstacles[0].pose.quaternion",
            "not both",
        ),
        ("{mesh: missing.stl}", "task.obstacles[0].mesh", "no such file"),
        ("{cone: 0.1}", "task.obstacles[0].cone", "unknown key"),
    ],
)
def test_a_wrong_obstacle_is_refused_at_load_with_its_field_and_line(tmp_path, entry, field, fragment):
    with pytest.raises(TaskError) as info:
        load_task(write(tmp_path, BASE + f"  obstacles:\n    - {entry}\n"))
    (problem,) = info.value.problems
    assert problem.field == field and fragment in problem.message
    assert problem.line == 10  # BASE's 8 lines, then "obstacles:"


def test_the_objects_shape_is_a_box_cylinder_or_mesh_in_its_frame(tmp_path):
    text = OBJECT + "    shape: {box: [0.03, 0.6, 0.03], pose: {xyz: [0.0, 0.0, 0.01]}}\n"
    task = load_task(write(tmp_path, text))
    options = task.goal_options(task.build_robot())
    assert options["object_shape"] == Obstacle.box((0.03, 0.6, 0.03), xyz=(0.0, 0.0, 0.01))
    with pytest.raises(TaskError) as info:
        load_task(write(tmp_path, OBJECT + "    shape: {sphere: 0.1}\n"))
    assert info.value.problems[0].field == "task.object.shape.sphere"


def test_obstacles_with_collision_false_are_refused(tmp_path):
    with pytest.raises(TaskError, match=r"task\.collision: obstacles and an object shape need collision avoidance"):
        load_task(write(tmp_path, BASE + "  collision: false\n  obstacles:\n    - {sphere: 0.1}\n"))


def test_collision_false_is_kept_apart_from_not_given(tmp_path):
    task = load_task(write(tmp_path, BASE + "  collision: false\n"))
    assert task.collision_settings() is False
    assert task.goal_options(task.build_robot())["collision"] is False


@pytest.mark.slow
def test_coopik_track_avoids_collisions_by_default_and_collision_false_turns_it_off(tmp_path, capsys):
    from coopik.cli import commands as cli

    base = BASE.replace("[[0.0, -0.5, 0.0]]", "[[0.0, -0.3, 0.0]]")  # grippers 0.3 m apart
    header = {}
    for name, extra in (("default", ""), ("off", "  collision: false\n")):
        file = write(tmp_path, base + extra, f"{name}.yaml")
        out = tmp_path / name
        cli.main(["track", str(file), "--points", "3", "--out", str(out), "--no-html", "--no-plots", "--no-progress"])
        header[name] = (out / "metrics.csv").read_text().splitlines()[0].split(",")
        header[name + " note"] = capsys.readouterr().out
    assert "clearance" in header["default"] and "clearance" not in header["off"]
    assert "on by default" in header["default note"] and "note:" not in header["off note"]
