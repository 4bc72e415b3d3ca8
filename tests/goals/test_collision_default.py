"""What collision=None means: on with the default clearance where the model has collision geometry, off otherwise."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import coopik
from coopik.exceptions import SettingsError
from coopik.goals import DEFAULT_CLEARANCE, collision_default, resolve_goals

DATA = Path(__file__).resolve().parents[1] / "data"


def test_the_youbots_avoid_collisions_by_default_with_the_local_solvers(youbot_pair):
    for algorithm in ("hybrid", "lm", None):
        goals = resolve_goals(youbot_pair, algorithm=algorithm)
        assert goals.settings.clearance == DEFAULT_CLEARANCE
        assert goals.collision is not None and "on by default" in goals.note
        assert goals.summary()["collision_note"] == goals.note


def test_the_papers_population_algorithms_keep_the_papers_problem_by_default(youbot_pair):
    for algorithm in coopik.optimizers.names():
        assert resolve_goals(youbot_pair, algorithm=algorithm) is None
        settings, note = collision_default(youbot_pair, algorithm)
        assert settings is None and algorithm in note


def test_collision_false_turns_it_off_and_true_turns_it_on_for_any_algorithm(youbot_pair):
    assert resolve_goals(youbot_pair, collision=False, algorithm="hybrid") is None
    assert resolve_goals(youbot_pair, collision=True, algorithm="sde").settings.clearance == DEFAULT_CLEARANCE


def test_a_model_without_collision_geometry_runs_without_it_and_says_so():
    robot = coopik.CooperativeRobot.from_file(DATA / "planar_base_arm.urdf", ["tip"])
    assert resolve_goals(robot, algorithm="hybrid") is None
    settings, note = collision_default(robot, "hybrid")
    assert settings is None and "no collision geometry" in note


def test_obstacles_turn_avoidance_on_even_for_the_papers_algorithms_and_refuse_false(youbot_pair):
    sphere = coopik.Obstacle.sphere(0.1, xyz=(1.0, 0.0, 0.5))
    goals = resolve_goals(youbot_pair, obstacles=[sphere], algorithm="sde")
    assert goals.settings.clearance == DEFAULT_CLEARANCE
    assert "obstacle_0" in {p.links[0] for p in goals.collision.pairs} | {p.links[1] for p in goals.collision.pairs}
    with pytest.raises(SettingsError, match="need collision avoidance"):
        resolve_goals(youbot_pair, collision=False, obstacles=[sphere])


def test_an_object_shape_needs_the_objects_poses(youbot_pair):
    bar = coopik.Obstacle.box((0.03, 0.6, 0.03))
    with pytest.raises(SettingsError, match="held object's poses"):
        resolve_goals(youbot_pair, object_shape=bar)
    with pytest.raises(SettingsError, match="box, cylinder, mesh"):
        resolve_goals(
            youbot_pair,
            object_shape=coopik.Obstacle.sphere(0.1),
            object_rotations=np.eye(3)[None],
            object_positions=np.zeros((1, 3)),
        )
    goals = resolve_goals(
        youbot_pair,
        points=2,
        object_shape=bar,
        object_rotations=np.stack([np.eye(3)] * 2),
        object_positions=np.eye(2, 3),
    )
    assert goals.moves_object
    first, second = goals.collision_arrays(0), goals.collision_arrays(1)
    held = goals.collision.held
    np.testing.assert_allclose(second.obj_reals[held, :3] - first.obj_reals[held, :3], [-1.0, 1.0, 0.0])
    assert goals.part(1, 2).collision_arrays(0).obj_reals[held, 0] == second.obj_reals[held, 0]
