"""Export of a joint trajectory as one self-contained HTML animation (no server needed).

A recording meshcat "window" keeps the scene's commands, and the page inlines meshcat's viewer
script and replays them. Geometry is sent once; the animation only holds per-frame poses (as
Float32Arrays), and each distinct mesh is held once however many links use it: a 200-point
youBot run takes about 1.3 MB, a 200-point tiago_dual run about 2.7 MB (12.5 MB before the
meshes were simplified and shared), baxter and a panda + UR5 team, whose meshes are COLLADA
files, about 2.3 MB each (41.5 and 24 MB when those files went into the page whole). Open a page at path point K with ``animation.html#frame=K``
(paused there; a long motion whose animation leaves points out opens at the one nearest K).
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from coopik.exceptions import InputError, VizError
from coopik.viz.recording import offline_visualizer
from coopik.viz.scene import MAX_FRAMES, Scene, motion_inputs, sampled_frames

if TYPE_CHECKING:
    from coopik.model.robot import CooperativeRobot

__all__ = ["animation_html", "export_html"]


def _check_start(start_frame: int | None, m: int) -> int | None:
    if start_frame is None:
        return None
    k = int(start_frame)
    if not 0 <= k < m:
        raise InputError(f"start_frame must be in [0, {m - 1}], got {start_frame}", name="start_frame")
    return k


def animation_html(
    robot: CooperativeRobot,
    X: np.ndarray,
    targets: np.ndarray | None = None,
    obtained: np.ndarray | None = None,
    fps: float = 20,
    *,
    start_frame: int | None = None,
    loop: bool = True,
    title: str = "coopik animation",
    max_frames: int | None = MAX_FRAMES,
    goals: dict | None = None,
    progress: Callable[[str], None] | None = None,
) -> str:
    """A self-contained HTML page animating a joint trajectory (no server needed).

    Args:
        robot: the robot the trajectory is for.
        X: joint trajectory (M, D), one decision vector per path point.
        targets: desired end-effector positions (M', n_ee, 3) [m], M' >= M (the whole path of
            a run stopped part way), drawn as a green line and spheres; None draws none.
        obtained: end-effector positions reached (M, n_ee, 3) [m]; by default the forward
            kinematics of ``X``.
        fps: animation frames (path points) per second.
        start_frame: open paused at this frame; None plays from the start on load.
        loop: repeat the animation forever (otherwise it plays once).
        title: the page title.
        max_frames: animate at most this many path points, spread evenly from the first to
            the last (None: every point); the paths are drawn whole.
        goals: the run's goals (``TrackingResult.goals``): arrows of the directions asked and
            the tool axes reached, the closest pair's line and the clearance per frame; None
            draws none.
        progress: called with a short note of each step (each mesh file read, the animation,
            the page), for a progress line.

    Returns:
        The HTML text (meshcat's viewer script inlined).

    Raises:
        InputError: arrays of the wrong shape, non-finite values, or a bad ``fps``/``start_frame``.
    """
    X, targets, obtained = motion_inputs(robot, X, targets, obtained, fps)
    start = _check_start(start_frame, len(X))
    step = progress or (lambda note: None)
    vis = offline_visualizer()
    scene = Scene(robot, vis, progress=lambda name: step(f"mesh {name}"))
    step(f"animating {min(len(X), max_frames or len(X))} frames")
    anim = scene.load_motion(X, targets, obtained, fps, start or 0, max_frames, goals)
    step("packing the page")
    if anim is not None:
        # Infinity packs as a msgpack float and becomes JS Infinity: THREE.LoopRepeat forever.
        vis.set_animation(anim, play=start is None, repetitions=math.inf if loop else 1)
    if start is None:
        return vis.window.get_scene(start_time=None, title=title)
    # the start point's animation frame (the same index when no point is left out)
    shown = int(np.searchsorted(sampled_frames(len(X), max_frames, keep=start), start))
    return vis.window.get_scene(start_time=shown / fps, title=title)


def export_html(
    result: Any,
    path: str | os.PathLike,
    *,
    robot: CooperativeRobot | None = None,
    fps: float = 20,
    start_frame: int | None = None,
    loop: bool = True,
    max_frames: int | None = MAX_FRAMES,
    progress: bool = True,
) -> Path:
    """Write a tracking result's animation to one self-contained HTML file.

    Building the page of a robot with many meshes takes seconds (reading and simplifying
    them); ``progress`` shows a line on stderr meanwhile, gone once the file is written.

    Args:
        result: a :class:`~coopik.run.result.TrackingResult` (or anything with ``x`` (M, D),
            ``targets`` (M, n_ee, 3), ``positions`` (M, n_ee, 3) and ``robot()``; its
            ``goals``, if any, are drawn too).
        path: the ``.html`` file to write, or a folder (made if missing) to write
            ``animation.html`` in.
        robot: the robot, if not ``result.robot()``.
        fps: path points per second.
        start_frame: open paused at this frame (None: play on load).
        loop: repeat the animation forever.
        max_frames: animate at most this many path points (None: every point).
        progress: show the progress line.

    Returns:
        The path written.

    Raises:
        InputError: the result's arrays do not match the robot.
        VizError: the file cannot be written.
    """
    if robot is None:
        if not callable(getattr(result, "robot", None)):
            raise InputError("the result does not know its robot (no robot() method): pass robot=...", name="robot")
        robot = result.robot()
    if getattr(result, "x", None) is None:
        raise InputError("the result has no joint trajectory x (M, D)", name="result")
    from tqdm.auto import tqdm

    out = Path(path)
    if out.is_dir() or out.suffix.lower() not in (".html", ".htm"):
        out = out / "animation.html"
    with tqdm(
        desc=f"writing {out.name}",
        bar_format="{desc} [{elapsed}]",
        file=sys.stderr,
        disable=not progress,
        leave=False,
    ) as bar:

        def note(text: str) -> None:
            bar.set_description_str(f"writing {out.name}: {text}")

        html = animation_html(
            robot,
            result.x,
            getattr(result, "targets", None),
            getattr(result, "positions", None),
            fps,
            start_frame=start_frame,
            loop=loop,
            max_frames=max_frames,
            goals=getattr(result, "goals", None),
            progress=note,
        )
        note(f"{len(html) / 1e6:.1f} MB")
        try:
            out.parent.mkdir(parents=True, exist_ok=True)
            out.write_text(html, encoding="utf-8")
        except OSError as err:
            raise VizError(f"cannot write {out}: {err}") from None
    return out
