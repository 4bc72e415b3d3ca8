"""coopik.solve_many: independent targets solved in parallel threads, with the same answers."""

from __future__ import annotations

import time

import numpy as np
import pytest

import coopik
from coopik.exceptions import InputError
from coopik.run import batch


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
        (dict(targets=np.array([[True, False, True]])), r"targets must be .*got a bool"),
        (dict(targets=[[0.6, True, 0.35]]), r"targets must be .*got a bool \(True\)"),
        (dict(targets=np.array([[0.6, 0.0, 0.35]], dtype=complex)), r"targets must be .*got a complex number"),
        (dict(relative=[[0.0, -0.5j, 0.0]]), r"relative must be .*got a complex number"),
    ],
)
def test_bad_batches_raise_input_errors_naming_the_argument(youbot_pair, bad, match):
    args = dict(targets=np.array([[0.6, 0.0, 0.35]]), relative=[[0.0, -0.5, 0.0]], x_prev=youbot_pair.middle) | bad
    with pytest.raises(InputError, match=match):
        coopik.solve_many(youbot_pair, args["targets"], args["relative"], args["x_prev"])


@pytest.mark.parametrize("workers", [0, -1, True, 1.7, 2.0, "2"])
def test_a_workers_count_that_is_not_an_integer_of_at_least_1_is_refused(youbot_pair, workers):
    with pytest.raises(InputError, match=r"workers must be an integer >= 1") as caught:
        coopik.solve_many(youbot_pair, [[0.6, 0.0, 0.35]], [[0.0, -0.5, 0.0]], youbot_pair.middle, workers=workers)
    assert caught.value.name == "workers"


def test_ten_billion_targets_are_refused_at_once_naming_the_cap(youbot_pair):
    targets = np.broadcast_to(np.array([0.6, 0.0, 0.35]), (10**10, 3))  # no memory: one row seen 10^10 times
    start = time.perf_counter()
    with pytest.raises(
        InputError, match=r"at most 1000000 targets per call \(coopik.run.batch.MAX_TARGETS\), got 10000000000"
    ):
        coopik.solve_many(youbot_pair, targets, [[0.0, -0.5, 0.0]], youbot_pair.middle)
    assert time.perf_counter() - start < 2.0


def test_the_target_cap_is_read_at_each_call_and_the_cap_itself_is_accepted(youbot_pair, cold, monkeypatch):
    monkeypatch.setattr(batch, "MAX_TARGETS", 3)
    targets, relative = cold
    assert coopik.solve_many(youbot_pair, targets[:3], relative[:3], youbot_pair.middle, "lm").found.all()
    with pytest.raises(InputError, match="MAX_TARGETS"):
        coopik.solve_many(youbot_pair, targets[:4], relative[:4], youbot_pair.middle, "lm")
    with pytest.raises(InputError, match="MAX_TARGETS"):  # a list is counted before numpy walks it
        coopik.solve_many(youbot_pair, targets[:4].tolist(), relative[:4], youbot_pair.middle, "lm")


def test_each_target_keeps_its_own_seeds_answer_in_whatever_thread_slice_it_falls(youbot_pair, cold):
    # 100 targets: slices of 64 with one thread, 50 with two, 34 with three; and a 70-target prefix.
    # Five reach steps per start: most targets restart, from points drawn with their own seed.
    targets, relative = cold[0][:100], cold[1][:100]
    settings = coopik.make_settings("lm", max_iterations=5)

    def batch(n: int, workers: int):
        return coopik.solve_many(
            youbot_pair, targets[:n], relative[:n], youbot_pair.middle, "lm", settings, workers=workers
        )

    runs = {w: batch(100, w) for w in (1, 2, 3)}
    assert (runs[1].phase == "restart").sum() >= 50 and runs[1].found.sum() >= 50
    for w in (2, 3):
        np.testing.assert_array_equal(runs[w].x, runs[1].x)
        np.testing.assert_array_equal(runs[w].evaluations, runs[1].evaluations)
    np.testing.assert_array_equal(batch(70, 2).x, runs[1].x[:70])  # target i's seed is the batch seed's i-th
    np.testing.assert_array_equal(batch(1, 1).x[0], runs[2].x[0])  # the first target alone
