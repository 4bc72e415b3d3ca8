"""Helpers of the coopik.viz tests: stand-in runs, pages read back, headless Chromium."""

from __future__ import annotations

import base64
import json
import os
import re
import select
import shutil
import subprocess
import time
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


class HeadlessChromium:
    """One headless Chromium, driven over its DevTools pipe, that screenshots pages one by one.

    Each page opens in a new tab of the window size, loads, then runs for VIRTUAL_TIME of the
    browser's virtual time (as ``--virtual-time-budget`` lets it) before its screenshot; the
    tab is closed after it. One browser for all of a test process's pages: a browser start
    costs about 1 s of CPU, as much as a small page.
    """

    VIRTUAL_TIME = 4000  # [ms]
    TIMEOUT = 90.0  # [s] per page

    def __init__(self, chromium: str, profile: Path):
        commands, self._to_browser = os.pipe()  # the browser reads its commands from fd 3
        self._from_browser, replies = os.pipe()  # and writes its replies to fd 4

        def on_fds_3_and_4() -> None:
            a, b = os.dup(commands), os.dup(replies)  # a pipe's end may already be fd 3 or 4
            os.dup2(a, 3)
            os.dup2(b, 4)
            os.set_inheritable(3, True)
            os.set_inheritable(4, True)

        cmd = [chromium, *CHROMIUM_FLAGS, f"--user-data-dir={profile}", f"--window-size={WINDOW[0]},{WINDOW[1]}"]
        self.proc = subprocess.Popen(
            [*cmd, "--remote-debugging-pipe", "about:blank"],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            close_fds=False,
            preexec_fn=on_fds_3_and_4,
        )
        os.close(commands)
        os.close(replies)
        self._buffer, self._id, self._events = b"", 0, []

    def _message(self, deadline: float) -> dict:
        while b"\0" not in self._buffer:
            if not select.select([self._from_browser], [], [], max(0.0, deadline - time.monotonic()))[0]:
                raise AssertionError(f"chromium did not answer within {self.TIMEOUT:.0f} s")
            chunk = os.read(self._from_browser, 1 << 16)
            assert chunk, f"chromium closed its DevTools pipe (status {self.proc.poll()})"
            self._buffer += chunk
        message, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(message)

    def _send(self, method: str, params: dict, session: str | None, deadline: float) -> dict:
        self._id += 1
        message = {"id": self._id, "method": method, "params": params} | ({"sessionId": session} if session else {})
        os.write(self._to_browser, json.dumps(message).encode() + b"\0")
        while True:
            reply = self._message(deadline)
            if reply.get("id") == self._id:
                assert "error" not in reply, f"chromium: {method}: {reply['error']}"
                return reply.get("result", {})
            self._events.append(reply)

    def _event(self, method: str, session: str, deadline: float) -> dict:
        while True:
            for i, event in enumerate(self._events):
                if event.get("method") == method and event.get("sessionId") == session:
                    return self._events.pop(i)
            self._events.append(self._message(deadline))

    def screenshot(self, url: str) -> bytes:
        """The PNG of the page at ``url`` in a window of WINDOW's size."""
        deadline = time.monotonic() + self.TIMEOUT
        target = self._send("Target.createTarget", {"url": "about:blank"}, None, deadline)["targetId"]
        session = self._send("Target.attachToTarget", {"targetId": target, "flatten": True}, None, deadline)
        tab = session["sessionId"]
        self._send("Page.enable", {}, tab, deadline)
        size = {"width": WINDOW[0], "height": WINDOW[1], "deviceScaleFactor": 1, "mobile": False}
        self._send("Emulation.setDeviceMetricsOverride", size, tab, deadline)
        self._send("Page.navigate", {"url": url}, tab, deadline)
        self._event("Page.loadEventFired", tab, deadline)
        policy = {"policy": "pauseIfNetworkFetchesPending", "budget": self.VIRTUAL_TIME}
        self._send("Emulation.setVirtualTimePolicy", policy, tab, deadline)
        self._event("Emulation.virtualTimeBudgetExpired", tab, deadline)
        png = self._send("Page.captureScreenshot", {"format": "png"}, tab, deadline)["data"]
        self._send("Target.closeTarget", {"targetId": target}, None, deadline)
        self._events = [e for e in self._events if e.get("sessionId") != tab]
        return base64.b64decode(png)

    def close(self) -> None:
        try:
            self._send("Browser.close", {}, None, time.monotonic() + 10)
        except (AssertionError, OSError):
            pass
        try:
            self.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        os.close(self._to_browser)
        os.close(self._from_browser)


def screenshots(browser: HeadlessChromium, pages: dict[str, Path | str], folder: Path) -> dict[str, np.ndarray]:
    """Render every page headless and return the screenshots as (H, W, 3) arrays (each also saved
    as ``folder/<name>.png``).

    A page is a file, or a URL (a file's URI with a ``#frame=K`` fragment, say).
    """
    from PIL import Image

    shots = {}
    for name, page in pages.items():
        out = folder / f"{name}.png"
        out.write_bytes(browser.screenshot(page.resolve().as_uri() if isinstance(page, Path) else page))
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
