"""``coopik track`` says when it will compile, with the time the last compile of the same run took."""

from __future__ import annotations

from types import SimpleNamespace

import numba
import pytest

from coopik._core import numba_cache
from coopik.cli import track as step
from coopik.solvers import make_solver_settings


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    """An empty numba cache folder, and a warm-up that records its calls instead of compiling (none are made)."""
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path))
    calls = []
    monkeypatch.setattr(
        "coopik.run.checks.warm_up", lambda robot, algorithm, goals=None, rescue=True: calls.append((algorithm, rescue))
    )
    return calls


def _job(algorithm: str, collision=None):
    return SimpleNamespace(
        algorithm=algorithm,
        settings=make_solver_settings(algorithm),
        goals={"orientation": None, "collision": collision},
        robot=None,
    )


def test_a_cold_run_says_it_compiles_with_the_default_then_the_recorded_time(cache_dir, capsys, monkeypatch):
    monkeypatch.setattr(numba_cache, "indexed", lambda dispatchers: False)  # the drivers are not cached
    job = _job("hybrid")
    compiling = step._compile_first(job)
    # the note only: track_path's warm-up compiles the loop with the run's goal rows next, and
    # hybrid's global search compiles at the first miss, if one comes
    assert compiling is not None and cache_dir == []
    expected = step._FIRST_COMPILE["local"]
    assert (
        capsys.readouterr().out
        == f"compiling the solver's kernels once (about {expected:.0f} s; cached afterwards)...\n"
    )
    step._compiled(job, (compiling[0] - 73.0, True))  # as if the compile had taken 73 s
    assert numba_cache.compile_record("hybrid") == pytest.approx(73.0, abs=0.2)
    # still not cached (say, the cache was cleared): the next run says so again, with the record
    step._compile_first(job)
    assert "(about 73 s; cached afterwards)" in capsys.readouterr().out


def test_a_cached_run_says_nothing_and_compiles_nothing_before_the_bar(cache_dir, capsys, monkeypatch):
    monkeypatch.setattr(numba_cache, "indexed", lambda dispatchers: True)
    numba_cache.remember_compile("lm", None)
    assert step._compile_first(_job("lm")) is None
    assert capsys.readouterr().out == "" and cache_dir == []
    # the same solver with a clearance row: another specialisation, not compiled yet
    assert step._compile_first(_job("lm", collision=object())) is not None
    assert "compiling the solver's kernels once" in capsys.readouterr().out


def test_the_compile_key_counts_the_clearance_rows_collision_turns_on_by_default(youbot_pair):
    job = _job("hybrid")
    job.robot = youbot_pair  # has collision geometry: avoidance is on unless the task says false
    assert step._compile_key(job) == "hybrid+collision"
    job.goals = {"orientation": None, "collision": False}
    assert step._compile_key(job) == "hybrid"
    job.robot, job.algorithm = youbot_pair, "sde"  # the paper's algorithms keep it off
    job.goals = {"orientation": None, "collision": None}
    assert step._compile_key(job) == "sde"


def test_a_population_algorithm_whose_driver_is_cached_says_nothing_unless_goals_specialise_it(
    cache_dir, capsys, monkeypatch
):
    monkeypatch.setattr(numba_cache, "indexed", lambda dispatchers: True)
    assert step._compile_first(_job("sde")) is None  # never recorded: its driver has no goal rows
    assert capsys.readouterr().out == "" and cache_dir == []
    # with collision avoidance asked for, the same driver compiles again for the goals' kernel
    assert step._compile_first(_job("sde", collision=object())) is not None
    assert "compiling the solver's kernels once" in capsys.readouterr().out


def test_new_goal_rows_on_cached_drivers_are_estimated_and_timed_apart_from_a_whole_compile(
    cache_dir, capsys, monkeypatch
):
    monkeypatch.setattr(numba_cache, "indexed", lambda dispatchers: True)
    job = _job("lm", collision=object())
    compiling = step._compile_first(job)
    rows = step._FIRST_COMPILE["rows"]
    assert f"(about {rows:.0f} s; cached afterwards)" in capsys.readouterr().out
    step._compiled(job, (compiling[0] - 12.0, False))  # the rows took 12 s
    assert numba_cache.compile_record("lm+collision:rows") == pytest.approx(12.0, abs=0.2)
    assert numba_cache.compile_record("lm+collision") is None  # not a whole compile's time
    assert step._compile_first(job) is None  # recorded: compiled
