"""Shared fixtures of the coopik tests (fixtures only: constants come from ``coopik.paper``).

Loading the youBot pair costs about a second, so test modules ask for it through a
module-scoped fixture (one load per module).
"""

from __future__ import annotations

import os
import sys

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


@pytest.fixture(scope="module")
def tiago_visuals(tiago):
    """tiago_dual's visual geometry (Pinocchio loads every mesh: a second or two)."""
    return tiago.visual_model()[1]


@pytest.fixture(scope="module")
def tracked(youbot_pair, tmp_path_factory):
    """An uninterrupted run of the first M = 10 circle points, written to disk as it goes."""
    return solved_run(youbot_pair, tmp_path_factory, M)


@pytest.fixture(scope="module")
def tracked6(youbot_pair, tmp_path_factory):
    """An uninterrupted 6-point run, written to disk."""
    return solved_run(youbot_pair, tmp_path_factory, SIX)
