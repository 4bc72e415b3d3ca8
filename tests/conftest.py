"""Shared fixtures of the coopik tests (fixtures only: constants come from ``coopik.paper``).

Loading the youBot pair costs about a second, so test modules ask for it through a
module-scoped fixture (one load per module).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest
from tracking_support import SIX, M, solved_run

import coopik

# The suite starts some 200 interpreters and forks of one (the xdist workers, the CLI and docs
# subprocesses, test_imports' children), each importing coopik and most test modules: let them
# share the bytecode the first one compiles even where the environment turns writing it off
# (PYTHONDONTWRITEBYTECODE, as on CI's machines), in the __pycache__ folders git ignores. Set
# here, before pytest-xdist starts its workers, which inherit it. On a fresh clone this took
# test_imports.py from 17.0 s to 12.0 s of CPU, and a worker's collection from 6.1 s to 4.1 s.
os.environ.pop("PYTHONDONTWRITEBYTECODE", None)
sys.dont_write_bytecode = False


@pytest.fixture(scope="module")
def youbot_pair() -> coopik.CooperativeRobot:
    """The paper's two youBots, loaded once per test module."""
    return coopik.CooperativeRobot.youbots()


@pytest.fixture(scope="module")
def free_heading_pair() -> coopik.CooperativeRobot:
    """The two youBots with their bases' heading unbounded (the xacro's ``base_heading:=continuous``)."""
    return coopik.CooperativeRobot.youbots(xacro_args={"base_heading": "continuous"})


@pytest.fixture(scope="module")
def youbot_collision(youbot_pair):
    """The pair's collision model with its shipped SRDF's pairs disabled, built once per module."""
    from coopik.model.collision import CollisionModel
    from coopik.model.shipped import shipped_srdf

    return CollisionModel(youbot_pair, srdf=shipped_srdf(youbot_pair))


@pytest.fixture(scope="module")
def tiago() -> coopik.CooperativeRobot:
    """PAL's tiago_dual from example-robot-data, loaded once per test module."""
    from viz_support import tiago_dual

    return tiago_dual()


@pytest.fixture(scope="session")
def tiago_visuals():
    """tiago_dual's visual geometry, loaded once per test process (Pinocchio loads every mesh: 0.7 s).

    Read-only: two modules compare their pages and display meshes with it.
    """
    from viz_support import tiago_dual

    return tiago_dual().visual_model()[1]


@pytest.fixture(scope="module")
def tracked(youbot_pair, tmp_path_factory):
    """An uninterrupted run of the first M = 10 circle points, written to disk as it goes."""
    return solved_run(youbot_pair, tmp_path_factory, M)


@pytest.fixture(scope="module")
def tracked6(youbot_pair, tmp_path_factory):
    """An uninterrupted 6-point run, written to disk."""
    return solved_run(youbot_pair, tmp_path_factory, SIX)


# The modules that take longest, longest first (seconds of CPU in one run of the whole suite on
# the 2-core machine: 23, 22, 16, 15, 11, 11, 10, 10, 9, 8, 8, 7). pytest-xdist hands each
# module whole to a worker (--dist loadfile), in the order of the collection here
# (--no-loadscope-reorder in pyproject.toml; by default it starts with the modules that have the
# most tests, which left test_study_dask.py and test_imports.py, two tests each, to the end: the
# other worker idled for the last 14 s). Long modules first, the many short ones after them,
# fill both workers to the end. A module not listed keeps its collection order.
LONG_MODULES = (
    "test_docs.py",
    "cli/test_bad_input.py",
    "study/test_study_dask.py",
    "report/test_report.py",
    "viz/test_viz_export_robots.py",
    "_core/test_numba_cache.py",
    "viz/test_viz_export.py",
    "test_imports.py",
    "study/test_study.py",
    "cli/test_export.py",
    "cli/test_cli.py",
    "model/test_team.py",
)


def pytest_collection_modifyitems(config, items):
    tests = Path(__file__).parent
    rank = {name: i for i, name in enumerate(LONG_MODULES)}

    def module_rank(item) -> int:
        try:
            return rank.get(item.path.relative_to(tests).as_posix(), len(rank))
        except ValueError:  # outside tests/
            return len(rank)

    items.sort(key=module_rank)  # stable: each module's tests keep their order
