"""Tests of coopik.viz.scene: what a coopik scene adds around the robots (legend, camera, floor)."""

from __future__ import annotations

import numpy as np

from coopik import viz


def test_scene_page_has_the_legend_in_the_marker_colours_and_centres_the_scene(youbot_pair):
    x = youbot_pair.middle[None]
    page = viz.animation_html(youbot_pair, x)
    assert 'id="coopik-legend"' in page
    for kind in ("desired", "obtained", "object"):
        assert f"color:#{viz.COLORS[kind]:06x}" in page
    commands = viz.read_scene(page)
    paths = {c["path"] for c in commands if c["type"] == "set_object"}
    assert "/meshcat/coopik/floor" in paths and "/meshcat/coopik/object/mm2_tool" in paths
    # The scene's centre (of the visuals and the end-effector path) goes to the origin, about
    # which meshcat's orbit controls turn.
    placed = {c["path"]: np.array(c["matrix"]).reshape(4, 4).T for c in commands if c["type"] == "set_transform"}
    visuals = [M[:3, 3] for path, M in placed.items() if path.startswith("/meshcat/coopik/robot/visuals/")]
    points = np.concatenate([np.array(visuals), youbot_pair.positions(x)[0]])
    centre = 0.5 * (points.min(axis=0) + points.max(axis=0))
    assert len(visuals) > 10 and np.allclose(placed["/meshcat/coopik"][:3, 3], -centre)


def test_sampled_frames_keep_every_point_up_to_the_cap_then_spread_evenly_from_first_to_last():
    np.testing.assert_array_equal(viz.sampled_frames(200, 500), np.arange(200))
    np.testing.assert_array_equal(viz.sampled_frames(3, None), np.arange(3))
    frames = viz.sampled_frames(20_000, 500)
    assert len(frames) == 500 and frames[0] == 0 and frames[-1] == 19_999
    assert np.all(np.diff(frames) > 0) and np.ptp(np.diff(frames)) <= 1


def test_a_long_motion_animates_at_most_max_frames_frames_and_draws_its_paths_whole(youbot_pair):
    from coopik.viz.recording import offline_visualizer
    from coopik.viz.scene import Scene

    m = 1200
    t = np.linspace(0.0, 1.0, m)[:, None]
    X = youbot_pair.middle[None] + 0.1 * t * np.ones(youbot_pair.dof)[None]
    scene = Scene(youbot_pair, offline_visualizer())
    anim = scene.load_motion(X, None, None, fps=20, max_frames=300)
    lengths = {len(track.frames) for clip in anim.clips.values() for track in clip.tracks.values()}
    assert lengths == {300}
    page = viz.animation_html(youbot_pair, X, max_frames=300)
    drawn = [c for c in viz.read_scene(page) if c["type"] == "set_object" and "/paths/obtained" in c["path"]]
    vertices = {np.asarray(c["object"]["geometries"][0]["data"]["attributes"]["position"]["array"]).size for c in drawn}
    assert vertices == {3 * m}  # one line per end-effector through every point, not the frames shown
