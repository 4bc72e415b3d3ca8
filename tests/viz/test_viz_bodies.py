"""The viewer draws a run's obstacles where they stand and the held object's shape at each frame's pose."""

from __future__ import annotations

import numpy as np
import trimesh

import coopik
from coopik import viz
from coopik.goals import resolve_goals
from coopik.model.collision import Obstacle


def test_the_page_draws_every_obstacle_and_moves_the_objects_shape_with_its_poses(youbot_pair, tmp_path):
    trimesh.creation.box((0.4, 0.3, 0.05)).export(tmp_path / "table.stl")
    obstacles = [
        Obstacle.box((0.2, 0.2, 0.3), xyz=(-0.25, 0.15, 0.15)),
        Obstacle.sphere(0.1, xyz=(1.0, 0.0, 0.5)),
        Obstacle.cylinder(0.05, 0.8, xyz=(0.0, 1.0, 0.4)),
        Obstacle.capsule(0.05, 0.8, xyz=(0.0, 1.2, 0.4)),
        Obstacle.mesh(tmp_path / "table.stl", xyz=(2.0, 0.0, 0.0)),
    ]
    poses = coopik.poses.from_path(coopik.paths.circular(5), yaw="tangent")
    goals = resolve_goals(
        youbot_pair,
        points=5,
        obstacles=obstacles,
        object_shape=Obstacle.box((0.03, 0.6, 0.03)),
        object_rotations=poses.rotations,
        object_positions=poses.positions,
    ).summary()
    X = np.repeat(youbot_pair.middle[None], 5, axis=0)
    commands = viz.read_scene(viz.animation_html(youbot_pair, X, goals=goals))
    drawn = {c["path"] for c in commands if c["type"] == "set_object"}
    assert {f"/meshcat/coopik/obstacles/{k}" for k in range(5)} <= drawn
    assert "/meshcat/coopik/object_shape/shape" in drawn
    placed = {c["path"]: np.array(c["matrix"]).reshape(4, 4).T for c in commands if c["type"] == "set_transform"}
    np.testing.assert_allclose(placed["/meshcat/coopik/obstacles/1"][:3, 3], [1.0, 0.0, 0.5])
    animation = next(c for c in commands if c["type"] == "set_animation")
    tracks = [clip for clip in animation["animations"] if clip["path"] == "/meshcat/coopik/object_shape"]
    (clip,) = tracks
    positions = next(t for t in clip["clip"]["tracks"] if t["name"] == ".position")
    np.testing.assert_allclose(np.asarray(positions["values"]).reshape(5, 3), poses.positions)
