"""Tests of coopik.viz.recording: the offline window keeps what a meshcat server would hold."""

from __future__ import annotations

import numpy as np
import pytest

from coopik import viz
from coopik.exceptions import VizError
from coopik.viz.codec import import_meshcat


def test_recorder_keeps_the_last_object_properties_and_transform_of_each_path():
    g = import_meshcat().geometry
    vis = viz.offline_visualizer()
    assert vis.window.commands() == []
    vis["a/b"].set_object(g.Box([1.0, 1.0, 1.0]))
    vis["a/b"].set_property("visible", False)
    assert [(c["type"], c["path"]) for c in vis.window.commands()] == [
        ("set_object", "/meshcat/a/b"),
        ("set_property", "/meshcat/a/b"),
    ]
    vis["a/b"].set_object(g.Sphere(1.0))  # a new object starts without the old properties
    vis["a/c"].set_transform(np.eye(4))
    vis["z"].set_object(g.Box([1.0, 1.0, 1.0]))
    commands = vis.window.commands()
    assert [(c["type"], c["path"]) for c in commands] == [
        ("set_object", "/meshcat/a/b"),
        ("set_transform", "/meshcat/a/c"),
        ("set_object", "/meshcat/z"),
    ]
    assert commands[0]["object"]["geometries"][0]["type"] == "SphereGeometry"

    vis["a"].delete()  # a whole subtree goes
    assert [c["path"] for c in vis.window.commands()] == ["/meshcat/z"]
    vis.delete()
    assert vis.window.commands() == []


def test_offline_page_reads_back_the_recorded_scene_and_there_is_no_server_to_open():
    g = import_meshcat().geometry
    vis = viz.offline_visualizer()
    vis["box"].set_object(g.Box([0.1, 0.2, 0.3]))
    page = vis.static_html()
    assert "MeshCat.Viewer" in page and "<script src" not in page
    assert 'id="coopik-legend"' not in page  # only a coopik scene shows the legend
    (command,) = viz.read_scene(page)
    geometry = command["object"]["geometries"][0]
    assert command["path"] == "/meshcat/box" and (geometry["width"], geometry["height"]) == (0.1, 0.2)
    with pytest.raises(VizError, match="no server"):
        vis.open()
