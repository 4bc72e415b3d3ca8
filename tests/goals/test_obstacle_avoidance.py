"""Runs with obstacles, the bar as a collision body and the default avoidance, judged by coal on the true shapes."""

from __future__ import annotations

import numpy as np
import pytest

import coopik
from coopik import paper
from coopik.goals import DEFAULT_CLEARANCE, resolve_goals
from coopik.model.collision import OBJECT, Obstacle

GRASPS = [[0.0, 0.25, 0.0], [0.0, -0.25, 0.0]]
BAR = Obstacle.box((0.03, 0.6, 0.03))  # the 0.5 m grasp span and 5 cm beyond each gripper
BOX = Obstacle.box((0.2, 0.2, 0.3), xyz=(0.3, -0.25, 0.15))  # on the floor, between the bases' lanes


def _coal(robot, x, poses, **bodies) -> tuple[np.ndarray, object]:
    """Coal's distances (K, n_pairs) of the run's checked pairs, on the true shapes, and the model."""
    goals = resolve_goals(
        robot,
        points=len(x),
        object_rotations=poses.rotations,
        object_positions=poses.positions,
        algorithm="hybrid",
        **bodies,
    )
    model = goals.collision
    return model.reference_distances(x, (poses.rotations, poses.positions)), model


@pytest.mark.slow
def test_a_box_across_the_bases_path_and_the_bar_keep_the_clearance_by_coal_or_are_not_found(youbot_pair):
    poses = coopik.poses.from_path(coopik.paths.sinusoidal(12), yaw="tangent")
    bodies = {"obstacles": [BOX], "object_shape": BAR}
    res = coopik.track_object(youbot_pair, poses, GRASPS, paper.x0(1), progress=False, **bodies)
    reference, model = _coal(youbot_pair, res.x, poses, **bodies)
    box = np.array(["obstacle_0" in p.links for p in model.pairs])
    bar = np.array([p.kind == OBJECT for p in model.pairs])
    assert box.sum() > 10 and bar.sum() > 10
    assert res.found.sum() >= 6  # most points are reachable around the box
    kept = reference[res.found]
    assert kept.min() >= DEFAULT_CLEARANCE - 1e-9
    assert kept[:, box].min() >= DEFAULT_CLEARANCE - 1e-9 and kept[:, bar].min() >= DEFAULT_CLEARANCE - 1e-9
    np.testing.assert_array_less(res.clearance[res.found], reference[res.found].min(axis=1) + 1e-9)
    # a point on target that is not found keeps no clearance, or is reached only by a jump (12
    # points of the path are steps of up to 0.3 m)
    on_target = ~res.found & (res.errors.max(axis=1) < 1e-9) & (res.jump_joint < 0)
    assert np.all(res.clearance[on_target] < DEFAULT_CLEARANCE)
    # the box is in the way: tracked without avoidance, the bases come closer to it than the clearance
    plain = coopik.track_object(youbot_pair, poses, GRASPS, paper.x0(1), progress=False, collision=False)
    assert _coal(youbot_pair, plain.x, poses, **bodies)[0][:, box].min() < DEFAULT_CLEARANCE


@pytest.mark.slow
def test_by_default_two_youbots_03_m_apart_no_longer_overlap_at_a_found_point(youbot_pair):
    path, relative = coopik.paths.circular(6), 0.6 * paper.RELATIVE  # the grippers 0.3 m apart
    # six points of a circle are jumps; judged, the planner would replan both runs from other starts
    res = coopik.track_path(youbot_pair, path, relative, paper.x0(1), progress=False, max_step=False)
    goals = resolve_goals(youbot_pair, algorithm="hybrid")
    assert res.goals["collision_note"] == goals.note and res.clearance is not None
    reference = goals.collision.reference_distances(res.x)
    assert res.found.any() and reference[res.found].min() >= DEFAULT_CLEARANCE - 1e-9
    off = coopik.track_path(youbot_pair, path, relative, paper.x0(1), progress=False, collision=False, max_step=False)
    assert off.clearance is None and off.goals is None
    assert goals.collision.reference_distances(off.x).min() < 0.0  # the links overlap without it
