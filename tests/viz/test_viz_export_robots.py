"""Tests of the HTML export on robots drawn from COLLADA meshes: baxter, and a panda + UR5 team.

Their meshes are .dae files (baxter's 26 MB of them); each example task is tracked by the CLI
(the HTML and the plots left out), and the run's page is then written as the CLI writes it, timed, measured,
read back and, where Chromium is installed, rendered.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest
from viz_support import WINDOW, page_commands, screenshots

from coopik import cli, viz
from coopik.run.tracking import TrackingResult

TASKS = Path(__file__).resolve().parents[2] / "examples" / "tasks"
MAX_SECONDS = 60.0  # writing the page
MAX_BYTES = 5_000_000


@pytest.fixture(scope="module", params=["baxter_circle", "team_panda_ur5"])
def exported(request, tmp_path_factory) -> tuple[str, Path, float]:
    """(task name, page, seconds to write it) of the example task tracked by ``coopik track``."""
    out = tmp_path_factory.mktemp(request.param)
    code = cli.main(
        ["track", str(TASKS / f"{request.param}.yaml"), "--out", str(out), "--no-html", "--no-plots", "--no-progress"]
    )
    assert code == 0, f"coopik track {request.param}.yaml exited {code}"
    result = TrackingResult.load(out)
    assert result.found.all()
    start = time.perf_counter()
    page = viz.export_html(result, out / "animation.html", progress=False)
    return request.param, page, time.perf_counter() - start


@pytest.mark.slow
def test_collada_robots_export_within_size_and_time(exported):
    name, page, seconds = exported
    size = page.stat().st_size
    assert seconds <= MAX_SECONDS, f"{name}: animation.html took {seconds:.1f} s"
    assert size <= MAX_BYTES, f"{name}: animation.html is {size / 1e6:.2f} MB"
    stored = page_commands(page.read_text())
    geometries = [g for c in stored if c["type"] == "set_object" for g in c["object"]["geometries"]]
    # No mesh file left for three.js to load whole: every robot mesh is an indexed, coloured copy.
    assert not any(g["type"].startswith("_meshfile") for g in geometries)
    meshes = [g for g in geometries if g["type"] == "BufferGeometry" and "index" in g["data"]]
    assert len(meshes) >= 10
    faces = sum(
        len(g["data"]["index"]["array"]) // (2 if g["data"]["index"]["type"] == "Uint16Array" else 4) // 3
        for g in meshes
    )
    assert faces <= viz.DISPLAY_TOTAL_FACES
    # The COLLADA files' own colours (a few of baxter's files have none: the URDF's colour then).
    coloured = sum("color" in g["data"]["attributes"] for g in meshes)
    assert coloured >= 0.8 * len(meshes), f"{name}: {coloured} of {len(meshes)} meshes carry their colours"


@pytest.mark.slow
def test_collada_robots_render_in_chromium(exported, tmp_path, browser, empty_shot):
    name, page, _ = exported
    # Opened at path point 0 (paused there), not playing: a playing page makes the software
    # renderer draw every frame for as long as the page takes to load, 9-25 s of CPU for
    # baxter against 4.5 s paused, and a paused frame shows the same meshes.
    shots = screenshots(browser, {name: f"{page.resolve().as_uri()}#frame=0"}, tmp_path) | {"empty": empty_shot}
    assert shots[name].shape[:2] == (WINDOW[1], WINDOW[0])
    # The robots cover a good part of the picture (the empty scene is a plain gradient).
    drawn = (np.abs(shots[name] - shots["empty"]).max(axis=-1) > 60).mean()
    assert drawn > 0.05, f"{name}: only {drawn:.3f} of the picture differs from an empty scene"
    if name == "baxter_circle":  # baxter's red arms, from its COLLADA materials
        r, g, b = (shots[name][..., i] for i in range(3))
        red = ((r > 100) & (g < 0.4 * r) & (b < 0.4 * r)).mean()
        assert red > 0.01, f"baxter's red covers {red:.4f} of the picture"
