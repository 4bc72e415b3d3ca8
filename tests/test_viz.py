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


@pytest.fixture(scope="module")
def youbots() -> coopik.CooperativeRobot:
    return coopik.CooperativeRobot.youbots()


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
    chromium = find_chromium()
    if chromium is None:
        pytest.skip("no Chromium found (looked for COOPIK_CHROMIUM, /usr/bin/chromium, chromium, google-chrome)")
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


# ---- the HTML itself -----------------------------------------------------------------------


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
