"""The live viewer: a browser tab on a meshcat server, fed point by point or as one animation.

:class:`Viewer` talks to a meshcat server on 127.0.0.1 (started here, or an existing one):
:meth:`Viewer.show`, :meth:`Viewer.add_point` while a path is solved, :meth:`Viewer.animate`
(meshcat's play / pause / scrub controls) and :func:`play_live` for a saved run. It keeps a
recording of what it sent, so :meth:`Viewer.static_html` works without the server.
"""

from __future__ import annotations

import contextlib
import io
import math
import time
import webbrowser
from typing import TYPE_CHECKING, Any

import numpy as np

from coopik.exceptions import VizError
from coopik.viz.codec import import_meshcat
from coopik.viz.recording import SceneRecorder
from coopik.viz.scene import Scene, as_points, motion_inputs
from coopik.viz.server import SERVER_REPLY_TIMEOUT, MeshcatServer, check_local, probe

if TYPE_CHECKING:
    import meshcat

    from coopik.model.robot import CooperativeRobot

__all__ = ["Viewer", "play_live"]


class _TeeWindow:
    """Sends to a live meshcat window and keeps a recording of the scene alongside."""

    def __init__(self, live: Any, recorder: SceneRecorder):
        self.live = live
        self.recorder = recorder

    def send(self, command: Any) -> None:
        self.live.send(command)
        self.recorder.send(command)

    def get_scene(self) -> str:
        return self.recorder.get_scene()

    def __getattr__(self, name: str) -> Any:  # web_url, open, wait, get_image, zmq_socket
        return getattr(self.live, name)


class Viewer:
    """A live meshcat view of a robot, in a browser tab served from 127.0.0.1.

    Example::

        with coopik.viz.Viewer(robot) as viewer:
            print("open", viewer.url)
            viewer.show_paths(targets)
            for x in solutions:
                viewer.add_point(x)

    Args:
        robot: the robot to draw.
        zmq_url: an existing meshcat server's zmq URL (``tcp://127.0.0.1:6000``); None starts
            a server here (stopped by :meth:`close` or at exit).
        open: open the page in the default web browser.

    Raises:
        VizError: the server cannot be started or reached.
        InputError: ``zmq_url`` is not on 127.0.0.1.
    """

    def __init__(self, robot: CooperativeRobot, *, zmq_url: str | None = None, open: bool = False):
        import zmq

        meshcat = import_meshcat()
        ViewerWindow = meshcat.visualizer.ViewerWindow

        self.robot = robot
        self._server: MeshcatServer | None = None
        if zmq_url is None:
            self._server = MeshcatServer()
            zmq_url = self._server.zmq_url
        else:
            check_local(zmq_url)
            probe(zmq_url)
        try:
            with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints the URL; we expose .url
                self._live = ViewerWindow(zmq_url=zmq_url, start_server=False, server_args=[])
        except Exception as err:
            self.close()
            raise VizError(f"cannot reach the meshcat server at {zmq_url}: {err}") from None
        # A dead server would otherwise block every call forever.
        self._live.zmq_socket.setsockopt(zmq.RCVTIMEO, int(SERVER_REPLY_TIMEOUT * 1000))
        self._recorder = SceneRecorder()
        self._vis = meshcat.Visualizer(window=_TeeWindow(self._live, self._recorder))
        self._vis.delete()  # a reused server may hold an older scene
        self._scene = Scene(robot, self._vis)
        self._desired: list[np.ndarray] = []
        self._obtained: list[np.ndarray] = []
        self._last_x: np.ndarray | None = None
        self._animated = False
        self._closed = False
        if open:
            webbrowser.open(self.url, new=2)

    # -- information

    @property
    def url(self) -> str:
        """The page to open in a browser (http://127.0.0.1:PORT/static/)."""
        return self._live.web_url

    @property
    def zmq_url(self) -> str:
        """The server's zmq URL, to connect another :class:`Viewer` to the same tab."""
        return self._live.zmq_url

    @property
    def meshcat(self) -> meshcat.Visualizer:
        """The underlying meshcat visualizer, to draw anything else into the scene."""
        return self._vis

    def static_html(self, start_frame: int | None = None) -> str:
        """The current scene (and animation, if any) as a self-contained page, paused at path point ``start_frame``."""
        start = None
        anim = self._recorder.animation
        if start_frame is not None and anim is not None and anim["animations"]:
            points = self._recorder.points  # a long motion's animation leaves points out
            k = int(start_frame) if points is None else int(np.abs(np.asarray(points) - int(start_frame)).argmin())
            start = k / anim["animations"][0]["clip"]["fps"]
        return self._recorder.get_scene(start_time=start)

    def server_html(self) -> str:
        """The scene as the meshcat server holds it (meshcat's own static HTML)."""
        return self._live.get_scene()

    # -- drawing

    def _frame(self, path: np.ndarray | None, force: bool) -> None:
        """Frame the camera on the robots at the last configuration shown and on ``path``."""
        x = self.robot.middle if self._last_x is None else self._last_x
        path = self.robot.positions(x) if path is None else path
        self._scene.frame_camera(self._scene.placements(x[None]), path, force=force)

    def _stop_animation(self) -> None:
        # A loaded animation keeps driving the robots in the browser; poses sent point by
        # point would flicker against it.
        if self._animated:
            self._vis.set_animation(import_meshcat().animation.Animation(), play=False)
            self._animated = False

    def show(self, x: np.ndarray) -> None:
        """Put the robots at configuration ``x`` (D,), with the object bar between the grippers."""
        x = self.robot.check_population(x, "x")[0]
        self._stop_animation()
        self._last_x = x
        self._scene.show(x)
        self._scene.place_markers(None, self.robot.positions(x)[0])
        if not self._scene.camera_framed:
            self._frame(None, force=False)

    def show_paths(self, targets: np.ndarray, obtained: np.ndarray | None = None) -> None:
        """Draw the desired paths (M, n_ee, 3) [m] and, optionally, the obtained ones."""
        targets = as_points(targets, self.robot.n_ee, "targets")
        obtained = None if obtained is None else as_points(obtained, self.robot.n_ee, "obtained")
        self._desired = list(targets)
        self._obtained = [] if obtained is None else list(obtained)
        self._scene.draw_paths("desired", targets)
        self._scene.draw_paths("obtained", obtained)
        self._scene.place_markers(targets[0], None)
        self._stop_animation()
        self._frame(targets if obtained is None else np.concatenate([targets, obtained]), force=True)

    def add_point(self, x: np.ndarray, target: np.ndarray | None = None) -> None:
        """Show a newly solved configuration and extend the obtained paths by its end-effectors.

        Args:
            x: the solution (D,).
            target: the desired end-effector positions (n_ee, 3) [m] for this point; moves the
                target spheres there, and extends the desired paths if :meth:`show_paths` was
                not given them up front.
        """
        x = self.robot.check_population(x, "x")[0]
        self.show(x)
        self._obtained.append(self.robot.positions(x)[0])
        self._scene.draw_paths("obtained", np.asarray(self._obtained))
        if target is not None:
            target = as_points(np.asarray(target, dtype=float)[None], self.robot.n_ee, "target")[0]
            self._scene.place_markers(target, None)
            if len(self._desired) < len(self._obtained):
                self._desired.append(target)
                self._scene.draw_paths("desired", np.asarray(self._desired))

    def clear_paths(self) -> None:
        """Remove the drawn paths (the robots and markers stay)."""
        self._desired, self._obtained = [], []
        self._scene.clear_paths()

    def animate(
        self,
        X: np.ndarray,
        targets: np.ndarray | None = None,
        obtained: np.ndarray | None = None,
        fps: float = 20,
        *,
        play: bool = True,
        loop: bool = False,
        goals: dict | None = None,
    ) -> None:
        """Send a joint trajectory (M, D) as a meshcat animation (play / pause / scrub controls).

        Args:
            X: joint trajectory (M, D).
            targets: desired end-effector positions (M, n_ee, 3) [m].
            obtained: reached positions (M, n_ee, 3) [m]; by default FK of ``X``.
            fps: path points per second.
            play: start playing at once.
            loop: repeat forever.
            goals: the run's goals (``TrackingResult.goals``): orientation arrows and the
                closest pair's line, per frame (:mod:`~coopik.viz.goal_markers`).
        """
        X, targets, obtained = motion_inputs(self.robot, X, targets, obtained, fps)
        self._desired = [] if targets is None else list(targets)
        self._obtained = list(self.robot.positions(X) if obtained is None else obtained)
        anim = self._scene.load_motion(X, targets, obtained, fps, goals=goals)
        self._last_x = X[0]
        if anim is not None:
            self._vis.set_animation(anim, play=play, repetitions=math.inf if loop else 1)
            self._animated = True

    def close(self) -> None:
        """Disconnect, and stop the server if this viewer started it."""
        if getattr(self, "_closed", False):
            return
        self._closed = True
        live = getattr(self, "_live", None)
        if live is not None:
            live.zmq_socket.close(linger=0)
        if self._server is not None:
            self._server.close()

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"Viewer(url={self.url!r})"


def play_live(
    viewer: Viewer,
    result_or_X: Any,
    *,
    targets: np.ndarray | None = None,
    fps: float = 20,
    stream: bool = False,
    loop: bool = False,
) -> None:
    """Replay a saved run (or a joint trajectory) in a live viewer.

    Args:
        viewer: the live viewer.
        result_or_X: a tracking result (``x``, ``targets``, ``positions``, ``goals``) or an
            (M, D) array.
        targets: desired positions (M, n_ee, 3) when ``result_or_X`` is an array.
        fps: path points per second.
        stream: send the points one by one, in real time, as :meth:`Viewer.add_point` does
            while solving (returns when done); otherwise send one meshcat animation with
            play / pause / scrub controls (returns at once).
        loop: repeat the animation forever (animation mode only).
    """
    if hasattr(result_or_X, "x"):
        X = result_or_X.x
        targets = getattr(result_or_X, "targets", None) if targets is None else targets
        obtained = getattr(result_or_X, "positions", None)
        goals = getattr(result_or_X, "goals", None)
    else:
        X, obtained, goals = result_or_X, None, None
    X, targets, obtained = motion_inputs(viewer.robot, X, targets, obtained, fps)
    if not stream:
        viewer.animate(X, targets, obtained, fps, play=True, loop=loop, goals=goals)
        return
    viewer.clear_paths()
    if targets is not None:
        viewer.show_paths(targets)
    period = 1.0 / fps
    next_time = time.monotonic()
    for i, x in enumerate(X):
        viewer.add_point(x, None if targets is None else targets[i])
        next_time += period
        time.sleep(max(0.0, next_time - time.monotonic()))
