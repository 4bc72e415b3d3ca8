"""Tests of coopik.viz: HTML export rendered in headless Chromium, the live meshcat server."""

from __future__ import annotations

import base64
import os
import re
import shutil
import subprocess
import types
import urllib.error
import urllib.request
import warnings
from pathlib import Path

import numpy as np
import pytest

import coopik
from coopik import viz
from coopik.exceptions import InputError

CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
WINDOW = (640, 480)


def find_chromium() -> str | None:
    """COOPIK_CHROMIUM, else chromium / chromium-browser / google-chrome on the PATH."""
    names = ("/usr/bin/chromium", "chromium", "chromium-browser", "google-chrome")
    for candidate in (os.environ.get("COOPIK_CHROMIUM"), *names):
        if candidate and (path := shutil.which(candidate)):
            return path
    return None


def require_chromium() -> str:
    """The browser, or a skip; under CI (``CI`` set, as ``.ci/run`` runs) a missing browser fails
    the test instead, so a broken install cannot turn the browser tests green by skipping."""
    chromium = find_chromium()
    if chromium is None:
        message = "no Chromium found (looked for COOPIK_CHROMIUM, /usr/bin/chromium, chromium, google-chrome)"
        if os.environ.get("CI"):
            pytest.fail(message + "; CI must have it (.ci/run installs Debian's chromium)")
        pytest.skip(message)
    return chromium


def smooth_run(robot: coopik.CooperativeRobot, m: int) -> types.SimpleNamespace:
    """A stand-in tracking result: the youBots face each other and sway, bases and arms alike."""
    t = np.linspace(0.0, 2.0 * np.pi, m)[:, None]
    arm = np.array([0.0, 1.1, -1.0, 1.6, 0.0])
    sway = np.array([0.5, 0.35, -0.35, 0.3, 0.8])
    x = np.zeros((m, robot.dof))
    x[:, 0:3] = np.hstack([-0.7 + 0.2 * np.sin(t), 0.15 * np.sin(2 * t), 0.2 * np.sin(t)])
    x[:, 3:8] = arm + np.sin(t) * sway
    x[:, 8:11] = np.hstack([0.7 + 0.2 * np.sin(t), 0.15 * np.sin(2 * t), np.pi - 0.01 - 0.2 * np.sin(t)])
    x[:, 11:16] = arm - np.sin(t) * sway
    x = np.clip(x, robot.lower, robot.upper)
    positions = robot.positions(x)
    # Desired positions a few cm off the reached ones, so that both paths show.
    targets = positions + 0.03 * np.concatenate([np.sin(3 * t), np.cos(3 * t), 0 * t], axis=1)[:, None, :]
    return types.SimpleNamespace(
        x=x, targets=targets, positions=positions, end_effectors=list(robot.end_effectors), robot=lambda: robot
    )


def served_commands(html: str) -> list[dict]:
    """The msgpack commands in meshcat's own static page (``fetch`` of base64 data URLs)."""
    import umsgpack

    blobs = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


def page_commands(html: str) -> list[dict]:
    """The commands of an exported page as stored, shared geometries left as references."""
    import umsgpack

    blobs = re.search(r'<script type="application/json" id="coopik-scene">(.*?)</script>', html, re.S).group(1)
    handlers = {code: (lambda ext: ext.data) for code in range(0x10, 0x19)}
    return [umsgpack.unpackb(base64.b64decode(b), ext_handlers=handlers) for b in re.findall(r'"([^"]+)"', blobs)]


@pytest.fixture(scope="module")
def youbots() -> coopik.CooperativeRobot:
    return coopik.CooperativeRobot.youbots()


TIAGO_EE = ["arm_left_tool_link", "arm_right_tool_link"]
TIAGO_POINTS = 200
TIAGO_FRAME = 50


@pytest.fixture(scope="module")
def tiago() -> coopik.CooperativeRobot:
    return coopik.CooperativeRobot.from_example_robot_data("tiago_dual", TIAGO_EE)


@pytest.fixture(scope="module")
def tiago_visuals(tiago):
    """tiago_dual's visual geometry (Pinocchio loads every mesh: a second or two)."""
    return tiago.visual_model()[1]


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


def screenshots(chromium: str, pages: dict[str, Path], folder: Path) -> dict[str, np.ndarray]:
    """Render every page headless (in parallel) and return the screenshots as (H, W, 3) arrays."""
    from PIL import Image

    procs = {}
    for name, page in pages.items():
        cmd = [
            chromium,
            *CHROMIUM_FLAGS,
            f"--user-data-dir={folder / f'profile-{name}'}",
            f"--window-size={WINDOW[0]},{WINDOW[1]}",
            "--virtual-time-budget=4000",
            f"--screenshot={folder / f'{name}.png'}",
            page.resolve().as_uri(),
        ]
        procs[name] = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    shots = {}
    for name, proc in procs.items():
        try:
            _, err = proc.communicate(timeout=90)
        except subprocess.TimeoutExpired:
            proc.kill()
            _, err = proc.communicate()
        out = folder / f"{name}.png"
        assert out.is_file(), f"chromium wrote no screenshot of {name} (status {proc.returncode}): {err[-2000:]!r}"
        shots[name] = np.asarray(Image.open(out).convert("RGB")).astype(int)
    return shots


def robot_colour_shares(image: np.ndarray) -> tuple[float, float]:
    """Shares of the image in the youBot's orange (1.0, 0.45, 0.0) and in its dark greys, shaded."""
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    orange = (r > 120) & (g > 0.25 * r) & (g < 0.75 * r) & (b < 0.3 * r)
    dark = (image.max(axis=-1) < 80) & (np.ptp(image, axis=-1) < 30)
    return float(orange.mean()), float(dark.mean())


def test_exported_html_renders_robots_at_two_times(youbots, tmp_path):
    chromium = require_chromium()
    run = smooth_run(youbots, 40)
    early = viz.export_html(run, tmp_path / "early.html", start_frame=0)
    late = viz.export_html(run, tmp_path / "late.html", start_frame=10)  # sin(t) = 1: the widest sway
    empty = tmp_path / "empty.html"
    empty.write_text(viz.offline_visualizer().static_html())

    shots = screenshots(chromium, {"early": early, "late": late, "empty": empty}, tmp_path)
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


def test_tiago_dual_export_renders_in_chromium(tiago_page, tmp_path):
    chromium = require_chromium()
    empty = tmp_path / "empty.html"
    empty.write_text(viz.offline_visualizer().static_html())
    shots = screenshots(chromium, {"tiago": tiago_page, "empty": empty}, tmp_path)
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


# ---- the HTML itself -----------------------------------------------------------------------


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


def test_display_meshes_keep_their_place_and_size(tiago_visuals, tmp_path):
    import trimesh

    geom = tiago_visuals
    before = after = 0
    for g in geom.geometryObjects:
        if Path(g.meshPath).suffix != ".stl":
            continue
        original = trimesh.load(g.meshPath, force="mesh", process=False)
        vertices, faces = viz.display_mesh(g.meshPath, g.meshScale)
        scale = np.abs(g.meshScale)
        lo, hi = original.vertices.min(axis=0), original.vertices.max(axis=0)
        for a, b in ((vertices.min(axis=0), lo), (vertices.max(axis=0), hi)):
            assert np.all(np.abs(a - b) * scale <= viz.DISPLAY_MESH_TOLERANCE), g.meshPath
        assert faces.max() < len(vertices)
        before, after = before + len(original.faces), after + len(faces)
    assert after < 0.5 * before, f"{after} triangles left of {before}"

    # A mesh in millimetres (URDF scale 0.001): simplified within 3 mm once scaled, not 3 um.
    ball = trimesh.creation.icosphere(subdivisions=5, radius=50.0)  # 20480 triangles, 2 mm edges
    ball.export(tmp_path / "ball_mm.stl")
    vertices, faces = viz.display_mesh(tmp_path / "ball_mm.stl", [0.001] * 3)
    assert 500 < len(faces) < 0.5 * len(ball.faces)
    assert np.allclose(vertices.min(axis=0), -50.0, atol=3.0) and np.allclose(vertices.max(axis=0), 50.0, atol=3.0)
    radii = np.linalg.norm(vertices, axis=1)
    assert np.all(np.abs(radii - 50.0) < 3.0 * np.sqrt(3))
    assert viz.display_mesh(tmp_path / "missing.stl") is None


MISSING_MESH_URDF = """<?xml version="1.0"?>
<robot name="missing_mesh_arm">
  <link name="base"><visual><geometry><box size="0.2 0.2 0.1"/></geometry></visual></link>
  <link name="upper">
    <visual>
      <origin xyz="0.5 0 0"/>
      <geometry><mesh filename="meshes/does_not_exist.stl" scale="0.001 0.001 0.001"/></geometry>
      <material name="blue"><color rgba="0 0 1 1"/></material>
    </visual>
  </link>
  <link name="tip"><visual><geometry><mesh filename="ball.stl"/></geometry></visual></link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <joint name="tip_mount" type="fixed"><parent link="upper"/><child link="tip"/><origin xyz="1 0 0"/></joint>
</robot>
"""


def test_missing_mesh_file_is_drawn_as_a_grey_box_with_one_warning(tmp_path):
    import trimesh

    trimesh.creation.icosphere(radius=0.05).export(tmp_path / "ball.stl")
    (tmp_path / "arm.urdf").write_text(MISSING_MESH_URDF)
    robot = coopik.CooperativeRobot.from_file(tmp_path / "arm.urdf", ["tip"])
    with pytest.raises(coopik.exceptions.ModelError):
        robot.visual_model()  # the robot's own loader stops at the missing file

    x = np.linspace(-1.0, 1.0, 10)[:, None]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        out = viz.export_html(types.SimpleNamespace(x=x, robot=lambda: robot), tmp_path / "animation.html")
    messages = [str(w.message) for w in caught]
    assert len(messages) == 1 and "meshes/does_not_exist.stl" in messages[0] and "upper" in messages[0], messages

    scene = {c["path"]: c for c in viz.read_scene(out.read_text()) if c["type"] == "set_object"}
    box = scene["/meshcat/coopik/robot/visuals/upper_0"]["object"]
    g = box["geometries"][0]
    assert g["type"] == "BoxGeometry" and g["width"] == g["height"] == g["depth"] == viz.PLACEHOLDER_SIZE
    r, gr, b = (box["materials"][0]["color"] >> s & 0xFF for s in (16, 8, 0))
    assert r == gr == b and 80 < r < 200  # grey, not the visual's blue
    # Where the link is: the visual's origin, half way along the upper arm (shoulder at x = 0).
    commands = viz.read_scene(out.read_text())
    placed = {c["path"]: np.array(c["matrix"]).reshape(4, 4).T for c in commands if c["type"] == "set_transform"}
    assert np.isclose(np.linalg.norm(placed["/meshcat/coopik/robot/visuals/upper_0"][:2, 3]), 0.5)
    # The rest of the robot is drawn as usual.
    assert scene["/meshcat/coopik/robot/visuals/tip_0"]["object"]["geometries"][0]["type"] == "BufferGeometry"
    assert scene["/meshcat/coopik/robot/visuals/base_0"]["object"]["geometries"][0]["type"] == "BoxGeometry"


def test_unreadable_mesh_file_is_drawn_as_a_grey_box_too(tmp_path):
    (tmp_path / "ball.stl").write_bytes(b"\x00not an STL file" * 4)  # Pinocchio's loader fails on it
    (tmp_path / "arm.urdf").write_text(MISSING_MESH_URDF.replace("meshes/does_not_exist.stl", "ball.stl"))
    robot = coopik.CooperativeRobot.from_file(tmp_path / "arm.urdf", ["tip"])
    with pytest.warns(UserWarning, match=r"ball\.stl cannot be loaded \(link tip, upper\)"):
        page = viz.animation_html(robot, np.zeros((3, robot.dof)))
    scene = {c["path"]: c for c in viz.read_scene(page) if c["type"] == "set_object"}
    for name in ("upper_0", "tip_0"):
        assert scene[f"/meshcat/coopik/robot/visuals/{name}"]["object"]["geometries"][0]["type"] == "BoxGeometry"


def test_export_of_200_points_is_small_and_self_contained(youbots, tmp_path):
    run = smooth_run(youbots, 200)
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


def test_animation_html_checks_its_inputs(youbots):
    run = smooth_run(youbots, 5)
    with pytest.raises(InputError, match="shape"):
        viz.animation_html(youbots, run.x[:, :5])
    with pytest.raises(InputError, match="targets"):
        viz.animation_html(youbots, run.x, targets=run.targets[:3])
    with pytest.raises(InputError, match="empty"):
        viz.animation_html(youbots, run.x[:0])
    # A run stopped part way: the whole desired path, the motion of the points solved.
    partial = viz.read_scene(viz.animation_html(youbots, run.x[:3], targets=run.targets))
    desired = next(c for c in partial if c["path"] == "/meshcat/coopik/paths/desired/mm1_tool")
    assert desired["object"]["geometries"][0]["data"]["attributes"]["position"]["array"].size == 5 * 3
    assert all(t["times"].size == 3 for a in partial[-1]["animations"] for t in a["clip"]["tracks"])
    with pytest.raises(InputError, match="start_frame"):
        viz.animation_html(youbots, run.x, start_frame=5)
    with pytest.raises(InputError, match="fps"):
        viz.animation_html(youbots, run.x, fps=0)
    # One configuration: a still scene without an animation.
    still = viz.read_scene(viz.animation_html(youbots, run.x[:1]))
    assert still and all(c["type"] != "set_animation" for c in still)


# ---- the live viewer -----------------------------------------------------------------------


def test_live_server_receives_model_and_animation(youbots):
    run = smooth_run(youbots, 12)
    _, geom = youbots.visual_model()
    with viz.Viewer(youbots) as viewer:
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


def test_viewer_refuses_remote_or_missing_servers(youbots):
    with pytest.raises(InputError, match="127.0.0.1"):
        viz.Viewer(youbots, zmq_url="tcp://192.0.2.1:6000")
