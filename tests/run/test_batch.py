"""coopik.solve_many: independent targets solved in parallel threads, with the same answers."""

from __future__ import annotations

import numpy as np
import pytest

import coopik
from coopik.exceptions import InputError


@pytest.fixture(scope="module")
def cold(youbot_pair):
    X = youbot_pair.sample(300, np.random.default_rng(21))
    P = youbot_pair.positions(X)
    return P[:, 0], P[:, 1:] - P[:, :1]


def test_cold_fk_sampled_targets_are_all_reached_and_the_errors_are_the_real_distances(youbot_pair, cold):
    targets, relative = cold
    res = coopik.solve_many(
        youbot_pair, targets, relative, youbot_pair.middle, objective=coopik.ProblemSettings(tolerance=1e-6)
    )
    full = np.concatenate([targets[:, None], targets[:, None] + relative], axis=1)
    np.testing.assert_allclose(res.errors, np.linalg.norm(youbot_pair.positions(res.x) - full, axis=2), atol=1e-15)
    assert res.found.all() and res.errors.max() <= 1e-6
    lower, upper = youbot_pair.bounds
    assert np.all((res.x > lower) & (res.x < upper))
    assert set(res.phase.tolist()) <= set(coopik.solvers.PHASES)
    assert res.throughput > 0 and res.workers >= 1


def test_the_answers_do_not_depend_on_the_number_of_threads(youbot_pair, cold):
    targets, relative = cold
    one = coopik.solve_many(youbot_pair, targets, relative, youbot_pair.middle, "lm", workers=1)
    two = coopik.solve_many(youbot_pair, targets, relative, youbot_pair.middle, "lm", workers=2)
    np.testing.assert_array_equal(one.x, two.x)
    np.testing.assert_array_equal(one.evaluations, two.evaluations)
    assert two.workers == 2


def test_the_global_rescues_run_in_the_threads_with_the_same_answers(youbot_pair, cold):
    # one local start of few steps: many targets fall to hybrid's global search
    settings = coopik.make_settings("hybrid", restarts=0, max_iterations=3, global_rounds=1)
    targets, relative = cold[0][:40], cold[1][:40]
    one = coopik.solve_many(youbot_pair, targets, relative, youbot_pair.middle, "hybrid", settings, workers=1)
    two = coopik.solve_many(youbot_pair, targets, relative, youbot_pair.middle, "hybrid", settings, workers=2)
    assert (one.phase == "global").sum() >= 5
    np.testing.assert_array_equal(one.x, two.x)
    np.testing.assert_array_equal(one.phase, two.phase)
    np.testing.assert_array_equal(one.found, two.found)


def test_each_target_may_have_its_own_relative_vector_and_start(youbot_pair, cold):
    targets, relative = cold
    starts = youbot_pair.sample(len(targets), 4)
    res = coopik.solve_many(youbot_pair, targets[:20], relative[:20], starts[:20], "lm")
    assert res.found.all()
    single = coopik.solve_many(youbot_pair, targets[:1], relative[0], starts[0], "lm")
    np.testing.assert_array_equal(single.x[0], res.x[0])


def test_a_population_algorithm_solves_a_batch_too(youbot_pair):
    target = coopik.paths.circular(200)[0]
    x0 = np.array([0, 0, 0, 0, np.pi / 2, -np.pi / 2, np.pi / 2, 0, 0, -0.5, 0, 0, np.pi / 2, -np.pi / 2, np.pi / 2, 0])
    res = coopik.solve_many(youbot_pair, np.array([target, target]), [[0.0, -0.5, 0.0]], x0, "sde", workers=2)
    assert res.found.all() and res.errors.max() < 1e-4 and set(res.phase) == {"global"}


@pytest.mark.parametrize(
    "bad, match",
    [
        (dict(targets=np.zeros((0, 3))), "targets"),
        (dict(targets=np.array([[np.nan, 0.0, 0.3]])), "target 0"),
        (dict(targets=np.array([[30.0, 0.0, 0.3]])), "target 0"),
        (dict(x_prev=np.zeros(5)), "x_prev"),
        (dict(relative=np.zeros((2, 2, 3))), "relative"),
    ],
)
def test_bad_batches_raise_input_errors_naming_the_argument(youbot_pair, bad, match):
    args = dict(targets=np.array([[0.6, 0.0, 0.35]]), relative=[[0.0, -0.5, 0.0]], x_prev=youbot_pair.middle) | bad
    with pytest.raises(InputError, match=match):
        coopik.solve_many(youbot_pair, args["targets"], args["relative"], args["x_prev"])
