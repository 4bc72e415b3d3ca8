"""Tests of the algorithms' modules (sde, cfpso, fpa, kabc): the paper's constants and the operators, called directly."""

from __future__ import annotations

from itertools import permutations

import numpy as np
import pytest
from optimizer_support import box, sphere

from coopik.optimizers import CFPSOSettings, FPASettings, KABCSettings, cfpso, fpa, get, kabc, make_settings, sde
from coopik.optimizers.base import greedy_init

# ---- the paper's constants and the operators ---------------------------------------------


def test_cfpso_constriction_is_computed_from_phi_4_1():
    s = CFPSOSettings()
    assert s.C1 == s.C2 == 2.05
    assert s.chi == pytest.approx(0.729844, abs=1e-6)
    assert cfpso.constriction(4.1) == s.chi


def test_fpa_mantegna_sigma_is_0_696575_for_lambda_1_5():
    assert fpa.mantegna_sigma(1.5) == pytest.approx(0.696575, abs=1e-6)
    assert FPASettings().params()[2] == fpa.mantegna_sigma(1.5)


def test_kabc_default_limit_is_n_times_d_over_2_and_onlookers_are_n_minus_pf():
    settings = KABCSettings()
    rng = np.random.default_rng(0)
    X0 = rng.random((20, 16))
    state = kabc._init(X0, sphere(X0), settings.params(), rng)
    assert state[-1][0] == 30 * 16 / 2
    assert settings.params()[:2] == (20, 10)
    explicit = KABCSettings(limit=7)
    assert kabc._init(X0, sphere(X0), explicit.params(), rng)[-1][0] == 7


def test_cfpso_starts_at_rest_and_clamps_velocity_to_the_range_fraction():
    settings = CFPSOSettings(C1=20.0, C2=20.0, vmax_fraction=0.25)  # big pulls so the clamp binds
    lower, upper = box(3, 1.0)
    rng = np.random.default_rng(1)
    X0 = np.array([[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0], [0.5, -0.5, 0.0]])
    state = cfpso._init(X0, sphere(X0), settings.params(), rng)
    np.testing.assert_array_equal(state[1], 0.0)
    U = cfpso._ask(state, lower, upper, settings.params(), 1, 10, rng)
    V = state[1]
    assert np.max(np.abs(V)) == pytest.approx(0.25 * 2.0)
    np.testing.assert_array_equal(U, X0 + V)


def test_cfpso_moves_unconditionally_but_keeps_the_best_memories():
    settings = CFPSOSettings()
    lower, upper = box(2, 1.0)
    rng = np.random.default_rng(2)
    X0 = np.array([[0.1, 0.1], [0.5, 0.5], [0.9, -0.9]])
    state = cfpso._init(X0, sphere(X0), settings.params(), rng)
    U = X0 + 10.0  # all worse
    cfpso._tell(state, U, sphere(U), settings.params(), 1, rng)
    np.testing.assert_array_equal(state[0], U)  # positions moved
    np.testing.assert_array_equal(state[2], X0)  # pbest kept
    assert state[4][0] == 0  # gbest: the particle at (0.1, 0.1)


def test_fpa_global_branch_only_leaves_the_best_flower_in_place():
    # p = 1 with "rand<p": every flower pollinates globally, x + L (g* - x), so g* itself stays.
    lower, upper = box(4, 5.0)
    rng = np.random.default_rng(4)
    X0 = rng.uniform(-5, 5, (10, 4))
    f0 = sphere(X0)
    for global_if, stays in (("rand<p", True), ("rand>p", False)):
        params = FPASettings(p=1.0, global_if=global_if).params()
        state = fpa._init(X0, f0, params, rng)
        U = fpa._ask(state, lower, upper, params, 1, 10, rng)
        best = int(np.argmin(f0))
        assert np.array_equal(U[best], X0[best]) == stays
        if not stays:
            # All local: x_i + eps (x_j - x_k) keeps every trial in the span of the flowers.
            assert np.all(np.abs(U) < 3 * 5.0)


def test_kabc_abandoned_source_gets_a_uniform_scout_accepted_even_if_worse():
    settings = KABCSettings(population=6, food_sources=4, limit=3)
    params = settings.params()
    lower, upper = box(2, 1.0)
    rng = np.random.default_rng(5)
    X0 = np.array([[0.0, 0.0], [0.1, 0.0], [0.0, 0.2], [0.3, 0.3]])
    state = kabc._init(X0, sphere(X0), params, rng)
    X, fX, fit, trial, source, scout, L = state
    trial[0] = 4  # > limit 3: source 0 (the optimum itself) is abandoned
    U = kabc._ask(state, lower, upper, params, 1, 10, rng)
    assert U.shape == (6, 2)
    assert list(scout) == [True, False, False, False]
    assert np.all((U[0] >= lower) & (U[0] <= upper))
    # Employed trials change one coordinate of their own source.
    for i in range(1, 4):
        assert np.sum(U[i] != X0[i]) <= 1
    assert np.all(source[:4] == np.arange(4))
    fU = sphere(U)
    fU[4:] = np.inf  # onlookers fail, so only the employed and scout trials count
    kabc._tell(state, U, fU, params, 1, rng)
    np.testing.assert_array_equal(X[0], U[0])  # worse than (0, 0) and accepted anyway
    assert trial[0] == 0
    assert fit[0] == pytest.approx(1.0 / (1.0 + fU[0]))


def test_kabc_onlookers_are_compared_against_the_source_after_its_employed_update():
    settings = KABCSettings(population=3, food_sources=2, limit=100)
    params = settings.params()
    rng = np.random.default_rng(6)
    X0 = np.array([[1.0, 1.0], [2.0, 2.0]])
    state = kabc._init(X0, sphere(X0), params, rng)
    X, fX, fit, trial, source, scout, L = state
    U = np.array([[0.5, 1.0], [2.0, 2.0], [0.8, 1.0]])  # employed improves 0; onlooker in between
    source[:] = [0, 1, 0]
    scout[:] = False
    trial[1] = 5
    kabc._tell(state, U, sphere(U), params, 1, rng)
    np.testing.assert_array_equal(X[0], [0.5, 1.0])  # the onlooker's 1.64 loses to 1.25
    assert trial[0] == 1  # employed success reset it, the onlooker's failure counts
    assert trial[1] == 0  # a tie (<=) is accepted


def test_kabc_fitness_is_1_over_1_plus_f_or_1_plus_abs_f():
    assert kabc._fitness(0.0) == 1.0
    assert kabc._fitness(3.0) == 0.25
    assert kabc._fitness(-2.0) == 3.0
    assert kabc._fitness(np.inf) == 0.0
    assert kabc._fitness(np.nan) == 0.0


# ---- SDE's operators, called directly --------------------------------------------------------


def _sde_state(X: np.ndarray, f: np.ndarray, params: tuple):
    return greedy_init(
        np.ascontiguousarray(X, dtype=np.float64), np.asarray(f, dtype=np.float64), params, np.random.default_rng(0)
    )


def _far_best_population(n: int, d: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    # Individual 0 is the best (by f) and sits at +100 in every coordinate, the others in [0, 1)^d.
    X = np.random.default_rng(seed).random((n, d))
    X[0] += 100.0
    f = np.arange(n, dtype=float)
    return X, f


def _mutant_candidates(X: np.ndarray, F: float) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """For every i, all rand/1 mutants (r1, r2, r3) and all best/2 mutants (r1..r4), rk distinct and != i."""
    n = X.shape[0]
    best = 0
    rand1, best2 = [], []
    for i in range(n):
        others = [r for r in range(n) if r != i]
        rand1.append(np.array([X[a] + F * (X[b] - X[c]) for a, b, c in permutations(others, 3)]))
        best2.append(
            np.array([X[best] + F * (X[a] - X[b]) + F * (X[c] - X[d]) for a, b, c, d in permutations(others, 4)])
        )
    return rand1, best2


def _branches(U: np.ndarray, rand1, best2) -> np.ndarray:
    """(N,) 1 where trial i is a best/2 mutant, 0 where a rand/1 one; fails if it is neither or both (CR = 1)."""
    out = np.empty(U.shape[0], dtype=int)
    for i, u in enumerate(U):
        is_rand1 = bool(np.any(np.all(np.abs(rand1[i] - u) <= 1e-9, axis=1)))
        is_best2 = bool(np.any(np.all(np.abs(best2[i] - u) <= 1e-9, axis=1)))
        assert is_rand1 != is_best2, f"trial {i} = {u} is {'both' if is_rand1 else 'neither'} rand/1 and best/2"
        out[i] = is_best2
    return out


def _best2_share(settings, g: int, calls: int = 300, seed: int = 0) -> float:
    X, f = _far_best_population(6, 3, seed=11)
    params = settings.params()
    state = _sde_state(X, f, params)
    rand1, best2 = _mutant_candidates(X, settings.F)
    lower, upper = box(3, 200.0)
    rng = np.random.default_rng(seed)
    gmax = int(settings.max_generations)
    shares = [_branches(sde._ask(state, lower, upper, params, g, gmax, rng), rand1, best2) for _ in range(calls)]
    return float(np.mean(shares))


def test_sde_best2_share_grows_from_0_at_g1_to_half_at_mid_run_to_1_at_gmax():
    # explore_first: best/2 while rand < G / Gmax (reconstruction §4), 300 calls x 6 trials each.
    settings = make_settings("sde", population=6, max_generations=1000, CR=1.0)
    assert _best2_share(settings, 1) < 0.01  # expected 0.001
    assert _best2_share(settings, 250) == pytest.approx(0.25, abs=0.05)
    assert _best2_share(settings, 500) == pytest.approx(0.5, abs=0.05)
    assert _best2_share(settings, 1000) == 1.0  # rand < 1 always


def test_sde_inverted_switch_uses_best2_early_and_rand1_at_gmax():
    settings = make_settings("sde", population=6, max_generations=1000, CR=1.0, switch="inverted")
    assert _best2_share(settings, 1) > 0.99
    assert _best2_share(settings, 500) == pytest.approx(0.5, abs=0.05)
    assert _best2_share(settings, 1000) == 0.0


@pytest.mark.parametrize("mutation", ["samdeco", "rand1", "best2"])
def test_sde_crossover_cr0_changes_exactly_one_coordinate_and_cr1_changes_all(mutation):
    rng = np.random.default_rng(3)
    X = rng.normal(size=(20, 6))
    lower, upper = box(6, 10.0)
    for CR, changed in ((0.0, 1), (1.0, 6)):
        params = make_settings("sde", population=20, CR=CR, F=0.5, mutation=mutation).params()
        state = _sde_state(X, sphere(X), params)
        for g in (1, 500, 1000):
            U = sde._ask(state, lower, upper, params, g, 1000, rng)
            np.testing.assert_array_equal(np.sum(U != X, axis=1), changed, err_msg=f"CR = {CR}, g = {g}")


def test_sde_rand1_trial_is_x_r1_plus_f_times_x_r2_minus_x_r3_with_distinct_partners_other_than_i():
    F = 0.7
    rng = np.random.default_rng(8)
    X = rng.normal(size=(6, 3))
    params = make_settings("sde", population=6, F=F, CR=1.0, mutation="rand1").params()
    state = _sde_state(X, sphere(X), params)
    lower, upper = box(3, 10.0)
    # every ordered triple of distinct indices of the whole population, i included (brute force)
    triples = list(permutations(range(6), 3))
    candidates = np.array([X[a] + F * (X[b] - X[c]) for a, b, c in triples])  # (120, 3)
    seen = [set() for _ in range(6)]
    for _ in range(400):
        U = sde._ask(state, lower, upper, params, 1, 10, rng)
        hits = np.all(np.abs(candidates[None] - U[:, None]) <= 1e-12, axis=2)  # (6, 120)
        for i in range(6):
            matches = [triples[t] for t in np.flatnonzero(hits[i])]
            assert len(matches) == 1, f"trial {i} = {U[i]} matches {matches}"
            assert i not in matches[0]
            seen[i].add(matches[0])
    # the partners are drawn from all 5 * 4 * 3 ordered triples of the others
    assert all(len(s) == 60 for s in seen)


def test_de_registered_algorithm_never_uses_best2_even_at_gmax():
    settings = make_settings("de", population=6, max_generations=100, CR=1.0)
    assert settings.mutation == "rand1" and get("de").ask is sde._ask
    X, f = _far_best_population(6, 3, seed=11)
    params = settings.params()
    state = _sde_state(X, f, params)
    rand1, best2 = _mutant_candidates(X, settings.F)
    lower, upper = box(3, 200.0)
    rng = np.random.default_rng(1)
    for g in (1, 50, 100):
        for _ in range(100):
            assert not _branches(sde._ask(state, lower, upper, params, g, 100, rng), rand1, best2).any()
