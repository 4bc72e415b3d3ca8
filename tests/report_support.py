"""Helpers of the coopik.report tests: a stand-in tracking result of the youBot pair."""

from __future__ import annotations

import types

import numpy as np

JOINTS = [
    f"mm{r}_{j}" for r in (1, 2) for j in ("base_x", "base_y", "base_theta", *(f"arm_joint_{i}" for i in range(1, 6)))
]


def fake_result(m: int = 20, rms: float = 1e-4, algorithm: str = "sde", seed: int = 0) -> types.SimpleNamespace:
    """A stand-in tracking result whose position errors have exactly the RMS ``rms`` for both arms."""
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 1.0, m)
    path = np.stack([0.3 + 0.6 * s, 0.15 * np.sin(4 * np.pi * s), np.full(m, 0.35)], axis=1)
    relative = np.array([[0.0, -0.5, 0.0]])
    targets = np.concatenate([path[:, None], path[:, None] + relative[None]], axis=1)
    errors = np.full((m, 2), rms)
    x = np.cumsum(rng.normal(0.0, 0.01, (m, 16)), axis=0)
    return types.SimpleNamespace(
        algorithm=algorithm,
        seed=seed,
        path=path,
        relative=relative,
        targets=targets,
        positions=targets + rng.normal(0.0, rms / 2, targets.shape),
        errors=errors,
        x=x,
        motion=np.abs(rng.normal(0.01, 0.002, m)),
        time=np.abs(rng.normal(0.02, 0.002, m)),
        generations=np.full(m, 400),
        found=np.ones(m, dtype=bool),
        tolerance=1e-4,
        joint_names=list(JOINTS),
        end_effectors=["mm1_tool", "mm2_tool"],
    )


def assert_laid_out(fig, name: str = "") -> None:
    """Nothing of the drawn ``fig`` clipped or crowded: each panel with its tick labels, axis labels
    and title inside the figure and apart from every other panel; every legend and the figure's
    title inside the figure and off every panel."""
    renderer = fig.canvas.get_renderer()
    inside = fig.bbox.padded(1.0)  # [px] a pixel's rounding

    def check_inside(box, what):
        assert inside.x0 <= box.x0 and box.x1 <= inside.x1, f"{name}: {what} runs off the figure sideways: {box}"
        assert inside.y0 <= box.y0 and box.y1 <= inside.y1, f"{name}: {what} runs off the top or bottom: {box}"

    # a panel's box without its legend (a legend may be placed anywhere; it is checked on its own)
    panels = [(ax, ax.get_tightbbox(renderer, bbox_extra_artists=[])) for ax in fig.axes]
    for i, (ax, box) in enumerate(panels):
        what = f"panel {i} ({ax.get_title() or ax.get_ylabel()!r})"
        check_inside(box, what)
        for j, (_, other) in enumerate(panels[i + 1 :], i + 1):
            assert not box.overlaps(other), f"{name}: {what} and panel {j} overlap"
    # an axes' own legend beside its data may sit by the corner of its tick labels' box: off its data
    # area then, and off every other panel with its labels
    owned = [(ax.get_legend(), ax) for ax in fig.axes if ax.get_legend() is not None]
    title = [(fig._suptitle, None)] if fig._suptitle is not None else []
    for artist, owner in [*title, *((legend, None) for legend in fig.legends), *owned]:
        box = artist.get_window_extent(renderer)
        check_inside(box, type(artist).__name__)
        for i, (ax, panel) in enumerate(panels):
            area = ax.get_window_extent(renderer) if ax is owner else panel
            assert not box.overlaps(area), f"{name}: a {type(artist).__name__} is over panel {i}"
