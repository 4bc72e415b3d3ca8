"""CollisionModel.closest_points: the closest pair's witness points, against pair_distances and coal."""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin
import pytest

from coopik.model.collision import BOX, CollisionModel
from coopik.model.shipped import shipped_srdf
from coopik.paper import PART1_X0


@pytest.fixture(scope="module")
def population(youbot_pair) -> np.ndarray:
    return np.vstack([youbot_pair.sample(40, rng=7), PART1_X0])


def _coal_shape(kind: int, row: np.ndarray) -> tuple[coal.CollisionGeometry, coal.Transform3s]:
    """A primitive's row in the world (15,) as a coal shape and its placement."""
    if kind == BOX:
        return coal.Box(*(2 * row[12:15])), coal.Transform3s(row[3:12].reshape(3, 3), row[0:3])
    a, b, radius = row[0:3], row[3:6], row[6]
    length = float(np.linalg.norm(b - a))
    if length < 1e-12:
        return coal.Sphere(radius), coal.Transform3s(np.eye(3), a)
    rotation = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), (b - a) / length).matrix()
    return coal.Capsule(radius, length), coal.Transform3s(rotation, 0.5 * (a + b))


def _coal_distance(shape_a, place_a, shape_b, place_b) -> float:
    return coal.distance(shape_a, place_a, shape_b, place_b, coal.DistanceRequest(), coal.DistanceResult())


def test_the_distance_and_pair_are_the_clearances_and_the_least_pair_distance(youbot_collision, population):
    distance, pair, points = youbot_collision.closest_points(population)
    assert points.shape == (len(population), 2, 3)
    reference, closest = youbot_collision.clearances(population)
    np.testing.assert_allclose(distance, reference, atol=1e-12)
    every = youbot_collision.pair_distances(population)
    np.testing.assert_allclose(distance, every.min(axis=1), atol=1e-12)
    np.testing.assert_allclose(every[np.arange(len(population)), pair], distance, atol=1e-12)
    assert np.all(pair >= 0)
    apart = distance > 0
    assert np.any(apart) and np.any(~apart)
    # separated: the witness points are as far apart as the objects
    np.testing.assert_allclose(np.linalg.norm(points[apart, 1] - points[apart, 0], axis=1), distance[apart], atol=1e-9)


def test_the_witness_points_lie_on_their_primitives_as_coal_sees_them(youbot_collision, population):
    distance, pair, points = youbot_collision.closest_points(population)
    world = youbot_collision.world_rows(population)
    kinds = youbot_collision.arrays.obj_ints[:, 0]
    dot = coal.Sphere(1e-9)
    for n in range(len(population)):
        objects = youbot_collision.arrays.pairs[pair[n]]
        shapes = [_coal_shape(kinds[k], world[n, k]) for k in objects]
        assert _coal_distance(*shapes[0], *shapes[1]) == pytest.approx(distance[n], abs=1e-6)
        if distance[n] <= 0:
            continue
        for (shape, place), point in zip(shapes, points[n]):
            on_surface = _coal_distance(shape, place, dot, coal.Transform3s(np.eye(3), point))
            assert abs(on_surface) < 1e-6


def test_on_pinocchios_backend_the_same_points(youbot_collision, population):
    import coopik

    slow = CollisionModel(
        coopik.CooperativeRobot.youbots(backend="pinocchio"), srdf=shipped_srdf(youbot_collision.robot)
    )
    d, p, pts = youbot_collision.closest_points(population[:10])
    ds, ps, ptss = slow.closest_points(population[:10])
    np.testing.assert_allclose(ds, d, atol=1e-12)
    np.testing.assert_array_equal(ps, p)
    np.testing.assert_allclose(ptss, pts, atol=1e-9)
