"""CollisionModel on the paper's youBot pair: clearances at the paper's x0, against coal, on Pinocchio's backend."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import coopik
from coopik.model.collision import BOX, CollisionModel
from coopik.model.collision.reference import coal_distances, with_pairs
from coopik.paper import PART1_X0, PART2_X0

SRDF = Path(__file__).resolve().parents[3] / "urdf" / "coop_youbots.srdf"


@pytest.fixture(scope="module")
def collision(youbot_pair) -> CollisionModel:
    return CollisionModel(youbot_pair, srdf=SRDF)


def _base_pair(collision: CollisionModel) -> int:
    return next(i for i, p in enumerate(collision.pairs) if p.name == "mm1_base_link / mm2_base_link")


@pytest.mark.parametrize("x0", [PART1_X0, PART2_X0])
def test_at_the_papers_x0_the_youbots_are_clear(collision, x0):
    distance, _ = collision.clearances(np.array(x0)[None])
    assert distance[0] > 0
    # bases 0.5 m apart in y, 0.38 m wide: 0.12 m between them
    assert collision.pair_distances(np.array(x0)[None])[0, _base_pair(collision)] == pytest.approx(0.12, abs=1e-12)


def test_bases_moved_into_each_other_collide(collision):
    x = np.array(PART1_X0)
    x[9] = -0.3  # mm2's base y: 0.3 m apart, the footprints overlap by 0.08 m
    distance, pair = collision.clearances(x[None])
    assert distance[0] == pytest.approx(-0.08, abs=1e-12)
    assert collision.pairs[pair[0]].name == "mm1_base_link / mm2_base_link"
    assert collision.pairs[pair[0]].kind == "between"


def test_the_base_gap_grows_with_the_distance_and_its_gradient_says_so(collision):
    x = np.array(PART1_X0)
    x[9] = -0.4  # 2 cm apart: closer than anything else (each base is 4 cm below its link-2 hub)
    distance, pair, grad = collision.clearance_gradients(x[None])
    assert collision.pairs[pair[0]].name == "mm1_base_link / mm2_base_link"
    assert distance[0] == pytest.approx(0.02, abs=1e-12)
    expected = np.zeros(16)
    expected[1], expected[9] = 1.0, -1.0  # mm1 moving +y, mm2 moving -y open the gap
    turns = [2, 10]  # the faces are parallel: turning a base brings one of its corners closer
    np.testing.assert_allclose(np.delete(grad[0], turns), np.delete(expected, turns), atol=1e-12)
    # a one-sided slope: the corner 0.29 m along the base from its centre
    np.testing.assert_allclose(np.abs(grad[0, turns]), 0.29, atol=1e-12)


def test_primitive_distances_never_exceed_coals_of_the_true_geometry(collision, youbot_pair):
    X = np.vstack([youbot_pair.sample(30, rng=5), PART1_X0, PART2_X0])
    ours = collision.pair_distances(X)
    boxes = np.array(
        [
            collision.objects[p.first].primitive.kind == BOX and collision.objects[p.second].primitive.kind == BOX
            for p in collision.pairs
        ]
    )
    for x, row in zip(X, ours):
        reference = coal_distances(collision.model, collision.geometry, collision.pairs, youbot_pair.to_q(x))
        assert np.all(row <= reference + 1e-9)
        np.testing.assert_allclose(row[boxes], reference[boxes], atol=1e-6)  # boxes stay boxes: exact


def test_with_pairs_feeds_pinocchios_compute_distances(collision, youbot_pair):
    geometry = with_pairs(collision.geometry, collision.pairs)
    assert len(geometry.collisionPairs) == collision.n_pairs
    data, gdata = collision.model.createData(), pin.GeometryData(geometry)
    q = youbot_pair.to_q(np.array(PART1_X0))
    pin.computeDistances(collision.model, data, geometry, gdata, q)
    reference = coal_distances(collision.model, collision.geometry, collision.pairs, q)
    np.testing.assert_allclose([r.min_distance for r in gdata.distanceResults], reference, atol=1e-9)


def test_on_pinocchios_backend_the_same_clearances_and_gradients(collision, youbot_pair):
    slow = CollisionModel(coopik.CooperativeRobot.youbots(backend="pinocchio"), srdf=SRDF)
    assert not slow.compiled and collision.compiled
    X = youbot_pair.sample(25, rng=3)
    d, p, g = collision.clearance_gradients(X)
    ds, ps, gs = slow.clearance_gradients(X)
    np.testing.assert_allclose(ds, d, atol=1e-12)
    np.testing.assert_array_equal(ps, p)
    np.testing.assert_allclose(gs, g, atol=1e-9)
    np.testing.assert_allclose(slow.pair_distances(X), collision.pair_distances(X), atol=1e-12)
    np.testing.assert_allclose(slow.clearances(X)[0], d, atol=1e-12)


def test_the_model_describes_itself(collision):
    assert repr(collision) == "CollisionModel(objects=20, pairs=146 (within: 46, between: 100), compiled=True)"
