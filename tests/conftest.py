"""Shared fixtures and helpers of the coopik tests.

Loading the youBot pair costs about a second, so test modules ask for it through a
module-scoped fixture (one load per module).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import coopik

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = REPO / "examples" / "tasks"

# Part-1 initial configuration of reconstruction §5.4: [x, y, θ, q1..q5] per youBot.
PART1_X0 = np.array(
    [0.0, 0.0, 0.0, 0.0, math.pi / 2, -math.pi / 2, math.pi / 2, 0.0]
    + [0.0, -0.5, 0.0, 0.0, math.pi / 2, -math.pi / 2, math.pi / 2, 0.0]
)
# The paper's d = (0, 0.5, 0) with p2* = p1* - d, i.e. relative = p2* - p1* = -d (§5.3).
PAPER_RELATIVE = np.array([[0.0, -0.5, 0.0]])


@pytest.fixture(scope="module")
def youbot_pair() -> coopik.CooperativeRobot:
    """The paper's two youBots, loaded once per test module."""
    return coopik.CooperativeRobot.youbots()


@pytest.fixture
def part1_x0() -> np.ndarray:
    return PART1_X0.copy()
