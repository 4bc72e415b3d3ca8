"""The batched clearance kernels: the least pair distance, its pair, and its gradient against finite differences."""

from __future__ import annotations

import numpy as np
import pytest

from coopik.model.collision.clearance import clearance_at, clearance_buffers, clearances, world_clearances


@pytest.fixture(scope="module")
def population(youbot_pair) -> np.ndarray:
    return youbot_pair.sample(300, rng=11)


def test_the_clearance_is_the_least_pair_distance(youbot_collision, population):
    distance, pair = youbot_collision.clearances(population)
    every = youbot_collision.pair_distances(population)
    np.testing.assert_array_equal(distance, every.min(axis=1))
    # the pair reported is one that has it (several may tie: each youBot's base and link-2 hub)
    np.testing.assert_array_equal(every[np.arange(len(population)), pair], distance)
    assert np.any(distance < 0) and np.any(distance > 0)


def test_with_gradients_the_clearances_are_the_same(youbot_collision, population):
    distance, pair = youbot_collision.clearances(population)
    d, p, g = youbot_collision.clearance_gradients(population)
    np.testing.assert_array_equal(d, distance)
    np.testing.assert_array_equal(p, pair)
    assert g.shape == population.shape


def test_the_gradient_is_the_closest_pairs_derivative(youbot_collision, youbot_pair, population):
    h = 1e-6
    lower, upper = youbot_pair.bounds
    _, pair, grad = youbot_collision.clearance_gradients(population[:60])
    checked = 0
    for x, i, g in zip(population[:60], pair, grad):
        if np.any(x - h < lower) or np.any(x + h > upper):
            continue
        steps = np.eye(len(x)) * h
        plus = youbot_collision.pair_distances(x + steps)[:, i]
        minus = youbot_collision.pair_distances(x - steps)[:, i]
        numeric = (plus - minus) / (2 * h)
        # away from a switch of closest features the one-sided slopes agree, and so must we
        smooth = np.abs(plus + minus - 2 * youbot_collision.pair_distances(x[None])[0, i]) < 1e-9
        np.testing.assert_allclose(g[smooth], numeric[smooth], rtol=0, atol=1e-6)
        checked += 1
    assert checked > 40


def test_one_configuration_with_buffers_matches_the_batch(youbot_collision, youbot_pair, population):
    tree = youbot_pair.tree_arrays
    oi, orr, pairs = youbot_collision.arrays
    buffers = clearance_buffers(tree.joint_ints.shape[0], oi.shape[0], pairs.shape[0])
    d, p, G = youbot_collision.clearance_gradients(population[:20])
    g = np.empty(youbot_pair.dof)
    for n, x in enumerate(population[:20]):
        dn, pn = clearance_at(x[None].copy(), tree.joint_ints, tree.joint_reals, oi, orr, pairs, buffers, g)
        assert dn == d[n] and pn == p[n]
        np.testing.assert_allclose(g, G[n], atol=1e-15)
        # without a gradient buffer: the same distance
        assert (
            clearance_at(x[None].copy(), tree.joint_ints, tree.joint_reals, oi, orr, pairs, buffers, np.empty(0))[0]
            == dn
        )


def test_rows_placed_elsewhere_give_the_same_clearance(youbot_collision, population):
    distance, pair = youbot_collision.clearances(population)
    d, p, witness = world_clearances(
        youbot_collision.world_rows(population),
        youbot_collision.arrays.obj_ints[:, 0].copy(),
        youbot_collision.arrays.pairs,
    )
    np.testing.assert_array_equal(d, distance)
    np.testing.assert_array_equal(p, pair)
    np.testing.assert_allclose(np.linalg.norm(witness[:, 6:9], axis=1), 1.0)


def test_no_pairs_means_no_clearance_limit(youbot_pair, youbot_collision, population):
    tree = youbot_pair.tree_arrays
    oi, orr, _ = youbot_collision.arrays
    d, p, g = clearances(
        population[:5], tree.joint_ints, tree.joint_reals, oi, orr, np.zeros((0, 2), dtype=np.int64), True
    )
    assert np.all(np.isinf(d)) and np.all(p == -1) and np.all(g == 0)
