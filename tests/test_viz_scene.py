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
