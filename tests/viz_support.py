"""Helpers of the coopik.viz tests: stand-in runs, pages read back, headless Chromium."""

from __future__ import annotations

import base64
import os
import re
import shutil
import subprocess
import types
from pathlib import Path

import numpy as np
import pytest

import coopik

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

TIAGO_EE = ["arm_left_tool_link", "arm_right_tool_link"]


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


def screenshots(chromium: str, pages: dict[str, Path | str], folder: Path) -> dict[str, np.ndarray]:
    """Render every page headless (in parallel) and return the screenshots as (H, W, 3) arrays.

    A page is a file, or a URL (a file's URI with a ``#frame=K`` fragment, say).
    """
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
            page.resolve().as_uri() if isinstance(page, Path) else page,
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


def page_commands(html: str) -> list[dict]:
    """The commands of an exported page as stored, shared geometries left as references."""
    import umsgpack

    blobs = re.search(r'<script type="application/json" id="coopik-scene">(.*?)</script>', html, re.S).group(1)
    handlers = {code: (lambda ext: ext.data) for code in range(0x10, 0x19)}
    return [umsgpack.unpackb(base64.b64decode(b), ext_handlers=handlers) for b in re.findall(r'"([^"]+)"', blobs)]


def served_commands(html: str) -> list[dict]:
    """The msgpack commands in meshcat's own static page (``fetch`` of base64 data URLs)."""
    import umsgpack

    blobs = re.findall(r"data:application/octet-binary;base64,([A-Za-z0-9+/=]+)", html)
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


def tiago_dual() -> coopik.CooperativeRobot:
    """PAL's tiago_dual from example-robot-data, its two tool links as end-effectors."""
    return coopik.CooperativeRobot.from_example_robot_data("tiago_dual", TIAGO_EE)
