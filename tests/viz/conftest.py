"""Fixtures of the coopik.viz tests that more than one module uses."""

from __future__ import annotations

import numpy as np
import pytest
from viz_support import HeadlessChromium, require_chromium, screenshots

from coopik import viz


@pytest.fixture(scope="session")
def browser(tmp_path_factory):
    """One headless Chromium for every page this test process renders (a start costs 1 s of CPU)."""
    chromium = HeadlessChromium(require_chromium(), tmp_path_factory.mktemp("chromium-profile"))
    yield chromium
    chromium.close()


@pytest.fixture(scope="session")
def empty_shot(browser, tmp_path_factory) -> np.ndarray:
    """meshcat's empty scene (its own page, nothing added) as headless Chromium draws it.

    Rendered once per test process: every page a test renders is compared with it. Read-only,
    so that no test can change it for another.
    """
    folder = tmp_path_factory.mktemp("empty_scene")
    page = folder / "empty.html"
    page.write_text(viz.offline_visualizer().static_html())
    shot = screenshots(browser, {"empty": page}, folder)["empty"]
    shot.flags.writeable = False
    return shot
