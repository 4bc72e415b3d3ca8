"""Fixtures of the coopik.viz tests that more than one module uses."""

from __future__ import annotations

import numpy as np
import pytest
from viz_support import require_chromium, screenshots

from coopik import viz


@pytest.fixture(scope="session")
def empty_shot(tmp_path_factory) -> np.ndarray:
    """meshcat's empty scene (its own page, nothing added) as headless Chromium draws it.

    Rendered once per test process: every page a test renders is compared with it, and a
    browser start costs about 1.7 s of CPU. Read-only, so that no test can change it for another.
    """
    chromium = require_chromium()
    folder = tmp_path_factory.mktemp("empty_scene")
    page = folder / "empty.html"
    page.write_text(viz.offline_visualizer().static_html())
    shot = screenshots(chromium, {"empty": page}, folder)["empty"]
    shot.flags.writeable = False
    return shot
