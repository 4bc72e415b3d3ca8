"""Tests of coopik.viz.export: the HTML animation, read back and rendered in headless Chromium."""

from __future__ import annotations

import types
from pathlib import Path

import numpy as np
import pytest
from viz_support import (
    WINDOW,
    page_commands,
    robot_colour_shares,
    screenshots,
    smooth_run,
)

from coopik import viz
from coopik.exceptions import InputError

TIAGO_POINTS = 200
TIAGO_FRAME = 50


@pytest.fixture(scope="module")
def tiago_page(tiago, tmp_path_factory) -> Path:
    """tiago_dual's two arms and torso swaying for 200 points, opened paused at frame 50.

    A stand-in for a tracking run (the page does not depend on how the trajectory was found):
    its size is about 0.85 MB of viewer script, 0.7 MB of meshes and 1 MB of animation.
    """
    t = np.linspace(0.0, 2.0 * np.pi, TIAGO_POINTS)[:, None]
    half = 0.5 * (tiago.upper - tiago.lower)
    x = np.clip(tiago.middle + 0.25 * half * np.sin(t + np.arange(tiago.dof)), tiago.lower, tiago.upper)
    positions = tiago.positions(x)
    run = types.SimpleNamespace(x=x, targets=positions, positions=positions, robot=lambda: tiago)
    return viz.export_html(run, tmp_path_factory.mktemp("tiago") / "animation.html", start_frame=TIAGO_FRAME)


# ---- rendering in a real browser -----------------------------------------------------------


def test_exported_html_renders_robots_at_two_times(youbot_pair, tmp_path, browser, empty_shot):
    run = smooth_run(youbot_pair, 40)
    early = viz.export_html(run, tmp_path / "early.html", start_frame=0)
    late = viz.export_html(run, tmp_path / "late.html", start_frame=10)  # sin(t) = 1: the widest sway

    shots = screenshots(browser, {"early": early, "late": late}, tmp_path) | {"empty": empty_shot}
    assert all(s.shape[:2] == (WINDOW[1], WINDOW[0]) for s in shots.values())

    empty_orange, empty_dark = robot_colour_shares(shots["empty"])
    assert empty_orange < 5e-4
    for name in ("early", "late"):
        orange, dark = robot_colour_shares(shots[name])
        assert orange > 2e-3 and orange > 10 * max(empty_orange, 1e-5), f"{name}: robots' orange covers {orange:.4f}"
        assert dark > empty_dark + 5e-3, f"{name}: robots' dark parts cover {dark:.4f} (empty scene {empty_dark:.4f})"

    # The robots have moved between frames 0 and 10: the pictures differ where they are drawn.
    changed = (np.abs(shots["early"] - shots["late"]).max(axis=-1) > 40).mean()
    assert changed > 0.02, f"only {changed:.4f} of the pixels differ between frames 0 and 10"


def test_tiago_dual_export_renders_in_chromium(tiago_page, tmp_path, browser, empty_shot):
    shots = screenshots(browser, {"tiago": tiago_page}, tmp_path) | {"empty": empty_shot}
    empty_orange, empty_dark = robot_colour_shares(shots["empty"])
    orange, dark = robot_colour_shares(shots["tiago"])
    # The base's orange ring and the black arms, drawn from the simplified meshes.
    assert orange > 1e-3 and orange > 10 * max(empty_orange, 1e-5), f"base ring's orange covers {orange:.4f}"
    assert dark > empty_dark + 0.01, f"dark arm links cover {dark:.4f} (empty scene {empty_dark:.4f})"
    # Both arms are drawn, each in its own third of the picture (between the menu bar and the
    # legend; test_animation_keeps_mirrored_meshes_in_place checks the poses exactly).
    image = shots["tiago"][40:440]
    black = (image.max(axis=-1) < 80) & (np.ptp(image, axis=-1) < 30)
    thirds = [float(part.mean()) for part in np.array_split(black, 3, axis=1)]
    assert min(thirds[0], thirds[2]) > 2e-3, f"dark arm pixels in the left, middle, right thirds: {thirds}"


# ---- the page itself -----------------------------------------------------------------------


def test_export_of_200_points_is_small_and_self_contained(youbot_pair, tmp_path):
    run = smooth_run(youbot_pair, 200)
    out = viz.export_html(run, tmp_path / "results")  # a folder: animation.html inside it
    assert out == tmp_path / "results" / "animation.html"
    size = out.stat().st_size
    assert size < 5_000_000, f"animation.html is {size / 1e6:.2f} MB"
    html = out.read_text()
    assert "<script src" not in html and "MeshCat.Viewer" in html

    commands = viz.read_scene(html)
    kinds = [c["type"] for c in commands]
    assert kinds.count("set_animation") == 1 and kinds[-1] == "set_animation"
    # Geometry is sent once; the animation only holds per-frame poses.
    objects = [c["path"] for c in commands if c["type"] == "set_object"]
    assert len(objects) == len(set(objects))
    animation = commands[-1]["animations"]
    tracks = {t["name"] for a in animation for t in a["clip"]["tracks"]}
    assert tracks <= {".position", ".quaternion", ".scale"}
    for a in animation:
        for t in a["clip"]["tracks"]:
            assert t["times"].shape == (200,) and len(t["values"]) == 200 * (4 if t["name"] == ".quaternion" else 3)
            assert np.all(np.isfinite(t["values"]))
    paths = {a["path"] for a in animation}
    assert any(p.endswith("/mm1_base_link_0") for p in paths)  # the master's base moves
    assert "/meshcat/coopik/object/mm2_tool" in paths  # the held bar
    assert {"/meshcat/coopik/targets/mm1_tool", "/meshcat/coopik/targets/mm2_tool"} <= paths


def test_animation_html_checks_its_inputs(youbot_pair):
    run = smooth_run(youbot_pair, 5)
    with pytest.raises(InputError, match="shape"):
        viz.animation_html(youbot_pair, run.x[:, :5])
    with pytest.raises(InputError, match="targets"):
        viz.animation_html(youbot_pair, run.x, targets=run.targets[:3])
    with pytest.raises(InputError, match="empty"):
        viz.animation_html(youbot_pair, run.x[:0])
    # A run stopped part way: the whole desired path, the motion of the points solved.
    partial = viz.read_scene(viz.animation_html(youbot_pair, run.x[:3], targets=run.targets))
    desired = next(c for c in partial if c["path"] == "/meshcat/coopik/paths/desired/mm1_tool")
    assert desired["object"]["geometries"][0]["data"]["attributes"]["position"]["array"].size == 5 * 3
    assert all(t["times"].size == 3 for a in partial[-1]["animations"] for t in a["clip"]["tracks"])
    with pytest.raises(InputError, match="start_frame"):
        viz.animation_html(youbot_pair, run.x, start_frame=5)
    with pytest.raises(InputError, match="fps"):
        viz.animation_html(youbot_pair, run.x, fps=0)
    # One configuration: a still scene without an animation.
    still = viz.read_scene(viz.animation_html(youbot_pair, run.x[:1]))
    assert still and all(c["type"] != "set_animation" for c in still)


def test_tiago_dual_export_sends_each_mesh_once_and_compact(tiago_visuals, tiago_page):
    size = tiago_page.stat().st_size
    assert size <= 5_000_000, f"tiago_dual's animation.html is {size / 1e6:.2f} MB for {TIAGO_POINTS} points"
    html = tiago_page.read_text()
    geom = tiago_visuals
    mesh_files = {g.meshPath for g in geom.geometryObjects if Path(g.meshPath).suffix == ".stl"}
    stored = page_commands(html)
    meshes = [
        g
        for c in stored
        if c["type"] == "set_object"
        for g in c["object"]["geometries"]
        if g["type"] == "BufferGeometry" and "index" in g["data"]
    ]
    shared = [
        g
        for c in stored
        if c["type"] == "set_object" and "/robot/visuals/" in c["path"]
        for g in c["object"]["geometries"]
        if g["type"] == "_coopik_shared_geometry"
    ]
    # tiago_dual: 70 mesh visuals, 21 distinct files (both arms, four casters, 18 finger links...)
    assert len(meshes) == len(mesh_files) and len(meshes) + len(shared) == 70
    for g in meshes:
        assert g["data"]["attributes"]["position"]["type"] == "Float32Array"
        assert g["data"]["index"]["type"] in ("Uint16Array", "Uint32Array")
    kinds = {g["type"] for c in stored if c["type"] == "set_object" for g in c["object"]["geometries"]}
    assert not any(k.startswith("_meshfile") for k in kinds)  # no raw STL file left

    # As the viewer sees it: every mesh visual has its geometry, under a flat-shaded material.
    scene = {c["path"]: c for c in viz.read_scene(html) if c["type"] == "set_object"}
    for g in geom.geometryObjects:
        obj = scene[f"/meshcat/coopik/robot/visuals/{g.name}"]["object"]
        if g.meshPath in mesh_files:
            assert obj["geometries"][0]["type"] == "BufferGeometry"
            assert obj["geometries"][0]["data"]["attributes"]["position"]["array"].dtype == np.float32
            assert obj["materials"][0]["flatShading"] is True


def test_animation_keeps_mirrored_meshes_in_place(tiago_visuals, tiago_page):
    """What three.js shows at a frame (static scale, animated pose) is the static transform.

    meshcat decomposes a transform like three.js, a reflection always on x: the right arm's
    meshes (mirrored by a negative mesh scale) need the rotation of that decomposition.
    """
    import pinocchio as pin

    commands = viz.read_scene(tiago_page.read_text())
    static = {c["path"]: np.array(c["matrix"]).reshape(4, 4).T for c in commands if c["type"] == "set_transform"}
    tracks = {
        (a["path"], t["name"]): np.asarray(t["values"]).reshape(TIAGO_POINTS, -1)[TIAGO_FRAME]
        for a in commands[-1]["animations"]
        for t in a["clip"]["tracks"]
    }
    geom = tiago_visuals
    mirrored = 0
    for g in geom.geometryObjects:
        path = f"/meshcat/coopik/robot/visuals/{g.name}"
        if (path, ".quaternion") not in tracks:
            continue
        M = static[path]
        scale = np.linalg.norm(M[:3, :3], axis=0)
        if np.linalg.det(M[:3, :3]) < 0:  # three.js's Matrix4.decompose
            scale[0] = -scale[0]
            mirrored += 1
        x, y, z, w = (float(c) for c in tracks[path, ".quaternion"])
        shown = np.eye(4)
        shown[:3, :3] = pin.Quaternion(w, x, y, z).toRotationMatrix() @ np.diag(scale)
        shown[:3, 3] = tracks[path, ".position"]
        assert np.allclose(shown, M, atol=1e-5), g.name
    assert mirrored >= 10


def test_export_shows_a_progress_line_on_stderr_unless_asked_not_to(youbot_pair, tmp_path, capsys):
    run = smooth_run(youbot_pair, 5)
    viz.export_html(run, tmp_path / "shown.html")
    err = capsys.readouterr().err
    assert "writing shown.html" in err and "animating 5 frames" in err and "MB" in err
    viz.export_html(run, tmp_path / "quiet.html", progress=False)
    assert capsys.readouterr().err == ""


LONG_POINTS = 1000  # more than viz.MAX_FRAMES: the animation leaves points out
LONG_START = 437  # not one of the evenly spread samples


@pytest.fixture(scope="module")
def long_run(youbot_pair) -> types.SimpleNamespace:
    return smooth_run(youbot_pair, LONG_POINTS)


@pytest.fixture(scope="module")
def long_opened(long_run, tmp_path_factory) -> Path:
    """The long run's page, opened at path point LONG_START (read by one test, rendered by another)."""
    return viz.export_html(
        long_run, tmp_path_factory.mktemp("long") / "opened.html", start_frame=LONG_START, progress=False
    )


def test_long_path_export_opens_at_its_start_point_with_markers_at_the_sampled_points(
    youbot_pair, long_run, long_opened
):
    import re

    run = long_run
    fps = 20.0  # export_html's
    frames = viz.sampled_frames(LONG_POINTS, viz.MAX_FRAMES, keep=LONG_START)
    even = viz.sampled_frames(LONG_POINTS, viz.MAX_FRAMES)
    assert LONG_START not in even and LONG_START in frames and len(frames) == len(even) == viz.MAX_FRAMES
    assert np.all(np.diff(frames) > 0)

    html = long_opened.read_text()
    commands = viz.read_scene(html)
    animation = commands[-1]["animations"]
    tracks = {(a["path"], t["name"]): t for a in animation for t in a["clip"]["tracks"]}
    # The page opens paused at the animation frame that shows point 437 itself.
    shown = int(np.flatnonzero(frames == LONG_START)[0])
    start = float(re.search(r"var start = ([0-9.eE+-]+|null);", html).group(1))
    assert start == pytest.approx(shown / fps)
    # Target spheres: placed at point 437 before the animation plays, and at each sampled
    # point's targets frame by frame (not at the first 300 points').
    for e, name in enumerate(youbot_pair.end_effectors):
        path = f"/meshcat/coopik/targets/{name}"
        static = next(c for c in commands if c["type"] == "set_transform" and c["path"] == path)
        assert np.allclose(np.array(static["matrix"]).reshape(4, 4).T[:3, 3], run.targets[LONG_START, e])
        track = tracks[path, ".position"]
        values = np.asarray(track["values"]).reshape(len(frames), 3)
        assert track["times"].shape == (len(frames),)
        assert np.allclose(values, run.targets[frames, e], atol=1e-6)
        assert np.allclose(values[shown], run.targets[LONG_START, e], atol=1e-6)
    # The held bar at each sampled frame spans the end-effectors' obtained positions.
    bar = np.asarray(tracks["/meshcat/coopik/object/mm2_tool", ".position"]["values"]).reshape(len(frames), 3)
    assert np.allclose(bar, 0.5 * (run.positions[frames, 0] + run.positions[frames, 1]), atol=1e-6)
    # #frame=K in the URL means path point K: the page knows which point each frame shows.
    points = re.search(r"var points = (\[[0-9, ]*\]|null);", html).group(1)
    assert [int(k) for k in points.strip("[]").split(",")] == frames.tolist()


@pytest.mark.slow
def test_frame_in_the_url_opens_a_long_motion_at_that_path_point(long_run, long_opened, tmp_path, browser):
    opened = long_opened  # start_frame=LONG_START
    playing = viz.export_html(long_run, tmp_path / "playing.html", progress=False)
    shots = screenshots(
        browser,
        {
            "opened": opened,
            "url": f"{playing.resolve().as_uri()}#frame={LONG_START}",
            "first": f"{playing.resolve().as_uri()}#frame=0",
        },
        tmp_path,
    )
    # #frame=437 shows what start_frame=437 shows (point 437, not animation frame 437 of 300),
    # and not what point 0 shows.
    same = (np.abs(shots["url"] - shots["opened"]).max(axis=-1) > 40).mean()
    other = (np.abs(shots["first"] - shots["opened"]).max(axis=-1) > 40).mean()
    assert same < 0.002 and other > 0.02, f"pixels differing: {same:.4f} from start_frame, {other:.4f} from point 0"
