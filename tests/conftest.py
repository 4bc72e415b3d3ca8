"""Shared fixtures of the coopik tests (fixtures only: constants come from ``coopik.paper``).

Loading the youBot pair costs about a second, so test modules ask for it through a
module-scoped fixture (one load per module).
"""

from __future__ import annotations

import pytest

import coopik


@pytest.fixture(scope="module")
def youbot_pair() -> coopik.CooperativeRobot:
    """The paper's two youBots, loaded once per test module."""
    return coopik.CooperativeRobot.youbots()
