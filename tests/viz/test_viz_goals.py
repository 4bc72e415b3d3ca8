"""Tests of coopik.viz.goal_markers: a run's orientation targets and clearance drawn over its motion."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from viz_support import served_commands, smooth_run

from coopik import viz
from coopik.goals import resolve_goals
from coopik.viz.goal_markers import ARROWS, goal_frames

M = 12
GOALS = "/meshcat/coopik/goals"


@pytest.fixture(scope="module")
def run(youbot_pair):
    """A stand-in run with two axis goals (mm1's z, mm2's x); mm2's base closes in on mm1's side.

    The bases' gap opens from 0 to 6 cm, so the first frames miss the 2 cm clearance asked.
    """
    run = smooth_run(youbot_pair, M)
    run.x[:, 8:11] = run.x[:, 0:3]
    run.x[:, 9] += 0.38 + np.linspace(0.0, 0.06, M)  # a base is 0.38 m wide
    run.positions = youbot_pair.positions(run.x)
    run.targets = run.positions + 0.01
    rng = np.random.default_rng(4)
    directions = rng.normal(size=(M, 2, 3))
    directions /= np.linalg.norm(directions, axis=-1, keepdims=True)
    asked = 0.02
    run.goals = {
        "orientation": None,  # as summary() has it; the viewer draws from the resolved fields
        "collision": {"clearance": asked, "srdf": None, "disabled": []},
        "frames": [0, 1],
        "axes": [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]],
        "directions": directions.tolist(),
    }
    return run


def _animation(page: str) -> dict[tuple[str, str], np.ndarray]:
    """Each animated (path, property)'s values, one row per frame."""
    command = next(c for c in viz.read_scene(page) if c["type"] == "set_animation")
    out = {}
    for a in command["animations"]:
        for t in a["clip"]["tracks"]:
            values = np.asarray(t["values"], dtype=float)
            out[a["path"], t["name"]] = values.reshape(len(t["times"]), -1)
    return out


def _y_axis(quaternions: np.ndarray) -> np.ndarray:
    """Where each quaternion (x, y, z, w) turns the y axis."""
    return np.array([pin.Quaternion(q[3], q[0], q[1], q[2]).toRotationMatrix()[:, 1] for q in quaternions])


def test_a_run_without_goals_draws_no_goal_markers(youbot_pair, run):
    page = viz.animation_html(youbot_pair, run.x, run.targets, run.positions)
    paths = {c.get("path", "") for c in viz.read_scene(page)}
    assert not any(p.startswith(GOALS) for p in paths)
    assert 'id="coopik-note"' not in page and "direction asked" not in page
    assert all(not p.startswith(GOALS) for p, _ in _animation(page))


def test_the_arrows_follow_the_directions_asked_and_the_tool_axes_reached(youbot_pair, run):
    page = viz.animation_html(youbot_pair, run.x, run.targets, run.positions, goals=run.goals)
    objects = {c["path"] for c in viz.read_scene(page) if c["type"] == "set_object"}
    names = ["mm1_tool_z0", "mm2_tool_x1"]
    for kind in ARROWS:
        for name in names:
            assert {f"{GOALS}/{kind}/{name}/shaft", f"{GOALS}/{kind}/{name}/tip"} <= objects
    tracks = _animation(page)
    positions, rotations = youbot_pair.placements(run.x)
    axes = np.array(run.goals["axes"])
    directions = np.array(run.goals["directions"])
    for g, (e, name) in enumerate(zip(run.goals["frames"], names)):
        asked = f"{GOALS}/direction/{name}"
        np.testing.assert_allclose(tracks[asked, ".position"], run.targets[:, e], atol=1e-5)
        np.testing.assert_allclose(_y_axis(tracks[asked, ".quaternion"]), directions[:, g], atol=1e-5)
        reached = f"{GOALS}/tool/{name}"
        np.testing.assert_allclose(tracks[reached, ".position"], positions[:, e], atol=1e-5)
        np.testing.assert_allclose(_y_axis(tracks[reached, ".quaternion"]), rotations[:, e] @ axes[g], atol=1e-5)
    assert "direction asked" in page and "tool axis" in page


def test_the_clearance_line_joins_the_closest_points_bright_where_below_the_clearance_asked(youbot_pair, run):
    page = viz.animation_html(youbot_pair, run.x, run.targets, run.positions, goals=run.goals)
    tracks = _animation(page)
    model = resolve_goals(youbot_pair, None, run.goals["collision"]).collision
    clearance, _, points = model.closest_points(run.x)
    below = clearance < run.goals["collision"]["clearance"]
    assert below.any() and not below.all()
    for kind, shown in (("kept", ~below), ("below", below)):
        line = f"{GOALS}/clearance/{kind}/line"
        np.testing.assert_allclose(tracks[line, ".position"], points.mean(axis=1), atol=1e-5)
        length = tracks[line, ".scale"][:, 1]
        np.testing.assert_allclose(
            length[shown], np.linalg.norm(points[shown, 1] - points[shown, 0], axis=1), atol=1e-5
        )
        assert np.all(length[~shown] < 1e-5)  # the other state's line is hidden
        for end in (0, 1):
            np.testing.assert_allclose(
                tracks[f"{GOALS}/clearance/{kind}/{end}", ".position"], points[:, end], atol=1e-5
            )
    # the clearance per frame rides along, and the run's least one sits in the legend
    assert 'id="coopik-note"' in page
    assert f"clearance {1000 * clearance[3]:.1f} mm" in page
    assert f"least clearance {1000 * clearance.min():.1f} mm" in page


def test_a_page_opened_at_a_frame_places_the_markers_there(youbot_pair, run):
    page = viz.animation_html(youbot_pair, run.x, run.targets, run.positions, start_frame=5, goals=run.goals)
    placed = {
        c["path"]: np.array(c["matrix"]).reshape(4, 4).T for c in viz.read_scene(page) if c["type"] == "set_transform"
    }
    positions, rotations = youbot_pair.placements(run.x[5:6])
    T = placed[f"{GOALS}/tool/mm2_tool_x1"]
    np.testing.assert_allclose(T[:3, 3], positions[0, 1], atol=1e-9)
    np.testing.assert_allclose(T[:3, 1], rotations[0, 1][:, 0], atol=1e-9)


def test_goal_frames_without_axis_goals_hold_only_the_clearance(youbot_pair, run):
    goals = {**run.goals, "frames": [], "axes": [], "directions": [[] for _ in range(M)]}
    goal = goal_frames(youbot_pair, goals, run.x, run.targets, np.arange(M))
    assert goal.names == [] and goal.angles.shape == (M, 0) and goal.clearance.shape == (M,)
    assert goal_frames(youbot_pair, {**goals, "collision": None}, run.x, run.targets, np.arange(M)) is None
    assert goal_frames(youbot_pair, None, run.x, run.targets, np.arange(M)) is None


def test_export_html_and_the_live_viewer_draw_a_results_goals(youbot_pair, run, tmp_path):
    page = viz.export_html(run, tmp_path / "animation.html").read_text(encoding="utf-8")
    assert any(a.startswith(f"{GOALS}/tool/") for a, _ in _animation(page))
    with viz.Viewer(youbot_pair) as viewer:
        viz.play_live(viewer, run, fps=10)
        served = served_commands(viewer.server_html())
        animated = {a["path"] for c in served if c["type"] == "set_animation" for a in c["animations"]}
        assert f"{GOALS}/clearance/below/line" in animated and f"{GOALS}/direction/mm1_tool_z0" in animated
