"""Tests of coopik.viz.viewer: a live meshcat server fed by a Viewer, and the servers it refuses."""

from __future__ import annotations

import urllib.error
import urllib.request

import pytest
from viz_support import served_commands, smooth_run

from coopik import viz
from coopik.exceptions import InputError


def test_live_server_receives_model_and_animation(youbot_pair):
    run = smooth_run(youbot_pair, 12)
    _, geom = youbot_pair.visual_model()
    with viz.Viewer(youbot_pair) as viewer:
        assert viewer.url.startswith("http://127.0.0.1:")
        assert viewer.zmq_url.startswith("tcp://127.0.0.1:")
        assert b"MeshCat" in urllib.request.urlopen(viewer.url, timeout=10).read()

        viewer.show_paths(run.targets)
        for x, target in zip(run.x[:3], run.targets[:3]):
            viewer.add_point(x, target)
        viewer.animate(run.x, run.targets, fps=10, play=False)

        served = served_commands(viewer.server_html())
        paths = {c["path"] for c in served}
        for g in geom.geometryObjects:
            assert f"/meshcat/coopik/robot/visuals/{g.name}" in paths
        assert "/meshcat/coopik/paths/desired/mm1_tool" in paths
        assert "/meshcat/coopik/paths/obtained/mm2_tool" in paths
        animations = [c for c in served if c["type"] == "set_animation"]
        assert len(animations) == 1
        animated = {a["path"] for a in animations[0]["animations"]}
        assert "/meshcat/coopik/robot/visuals/mm2_arm_link_3_0" in animated

        # The viewer's own recording of the same scene makes a page that works offline.
        assert viz.read_scene(viewer.static_html(start_frame=4))[-1]["type"] == "set_animation"
        url = viewer.url

    # The server this viewer started is gone with it.
    with pytest.raises((urllib.error.URLError, ConnectionError, OSError)):
        urllib.request.urlopen(url, timeout=2)


def test_viewer_refuses_a_server_off_this_machine(youbot_pair):
    with pytest.raises(InputError, match="127.0.0.1"):
        viz.Viewer(youbot_pair, zmq_url="tcp://192.0.2.1:6000")
