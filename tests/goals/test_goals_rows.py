"""The rows a run's goals add to the compiled solvers: what decides which drivers compile."""

from __future__ import annotations

import pytest

from coopik.goals import CollisionSettings, Orientation
from coopik.goals.resolved import resolve_goals

UP = Orientation(axis="z", direction=(0.0, 0.0, 1.0))


def test_axis_goals_and_checked_pairs_each_add_their_rows(youbot_pair):
    assert resolve_goals(youbot_pair, [UP, None], False, 1).kernel_rows == (True, False)
    assert resolve_goals(youbot_pair, None, CollisionSettings(), 1).kernel_rows == (False, True)
    assert resolve_goals(youbot_pair, [UP, UP], CollisionSettings(), 1).kernel_rows == (True, True)


def test_collision_avoidance_that_checks_no_pair_adds_no_clearance_row(youbot_pair):
    # every pair disabled: nothing is checked, so the drivers compile without the clearance row
    robot = youbot_pair
    goals = resolve_goals(robot, None, CollisionSettings(), 1)
    names = sorted({link for pair in goals.collision.pairs for link in pair.links})
    every = [(a, b) for i, a in enumerate(names) for b in names[i + 1 :]]
    with pytest.warns(UserWarning, match="nothing checked"):
        nothing = resolve_goals(robot, None, CollisionSettings(disabled=every), 1)
    assert nothing.collision is not None and nothing.collision.arrays.pairs.shape[0] == 0
    assert nothing.kernel_rows == (False, False)
