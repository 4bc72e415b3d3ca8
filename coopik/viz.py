"""Meshcat views of cooperative mobile manipulators: a live browser tab and HTML exports.

The scene holds the robots (their URDF visuals, placed by Pinocchio's
:class:`~pinocchio.visualize.MeshcatVisualizer`), the desired path of every end-effector
(green line), the path obtained by the solver (blue line), the current targets (green
spheres) and the held object, drawn as a bar from the master end-effector to each other one.

Two ways to look at it:

* :class:`Viewer` talks to a meshcat server on 127.0.0.1 (started here, or an existing one)
  for a live view: :meth:`Viewer.show`, :meth:`Viewer.add_point` while a path is solved,
  :meth:`Viewer.animate` (meshcat's play / pause / scrub controls) and :func:`play_live`.
* :func:`animation_html` and :func:`export_html` build one self-contained ``animation.html``
  with no server at all: a recording meshcat "window" keeps the scene's commands, and the page
  inlines meshcat's viewer script and replays them. Geometry is sent once; the animation only
  holds per-frame poses (as Float32Arrays), so a 200-point youBot run takes about 1.3 MB.

The robots' triangle-mesh files (STL, OBJ, PLY) are drawn from a copy simplified for display
(vertex clustering within :data:`DISPLAY_MESH_TOLERANCE`; the IK never uses it), sent as
Float32 vertices and Uint16/Uint32 faces, and an exported page holds each distinct mesh once
however many links use it: a 200-point tiago_dual run takes about 2.6 MB instead of 12.5 MB.
A mesh file that cannot be found or read is drawn as a small grey box, with a warning naming it.

Open an exported page at a given frame with ``animation.html#frame=K`` (paused there).
"""

from __future__ import annotations

import atexit
import base64
import contextlib
import hashlib
import html as html_lib
import io
import json
import math
import os
import queue
import re
import subprocess
import sys
import tempfile
import threading
import time
import urllib.parse
import warnings
import webbrowser
from collections.abc import Sequence
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .exceptions import InputError, ModelError, VizError

if TYPE_CHECKING:  # imported lazily at run time: meshcat pulls in zmq, IPython and Pillow
    import meshcat

    from .robot import CooperativeRobot

__all__ = [
    "Viewer",
    "VizError",
    "animation_html",
    "export_html",
    "offline_visualizer",
    "play_live",
    "read_scene",
    "COLORS",
]

#: Colours of the scene's markers (hex RGB). The robots keep their URDF colours.
COLORS = {
    "desired": 0x1B9E3E,  # desired end-effector paths and the target spheres
    "obtained": 0x1F5FD1,  # paths the end-effectors actually followed
    "object": 0x8E44AD,  # the held object (bars between end-effectors)
    "floor": 0xB4B4B4,  # the floor grid
}

ROOT = "coopik"
ROBOT_NODE = f"{ROOT}/robot"
PATHS_NODE = f"{ROOT}/paths"
TARGETS_NODE = f"{ROOT}/targets"
OBJECT_NODE = f"{ROOT}/object"
CAMERA_OBJECT_NODE = "/Cameras/default/rotated/<object>"
FLOOR_NODE = f"{ROOT}/floor"

FLOOR_SPACING = 0.25  # [m] between floor grid lines
TARGET_RADIUS = 0.025  # [m] big enough to see at room scale, small next to a gripper
BAR_RADIUS = 0.012  # [m]
CAMERA_FOV = 75.0  # [deg] vertical field of view of meshcat's default camera
CAMERA_ELEVATION = 32.0  # [deg] above the horizon: the floor shows without flattening the arms
SERVER_START_TIMEOUT = 20.0  # [s]
SERVER_REPLY_TIMEOUT = 60.0  # [s] a whole scene with meshes can take a few seconds

# Per-frame tracks below this change are dropped: the static transform already holds them.
_STATIC_TOLERANCE = 1e-9


# ---- offline recording ---------------------------------------------------------------------


def _meshcat() -> Any:
    """meshcat, imported quietly: its server module installs a pyzmq event loop that pyzmq
    reports as deprecated, on every import, in every program that shows a robot.
    """
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*zmq.eventloop.ioloop is deprecated.*")
        import meshcat
        import meshcat.animation
        import meshcat.geometry
        import meshcat.visualizer
    return meshcat


@lru_cache(maxsize=1)
def _viewer_script() -> str:
    """Meshcat's bundled viewer (three.js and friends), read once per process."""
    meshcat = _meshcat()
    path = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
    if not path.is_file():
        raise VizError(f"meshcat's viewer script is missing: {path} (reinstall meshcat)")
    return path.read_text(encoding="utf-8")


def _path_key(path: str) -> tuple[str, ...]:
    return tuple(p for p in path.split("/") if p)


class _Node:
    __slots__ = ("object", "properties", "transform")

    def __init__(self) -> None:
        self.object: dict | None = None
        self.properties: dict[str, dict] = {}
        self.transform: dict | None = None


class _SceneRecorder:
    """A meshcat "window" that keeps the scene instead of sending it to a server.

    It mirrors what meshcat's server stores (the last object, properties and transform of
    every path, and the last animation), so the page it builds shows the same scene a browser
    connected to a server would. ``meshcat.Visualizer(window=_SceneRecorder())`` is a complete
    visualizer whose :meth:`static_html` works offline.
    """

    web_url = None

    def __init__(self) -> None:
        self.nodes: dict[tuple[str, ...], _Node] = {}
        self.animation: dict | None = None
        self.legend = False  # set by a coopik scene drawn into it

    def send(self, command: Any) -> None:
        data = command.lower()
        kind = data["type"]
        key = _path_key(data.get("path", ""))
        if kind == "set_animation":
            self.animation = data
        elif kind == "delete":
            if not key:
                self.nodes.clear()
                self.animation = None
            else:
                for k in [k for k in self.nodes if k[: len(key)] == key]:
                    del self.nodes[k]
        else:
            node = self.nodes.setdefault(key, _Node())
            if kind == "set_object":
                node.object = data
                node.properties = {}  # as meshcat's server does: a new object starts afresh
            elif kind == "set_property":
                node.properties[data["property"]] = data
            elif kind == "set_transform":
                node.transform = data

    def commands(self) -> list[dict]:
        """The scene as an ordered command list: objects, properties, transforms, animation."""
        out: list[dict] = []
        for node in self.nodes.values():
            if node.object is not None:
                out.append(node.object)
            out.extend(node.properties.values())
            if node.transform is not None:
                out.append(node.transform)
        if self.animation is not None:
            out.append(self.animation)
        return out

    def node_names(self) -> list[str]:
        """Every path in the scene, ``/``-joined."""
        return ["/" + "/".join(k) for k in self.nodes]

    def get_scene(self, start_time: float | None = None, title: str = "meshcat") -> str:
        """The page showing the scene, paused at ``start_time`` [s] of the animation if given."""
        return _page(self.commands(), start_time=start_time, title=title, legend=self.legend)

    def open(self) -> _SceneRecorder:
        raise VizError("an offline visualizer has no server to open; write static_html() to a file instead")

    def wait(self) -> str:
        return "offline"


# msgpack extension codes that meshcat's decoder (msgpack-lite) turns into JS typed arrays.
_FLOAT32_EXT = 0x17
_UINT16_EXT = 0x14
_UINT32_EXT = 0x16
_TYPED_ARRAYS = {
    0x12: np.uint8,
    _UINT16_EXT: np.uint16,
    0x15: np.int32,
    _UINT32_EXT: np.uint32,
    _FLOAT32_EXT: np.float32,
}

# A geometry that an earlier command of the page already holds: {"uuid", "type", "geometry"}
# (the earlier geometry's uuid), expanded by the page before meshcat sees the command.
_SHARED_GEOMETRY = "_coopik_shared_geometry"
_SHARE_MIN_BYTES = 1024  # primitives (a few numbers) are not worth a reference


def _compact_animation(command: dict) -> dict:
    """Meshcat's animation command with each track's keys as two Float32Arrays.

    meshcat lowers a track to one ``{time, value}`` map per frame; three.js also parses a
    track given as flat ``times`` and ``values`` arrays, which pack about 3x smaller and an
    order of magnitude faster. Single precision is far finer than a pixel here.
    """
    import umsgpack

    animations = []
    for animation in command["animations"]:
        clip = animation["clip"]
        tracks = []
        for track in clip["tracks"]:
            times = np.array([k["time"] for k in track["keys"]], dtype=np.float32)
            values = np.array([k["value"] for k in track["keys"]], dtype=np.float32).ravel()
            tracks.append(
                {
                    "name": track["name"],
                    "type": track["type"],
                    "times": umsgpack.Ext(_FLOAT32_EXT, times.tobytes()),
                    "values": umsgpack.Ext(_FLOAT32_EXT, values.tobytes()),
                }
            )
        animations.append({"path": animation["path"], "clip": {**clip, "tracks": tracks}})
    return {**command, "animations": animations}


def _share_geometries(commands: Sequence[dict]) -> list[dict]:
    """``commands`` with each geometry that an earlier ``set_object`` holds replaced by a reference.

    A robot's left and right arms, its four wheels, its fingers... use the same mesh file, drawn
    at different places: the page carries its vertices once. The recorder's commands are left
    as they are (the copies are shallow, only the ``geometries`` lists are new).
    """
    import umsgpack

    seen: dict[bytes, str] = {}
    out = []
    for command in commands:
        obj = command.get("object") if command.get("type") == "set_object" else None
        geometries = obj.get("geometries") if isinstance(obj, dict) else None
        if not geometries:
            out.append(command)
            continue
        shared = []
        for geometry in geometries:
            body = umsgpack.packb({k: v for k, v in geometry.items() if k != "uuid"})
            if len(body) < _SHARE_MIN_BYTES:
                shared.append(geometry)
                continue
            key = hashlib.sha256(body).digest()
            if key in seen:
                shared.append({"uuid": geometry["uuid"], "type": _SHARED_GEOMETRY, "geometry": seen[key]})
            else:
                seen[key] = geometry["uuid"]
                shared.append(geometry)
        out.append({**command, "object": {**obj, "geometries": shared}})
    return out


def _expand_shared(commands: list[dict]) -> list[dict]:
    """The inverse of :func:`_share_geometries` (what the page does before meshcat sees them)."""
    by_uuid: dict[str, dict] = {}
    for command in commands:
        obj = command.get("object") if command.get("type") == "set_object" else None
        if not isinstance(obj, dict):
            continue
        geometries = obj.get("geometries") or []
        for i, geometry in enumerate(geometries):
            if geometry.get("type") == _SHARED_GEOMETRY:
                geometries[i] = {**by_uuid[geometry["geometry"]], "uuid": geometry["uuid"]}
            else:
                by_uuid[geometry["uuid"]] = geometry
    return commands


def _pack(command: dict) -> str:
    import umsgpack

    if command.get("type") == "set_animation":
        command = _compact_animation(command)
    return base64.b64encode(umsgpack.packb(command)).decode("ascii")


_LEGEND = """<div id="coopik-legend">
<span style="color:#1b9e3e">&#9644;</span> desired path &nbsp;
<span style="color:#1f5fd1">&#9644;</span> obtained path &nbsp;
<span style="color:#1b9e3e">&#9679;</span> targets &nbsp;
<span style="color:#8e44ad">&#9644;</span> held object
</div>"""


_SCENE_ID = "coopik-scene"


def _page(commands: Sequence[dict], *, start_time: float | None, title: str, legend: bool = True) -> str:
    """One HTML page replaying ``commands`` in meshcat's inlined viewer.

    The commands are decoded and run synchronously, in order (meshcat's own export goes
    through ``fetch`` of data URLs, whose promises may settle out of order), then the
    animation is paused at ``start_time`` if one is given, or at ``#frame=K`` from the URL.
    """
    blobs = ",\n".join(json.dumps(_pack(c)) for c in _share_geometries(commands))  # base64: nothing to escape
    start = "null" if start_time is None else repr(float(start_time))
    fps = next((a["clip"]["fps"] for c in commands if c["type"] == "set_animation" for a in c["animations"]), 0)
    return f"""<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{html_lib.escape(title)}</title>
<style>
body {{ margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#coopik-legend {{ position: fixed; left: 8px; bottom: 8px; padding: 4px 8px; font: 12px sans-serif;
  color: #333; background: rgba(255, 255, 255, 0.75); border-radius: 4px; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
{_LEGEND if legend else ""}
<script type="application/json" id="{_SCENE_ID}">
[
{blobs}
]
</script>
<script>
{_viewer_script()}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {{
  // A geometry sent once serves every object that refers to it by uuid.
  var geometries = {{}};
  var handle = viewer.handle_command.bind(viewer);
  viewer.handle_command = function (cmd) {{
    if (cmd.type === "set_object" && cmd.object && cmd.object.geometries) {{
      cmd.object.geometries = cmd.object.geometries.map(function (g) {{
        if (g.type === "{_SHARED_GEOMETRY}") return Object.assign({{}}, geometries[g.geometry], {{uuid: g.uuid}});
        geometries[g.uuid] = g;
        return g;
      }});
    }}
    handle(cmd);
  }};
  var commands = JSON.parse(document.getElementById("{_SCENE_ID}").textContent);
  for (var i = 0; i < commands.length; i++) {{
    var s = atob(commands[i]);
    var bytes = new Uint8Array(s.length);
    for (var j = 0; j < s.length; j++) bytes[j] = s.charCodeAt(j);
    viewer.handle_command_bytearray(bytes);
  }}
  var start = {start};
  var fps = {fps};
  var match = /(?:^|[#&?])frame=(\\d+)/.exec(window.location.hash + "&" + window.location.search.slice(1));
  if (match && fps > 0) start = parseInt(match[1], 10) / fps;
  var animator = viewer.animator;
  if (start !== null && animator.actions.length > 0) {{
    // Actions only apply once played: play, seek, then pause, so the scrubber works from here.
    animator.play();
    animator.seek(Math.min(start, animator.duration));
    animator.pause();
    animator.display_progress(Math.min(start, animator.duration));
  }}
}})();
</script>
</body>
</html>
"""


def read_scene(page: str) -> list[dict]:
    """The meshcat commands a page from :func:`animation_html` replays, in order.

    Handy to check what an exported file holds without a browser. Typed arrays (vertices,
    faces, animation ``times`` and ``values``) come back as numpy arrays. A mesh the page holds
    once for several objects comes back in each of their commands, as the viewer sees it.

    Raises:
        InputError: ``page`` is not such a page.
    """
    import umsgpack

    match = re.search(f'<script type="application/json" id="{_SCENE_ID}">(.*?)</script>', page, re.S)
    if match is None:
        raise InputError("not a coopik animation page (no embedded scene)")
    handlers = {code: (lambda ext, t=dtype: np.frombuffer(ext.data, dtype=t)) for code, dtype in _TYPED_ARRAYS.items()}
    commands = [umsgpack.unpackb(base64.b64decode(b), ext_handlers=handlers) for b in json.loads(match.group(1))]
    return _expand_shared(commands)


def offline_visualizer() -> meshcat.Visualizer:
    """A meshcat :class:`~meshcat.Visualizer` that needs no server.

    Everything drawn into it is recorded; its ``static_html()`` returns a self-contained page
    (meshcat's viewer script inlined) that opens from disk.
    """
    return _meshcat().Visualizer(window=_SceneRecorder())


# ---- the scene -----------------------------------------------------------------------------


def _as_points(value: Any, n_ee: int, name: str, m: int | None = None) -> np.ndarray:
    """``value`` as an (M, n_ee, 3) float array, or an :class:`InputError`."""
    a = np.asarray(value, dtype=float)
    if a.ndim == 2 and n_ee == 1 and a.shape[1] == 3:
        a = a[:, None, :]
    if a.ndim != 3 or a.shape[1:] != (n_ee, 3):
        raise InputError(f"{name} must have shape (M, {n_ee}, 3) for {n_ee} end-effector(s), got {a.shape}")
    if m is not None and a.shape[0] != m:
        raise InputError(f"{name} has {a.shape[0]} points but the joint trajectory has {m}")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} has NaN or infinite entries")
    return a


def _bar_pose(p: np.ndarray, q: np.ndarray) -> tuple[list[float], list[float], list[float]]:
    """Position, quaternion (x, y, z, w) and scale of a unit cylinder spanning p -> q.

    meshcat's cylinder lies along its local y axis (three.js convention).
    """
    import pinocchio as pin

    d = q - p
    length = float(np.linalg.norm(d))
    if length < 1e-9:
        quat = [0.0, 0.0, 0.0, 1.0]
    else:
        rot = pin.Quaternion.FromTwoVectors(np.array([0.0, 1.0, 0.0]), d / length)
        quat = [float(c) for c in rot.coeffs()]
    mid = 0.5 * (p + q)
    return [float(c) for c in mid], quat, [1.0, max(length, 1e-6), 1.0]


def _view_azimuth(centroids: np.ndarray, path: np.ndarray) -> float:
    """The camera's azimuth [rad] that spreads the robots and the paths across the picture.

    Scores every azimuth by how much of the robots' separations and of each end-effector's
    path extent (``path`` is (P, n_ee, 3)) lies along the picture's horizontal axis, takes the
    worse of the two (both should show). It prefers a camera in front of the robots (on the
    side their end-effectors reach out to), so that the arms do not hide the paths, and among
    equals one on the -y side (meshcat's usual front view).
    """
    azimuths = np.radians(np.arange(0.0, 360.0, 5.0))
    across = np.stack([-np.sin(azimuths), np.cos(azimuths)], axis=1)  # the picture's horizontal
    scores = []
    gaps = np.array([a[:2] - b[:2] for i, a in enumerate(centroids) for b in centroids[i + 1 :]]).reshape(-1, 2)
    gaps = gaps[np.linalg.norm(gaps, axis=1) > 1e-3]
    if len(gaps):
        scores.append(np.abs(gaps @ across.T).sum(axis=0) / np.linalg.norm(gaps, axis=1).sum())
    extent = np.ptp(path[..., :2] @ across.T, axis=0).mean(axis=0) if len(path) else np.zeros(len(azimuths))
    if extent.max() > 1e-6:
        scores.append(extent / extent.max())
    score = np.min(scores, axis=0) if scores else np.zeros(len(azimuths))
    score -= 0.05 * np.sin(azimuths)
    if len(path) and len(centroids):
        front = path[..., :2].reshape(-1, 2).mean(axis=0) - centroids[:, :2].mean(axis=0)
        if np.linalg.norm(front) > 0.1:  # [m] robots reaching out, not standing around the path
            score += 0.3 * np.cos(azimuths - math.atan2(front[1], front[0]))
    return float(azimuths[np.argmax(score)])


def _pose_matrix(position: Sequence[float], quat: Sequence[float], scale: Sequence[float]) -> np.ndarray:
    import pinocchio as pin

    x, y, z, w = quat
    T = np.eye(4)
    T[:3, :3] = pin.Quaternion(w, x, y, z).toRotationMatrix() @ np.diag(scale)
    T[:3, 3] = position
    return T


# ---- robot meshes for display --------------------------------------------------------------

#: [m] Largest displacement of a mesh vertex by the display simplification (per axis, after
#: the URDF's mesh scale): a 1.5 m robot drawn 1000 px high moves by at most 2 px.
DISPLAY_MESH_TOLERANCE = 0.003
#: A mesh still above this many triangles at :data:`DISPLAY_MESH_TOLERANCE` is simplified
#: further (scanned or CAD meshes of a million triangles would otherwise stay huge).
DISPLAY_MESH_MAX_FACES = 20_000
PLACEHOLDER_SIZE = 0.05  # [m] edge of the grey box drawn for a mesh file that cannot be read
PLACEHOLDER_RGBA = (0.55, 0.55, 0.55, 1.0)
# Formats drawn from a simplified copy (trimesh reads them); others (.dae, with its own
# materials) go to meshcat as the file, as Pinocchio sends them.
_SIMPLIFIED_FORMATS = (".stl", ".obj", ".ply")


def _weld(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One vertex per distinct position (an STL file repeats each corner for every triangle)."""
    unique, inverse = np.unique(vertices, axis=0, return_inverse=True)
    return unique, inverse.reshape(-1)[faces]


def _cluster(vertices: np.ndarray, faces: np.ndarray, cell: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertex clustering: the vertices in each ``cell`` (3,) box of a grid merge into one.

    Each cluster's vertex is the point nearest (least squares) to the planes of the triangles
    around it, weighted by their areas, and drawn to the cluster's mean where those planes
    leave it free (Lindstrom's "out-of-core simplification"): flat faces stay flat and edges
    sharp, where the plain mean would fold them. It stays inside its cell, so it moves by
    less than a cell along every axis, and the bounding box by less than a cell as well.
    Triangles that collapse (two corners in one cell) and repeated ones go, unused vertices too.
    """
    lo = vertices.min(axis=0)
    keys = np.floor((vertices - lo) / cell).astype(np.int64)
    unique_keys, cluster = np.unique(keys, axis=0, return_inverse=True)
    cluster = cluster.reshape(-1)
    n = len(unique_keys)
    counts = np.bincount(cluster, minlength=n)
    mean = np.stack([np.bincount(cluster, weights=vertices[:, i], minlength=n) for i in range(3)], axis=1)
    mean /= counts[:, None]
    # Area-weighted quadrics of the triangles' planes, summed over the clusters of their corners.
    corners = vertices[faces]
    normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    area = np.linalg.norm(normal, axis=1)
    unit = np.divide(normal, area[:, None], out=np.zeros_like(normal), where=area[:, None] > 0)
    offset = -np.einsum("ij,ij->i", unit, corners[:, 0])
    at = cluster[faces].reshape(-1)
    w = np.repeat(area, 3)
    nn = np.repeat(unit[:, :, None] * unit[:, None, :], 3, axis=0).reshape(-1, 9)
    nd = np.repeat(unit * offset[:, None], 3, axis=0)
    A = np.stack([np.bincount(at, weights=w * nn[:, i], minlength=n) for i in range(9)], axis=1).reshape(n, 3, 3)
    b = np.stack([np.bincount(at, weights=w * nd[:, i], minlength=n) for i in range(3)], axis=1)
    # min sum w (n.x + d)^2 + lam |x - mean|^2, lam small next to the quadric's own scale
    lam = 1e-3 * np.trace(A, axis1=1, axis2=2) + 1e-30
    merged = np.linalg.solve(A + lam[:, None, None] * np.eye(3), (lam[:, None] * mean - b)[:, :, None])[:, :, 0]
    cell_lo = lo + unique_keys * cell
    merged = np.clip(merged, cell_lo, cell_lo + cell)
    merged = np.where(np.isfinite(merged), merged, mean)
    f = cluster[faces]
    f = f[(f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])]
    _, first = np.unique(np.sort(f, axis=1), axis=0, return_index=True)
    f = f[np.sort(first)]
    used, f = np.unique(f, return_inverse=True)
    return merged[used], f.reshape(-1, 3)


def simplify_mesh(
    vertices: np.ndarray,
    faces: np.ndarray,
    tolerance: float | Sequence[float] = DISPLAY_MESH_TOLERANCE,
    max_faces: int = DISPLAY_MESH_MAX_FACES,
) -> tuple[np.ndarray, np.ndarray]:
    """A triangle mesh simplified for display, within ``tolerance`` of the original.

    Args:
        vertices: (N, 3) positions (a triangle soup is welded first).
        faces: (M, 3) vertex indices.
        tolerance: largest vertex displacement along each axis, in the vertices' units (a
            number, or one per axis); small parts move by at most 2 % of their size.
        max_faces: coarsen further (by steps of 1.5) while more triangles than this remain.

    Returns:
        ``(vertices (N', 3) float32, faces (M', 3) int64)``.
    """
    v = np.asarray(vertices, dtype=float).reshape(-1, 3)
    f = np.asarray(faces, dtype=np.int64).reshape(-1, 3)
    if len(v) == 0 or len(f) == 0:
        return v.astype(np.float32), f
    v, f = _weld(v, f)
    extent = np.ptp(v, axis=0)
    cell = np.minimum(np.broadcast_to(np.asarray(tolerance, dtype=float), (3,)), 0.02 * float(np.linalg.norm(extent)))
    if not np.all(cell > 0):
        return v.astype(np.float32), f
    out = _cluster(v, f, cell)
    while len(out[1]) > max_faces:
        cell = cell * 1.5
        out = _cluster(v, f, cell)
    return out[0].astype(np.float32), out[1]


@lru_cache(maxsize=256)
def _simplified_file(
    path: str, stamp: tuple[int, int], tolerance: tuple[float, float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """The simplified mesh of a file (cached per file version, ``stamp``: mtime and size)."""
    import trimesh

    mesh = trimesh.load(path, force="mesh", process=False)
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise ValueError("no triangles")
    vertices, faces = simplify_mesh(np.asarray(mesh.vertices), np.asarray(mesh.faces), tolerance)
    vertices.setflags(write=False)
    faces.setflags(write=False)
    return vertices, faces


def display_mesh(
    path: str | os.PathLike, scale: Sequence[float] = (1.0, 1.0, 1.0)
) -> tuple[np.ndarray, np.ndarray] | None:
    """The display copy of a mesh file: ``(vertices (N, 3) float32, faces (M, 3))``, unscaled.

    ``scale`` is the URDF's mesh scale (the viewer applies it): the simplification stays within
    :data:`DISPLAY_MESH_TOLERANCE` metres once scaled. None for a format drawn as the file
    (``.dae``) or a file trimesh cannot read.
    """
    path = os.fspath(path)
    if Path(path).suffix.lower() not in _SIMPLIFIED_FORMATS:
        return None
    try:
        st = os.stat(path)
        scale = np.abs(np.asarray(scale, dtype=float).reshape(3))
        tolerance = tuple(float(DISPLAY_MESH_TOLERANCE / s) if s > 0 else DISPLAY_MESH_TOLERANCE for s in scale)
        return _simplified_file(path, (st.st_mtime_ns, st.st_size), tolerance)
    except Exception:  # noqa: BLE001 - Pinocchio's own loader gets its chance
        return None


@lru_cache(maxsize=1)
def _mesh_geometry_class() -> type:
    """Meshcat's geometry of an indexed mesh: Float32 positions, Uint16 (or Uint32) faces.

    No normals are sent: the material is flat-shaded (the look of the STL files, one normal
    per triangle), three.js working them out on the GPU.
    """
    import umsgpack

    mg = _meshcat().geometry

    class IndexedMeshGeometry(mg.Geometry):
        def __init__(self, vertices: np.ndarray, faces: np.ndarray):
            super().__init__()
            self.small = len(vertices) <= np.iinfo(np.uint16).max
            self.vertices = np.ascontiguousarray(vertices, dtype=np.float32).reshape(-1, 3)
            self.faces = np.ascontiguousarray(faces, dtype=np.uint16 if self.small else np.uint32).reshape(-1, 3)

        def lower(self, object_data: Any) -> dict:
            return {
                "uuid": self.uuid,
                "type": "BufferGeometry",
                "data": {
                    "attributes": {
                        "position": {
                            "itemSize": 3,
                            "type": "Float32Array",
                            "array": umsgpack.Ext(_FLOAT32_EXT, self.vertices.tobytes()),
                            "normalized": False,
                        }
                    },
                    "index": {
                        "itemSize": 1,
                        "type": "Uint16Array" if self.small else "Uint32Array",
                        "array": umsgpack.Ext(_UINT16_EXT if self.small else _UINT32_EXT, self.faces.tobytes()),
                        "normalized": False,
                    },
                },
            }

    return IndexedMeshGeometry


def _material(geometry_object: Any, color: Sequence[float] | None = None) -> Any:
    """The Phong material Pinocchio's visualizer gives a geometry (URDF colour), flat-shaded."""
    import pinocchio as pin

    mg = _meshcat().geometry

    def hex_color(rgba: Sequence[float]) -> int:
        return int(rgba[0] * 255) * 256**2 + int(rgba[1] * 255) * 256 + int(rgba[2] * 255)

    rgba = geometry_object.meshColor if color is None else color
    material = mg.MeshPhongMaterial(flatShading=True)
    material.color = hex_color(rgba)
    if float(rgba[3]) != 1.0:
        material.transparent = True
        material.opacity = float(rgba[3])
    phong = geometry_object.meshMaterial
    if geometry_object.overrideMaterial and isinstance(phong, pin.GeometryPhongMaterial):
        material.properties.update(
            emissive=hex_color(phong.meshEmissionColor),
            specular=hex_color(phong.meshSpecularColor),
            shininess=phong.meshShininess * 100.0,
        )
    return material


@lru_cache(maxsize=1)
def _visualizer_class() -> type:
    """Pinocchio's MeshcatVisualizer, drawing triangle-mesh files from their display copy."""
    import pinocchio as pin
    from pinocchio.visualize import MeshcatVisualizer

    class DisplayMeshVisualizer(MeshcatVisualizer):
        def loadViewerGeometryObject(self, geometry_object, geometry_type, color=None):  # noqa: N802
            mesh = None
            if geometry_type == pin.GeometryType.VISUAL and getattr(geometry_object, "meshPath", ""):
                mesh = display_mesh(geometry_object.meshPath, geometry_object.meshScale)
            if mesh is None:
                return super().loadViewerGeometryObject(geometry_object, geometry_type, color)
            mg = _meshcat().geometry
            node = self.viewer[self.getViewerNodeName(geometry_object, geometry_type)]
            node.set_object(mg.Mesh(_mesh_geometry_class()(*mesh), _material(geometry_object, color)))

    return DisplayMeshVisualizer


def _ros_dirs() -> list[str]:
    """The folders Pinocchio also looks for ``package://`` roots in (ROS 1 and ROS 2)."""
    dirs = [d for d in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if d]
    dirs += [str(Path(d) / "share") for d in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if d]
    return dirs


def _mesh_file(filename: str, package_dirs: Sequence[str]) -> str | None:
    """The file a URDF mesh ``filename`` names, as Pinocchio resolves it, if it exists."""
    scheme, sep, rest = filename.partition("://")
    if sep and scheme in ("package", "model"):
        candidates = [Path(d) / rest for d in package_dirs]
    elif sep and scheme == "file":
        candidates = [Path(rest)]
    elif sep:
        return None
    elif Path(filename).is_absolute():
        candidates = [Path(filename)]
    else:
        candidates = [Path(d) / filename for d in package_dirs]
    return next((str(c) for c in candidates if c.is_file()), None)


def _visual_model(robot: CooperativeRobot) -> tuple[Any, Any]:
    """The robot's model and visual geometry; a mesh file that cannot be read becomes a grey box.

    The robot's own :meth:`~coopik.robot.CooperativeRobot.visual_model` fails on the first
    mesh file it cannot find or load. Here each such ``<mesh>`` gives way to a
    :data:`PLACEHOLDER_SIZE` box at the visual's origin, with one warning naming the file, and
    the rest of the robot is drawn as usual.
    """
    try:
        return robot.visual_model()
    except ModelError as err:
        source = getattr(robot, "source", None)
        if source is None:
            raise
        first_error = err
    import xml.etree.ElementTree as ET

    import pinocchio as pin

    try:
        root = ET.fromstring(source.xml)
    except ET.ParseError:
        raise first_error from None
    dirs = list(source.package_dirs) + _ros_dirs()
    meshes: dict[str, list[tuple[str, ET.Element, ET.Element]]] = {}
    for link in root.iter("link"):
        for visual in link.findall("visual"):
            geometry = visual.find("geometry")
            mesh = None if geometry is None else geometry.find("mesh")
            if mesh is not None:
                meshes.setdefault(mesh.get("filename", ""), []).append((link.get("name", "?"), visual, geometry))
    replaced: dict[str, str] = {}  # filename -> why

    def replace(filename: str, why: str) -> None:
        replaced[filename] = why
        for _, visual, geometry in meshes[filename]:
            for child in list(geometry):
                geometry.remove(child)
            ET.SubElement(geometry, "box", size=" ".join([repr(PLACEHOLDER_SIZE)] * 3))
            for material in visual.findall("material"):
                visual.remove(material)
            material = ET.SubElement(visual, "material", name="coopik_missing_mesh")
            ET.SubElement(material, "color", rgba=" ".join(map(repr, PLACEHOLDER_RGBA)))

    for filename in meshes:
        if _mesh_file(filename, dirs) is None:
            replace(filename, "not found")
    geom = None
    for _ in range(len(meshes) + 1):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                geom = pin.buildGeomFromUrdfString(
                    robot.full_model,
                    ET.tostring(root, encoding="unicode"),
                    pin.GeometryType.VISUAL,
                    package_dirs=source.package_dirs,
                )
            break
        except Exception as err:  # noqa: BLE001 - Pinocchio raises ValueError or RuntimeError
            culprit = _failing_mesh(str(err), meshes, replaced, dirs)
            if culprit is None:
                raise first_error from None
            replace(*culprit)
    if geom is None:
        raise first_error
    for filename, why in replaced.items():
        links = sorted({link for link, _, _ in meshes[filename]})
        warnings.warn(
            f"{source.origin}: mesh file {filename} {why} (link {', '.join(links)}): drawn as a grey box",
            UserWarning,
            stacklevel=4,
        )
    return robot.full_model, geom


def _failing_mesh(
    message: str, meshes: dict[str, list], replaced: dict[str, str], dirs: Sequence[str]
) -> tuple[str, str] | None:
    """The URDF mesh filename a Pinocchio error is about, and why, if it is one not yet replaced."""
    match = re.search(r"Mesh (.+?) could not be found", message)
    if match and match.group(1) in meshes and match.group(1) not in replaced:
        return match.group(1), "not found"
    match = re.search(r"Could not load resource (.+)", message)
    if match:
        resource = match.group(1).strip()
        for filename in meshes:
            names = (filename, _mesh_file(filename, dirs), filename.split("://")[-1])
            if filename not in replaced and resource in names:
                return filename, "cannot be loaded"
    return None


def _mirror_rotation(scale: Sequence[float]) -> np.ndarray:
    """The rotation three.js adds to a placement whose mesh scale mirrors it (a negative scale).

    meshcat splits a transform ``R diag(s)`` into rotation, scale as three.js does, which puts
    any reflection on x: scale ``(-|s0|, |s1|, |s2|)`` (or all positive), rotation ``R D``. An
    animation keyed on ``R`` alone would keep that scale and turn the mesh wrong (tiago's
    right arm, mirrored from the left, flew apart); keyed on ``R D`` it moves as placed.
    """
    d = np.where(np.asarray(scale, dtype=float).reshape(3) < 0, -1.0, 1.0)
    if np.prod(d) < 0:
        d[0] = -d[0]
    return np.diag(d)


class _Scene:
    """The robots and markers drawn into one meshcat visualizer (live or recording)."""

    def __init__(self, robot: CooperativeRobot, vis: meshcat.Visualizer):
        import pinocchio as pin

        _meshcat()
        self.robot = robot
        self.vis = vis
        self.model, self.geom = _visual_model(robot)
        self.data = self.model.createData()
        self.gdata = self.geom.createData()
        self.pin_viz = _visualizer_class()(self.model, None, self.geom)
        self.pin_viz.initViewer(viewer=vis)
        with warnings.catch_warnings():
            # Pinocchio warns per geometry it cannot draw; the rest of the robot still shows.
            warnings.simplefilter("ignore")
            self.pin_viz.loadViewerModel(rootNodeName=ROBOT_NODE)
        self.node_names = [
            self.pin_viz.getViewerNodeName(g, pin.GeometryType.VISUAL) for g in self.geom.geometryObjects
        ]
        self._mirrors = np.array([_mirror_rotation(g.meshScale) for g in self.geom.geometryObjects]).reshape(-1, 3, 3)
        # The visuals of each end-effector's chain, to tell where each robot stands.
        self._chain_geoms = []
        for name in robot.end_effectors:
            j = self.model.frames[self.model.getFrameId(name)].parentJoint
            chain = set()
            while j > 0:
                chain.add(j)
                j = self.model.parents[j]
            idx = [i for i, g in enumerate(self.geom.geometryObjects) if g.parentJoint in chain]
            self._chain_geoms.append(np.array(idx, dtype=int))
        self._markers: set[str] = set()
        self.camera_framed = False
        recorder = getattr(vis.window, "recorder", vis.window)
        if isinstance(recorder, _SceneRecorder):
            recorder.legend = True
        # A light background keeps the robots' dark parts apart from it. meshcat's own 20 m
        # grid and origin axes give way to a floor grid sized to the motion (draw_floor).
        self.pin_viz.setBackgroundColor("gray")
        vis["/Grid"].set_property("visible", False)
        vis["/Axes"].set_property("visible", False)

    # -- robot placements

    def placements(self, X: np.ndarray) -> np.ndarray:
        """World placements (M, n_geom, 4, 4) of every visual, without the mesh scale."""
        import pinocchio as pin

        out = np.empty((len(X), len(self.node_names), 4, 4))
        for i, x in enumerate(X):
            pin.forwardKinematics(self.model, self.data, self.robot.full_q(x))
            pin.updateGeometryPlacements(self.model, self.data, self.geom, self.gdata)
            for k, M in enumerate(self.gdata.oMg):
                out[i, k] = M.homogeneous
        return out

    def show(self, x: np.ndarray) -> None:
        self.pin_viz.display(self.robot.full_q(x))

    # -- markers

    def _marker(self, kind: str, name: str) -> Any:
        """The node of a target sphere or object bar, its geometry sent on first use only."""
        g = _meshcat().geometry

        path = f"{TARGETS_NODE if kind == 'target' else OBJECT_NODE}/{name}"
        if path not in self._markers:
            if kind == "target":
                self.vis[path].set_object(g.Sphere(TARGET_RADIUS), g.MeshLambertMaterial(color=COLORS["desired"]))
            else:
                self.vis[path].set_object(g.Cylinder(1.0, BAR_RADIUS), g.MeshLambertMaterial(color=COLORS["object"]))
            self._markers.add(path)
        return self.vis[path]

    def place_markers(self, target: np.ndarray | None, ee: np.ndarray | None) -> None:
        """Static placement of the target spheres and the object bars (ee: obtained positions)."""
        names = self.robot.end_effectors
        if target is not None:
            for name, p in zip(names, target):
                self._marker("target", name).set_transform(_pose_matrix(p, [0, 0, 0, 1], [1, 1, 1]))
        if ee is not None:
            for name, p in zip(names[1:], ee[1:]):
                self._marker("bar", name).set_transform(_pose_matrix(*_bar_pose(ee[0], p)))

    def remove_targets(self) -> None:
        self.vis[TARGETS_NODE].delete()
        self._markers = {m for m in self._markers if not m.startswith(TARGETS_NODE)}

    def draw_paths(self, kind: str, points: np.ndarray | None) -> None:
        """One line per end-effector through ``points`` (M, n_ee, 3); ``kind`` names the colour."""
        g = _meshcat().geometry

        if points is None:
            return
        for k, name in enumerate(self.robot.end_effectors):
            node = self.vis[f"{PATHS_NODE}/{kind}/{name}"]
            if len(points) < 2:
                node.delete()
                continue
            pos = np.ascontiguousarray(points[:, k, :].T, dtype=np.float32)
            node.set_object(g.Line(g.PointsGeometry(pos), g.LineBasicMaterial(color=COLORS[kind], linewidth=2)))

    def clear_paths(self) -> None:
        self.vis[PATHS_NODE].delete()

    # -- floor and camera

    def draw_floor(self, points: np.ndarray) -> None:
        """A floor grid (z = 0) covering the ``points`` (K, 3) seen from above, plus a margin."""
        g = _meshcat().geometry

        points = np.asarray(points, dtype=float).reshape(-1, 3)
        lo = np.floor((points[:, :2].min(axis=0) - 0.5) / 0.5) * 0.5
        hi = np.ceil((points[:, :2].max(axis=0) + 0.5) / 0.5) * 0.5
        xs = np.arange(lo[0], hi[0] + 1e-9, FLOOR_SPACING)
        ys = np.arange(lo[1], hi[1] + 1e-9, FLOOR_SPACING)
        segments = [[(x, lo[1], 0.0), (x, hi[1], 0.0)] for x in xs] + [[(lo[0], y, 0.0), (hi[0], y, 0.0)] for y in ys]
        pos = np.ascontiguousarray(np.asarray(segments, dtype=np.float32).reshape(-1, 3).T)
        floor = g.LineSegments(g.PointsGeometry(pos), g.LineBasicMaterial(color=COLORS["floor"]))
        self.vis[FLOOR_NODE].set_object(floor)

    def centroids(self, placements: np.ndarray) -> np.ndarray:
        """Mean position (n_ee, 3) of each end-effector chain's visuals over the frames given."""
        centers = placements[:, :, :3, 3]
        return np.array(
            [centers[:, idx if idx.size else slice(None)].reshape(-1, 3).mean(axis=0) for idx in self._chain_geoms]
        )

    def frame_camera(self, points: np.ndarray, centroids: np.ndarray, path: np.ndarray, force: bool = False) -> None:
        """Point the default camera at everything and lay the floor under it.

        Args:
            points: everything to keep in view (K, 3).
            centroids: where each robot (end-effector chain) stands (n_ee, 3).
            path: the end-effector paths (P, n_ee, 3).
            force: frame again even if the camera was framed before.
        """
        if self.camera_framed and not force:
            return
        points = np.asarray(points, dtype=float).reshape(-1, 3)
        lo, hi = points.min(axis=0), points.max(axis=0)
        center = 0.5 * (lo + hi)
        radius = max(0.5 * float(np.linalg.norm(hi - lo)), 0.3)
        # The sphere is a loose bound of a scene that is flat and wide: come closer than it asks.
        distance = 0.85 * radius / math.sin(math.radians(CAMERA_FOV) / 2)
        azimuth = _view_azimuth(np.asarray(centroids, dtype=float), np.asarray(path, dtype=float))
        elevation = math.radians(CAMERA_ELEVATION)
        offset = distance * np.array(
            [math.cos(azimuth) * math.cos(elevation), math.sin(azimuth) * math.cos(elevation), math.sin(elevation)]
        )
        # meshcat's orbit controls turn around the world origin whatever the camera's parent
        # transform, so the scene moves instead: its centre goes to the origin.
        T = np.eye(4)
        T[:3, 3] = -center
        self.vis[ROOT].set_transform(T)
        # The camera lives in meshcat's y-up frame under "rotated": world (x, y, z) -> (x, z, -y).
        self.vis[CAMERA_OBJECT_NODE].set_property("position", [float(offset[0]), float(offset[2]), float(-offset[1])])
        self.draw_floor(points)
        self.camera_framed = True

    # -- animation

    def animation(
        self,
        X: np.ndarray,
        targets: np.ndarray | None,
        ee: np.ndarray,
        fps: float,
        placements: np.ndarray,
    ) -> meshcat.animation.Animation:
        """Per-frame transforms of the robot visuals, target spheres and object bars."""
        import pinocchio as pin

        anim = _meshcat().animation.Animation(default_framerate=fps)
        moving = np.abs(placements - placements[:1]).max(axis=(0, 2, 3)) > _STATIC_TOLERANCE
        quats = np.empty(placements.shape[:2] + (4,))
        for i in range(placements.shape[0]):
            for k in np.flatnonzero(moving):
                quats[i, k] = pin.Quaternion(placements[i, k, :3, :3] @ self._mirrors[k]).coeffs()
        names = self.robot.end_effectors
        for i in range(len(X)):
            frame = anim.at_frame(self.vis, i)
            for k in np.flatnonzero(moving):
                node = frame[self.node_names[k]]
                node.set_property("position", "vector3", placements[i, k, :3, 3].tolist())
                node.set_property("quaternion", "quaternion", quats[i, k].tolist())
            if targets is not None:
                for name, p in zip(names, targets[i]):
                    frame[f"{TARGETS_NODE}/{name}"].set_property("position", "vector3", p.tolist())
            for name, p in zip(names[1:], ee[i, 1:]):
                pos, quat, scale = _bar_pose(ee[i, 0], p)
                bar = frame[f"{OBJECT_NODE}/{name}"]
                bar.set_property("position", "vector3", pos)
                bar.set_property("quaternion", "quaternion", quat)
                bar.set_property("scale", "vector3", scale)
        return anim

    def load_motion(
        self,
        X: np.ndarray,
        targets: np.ndarray | None,
        obtained: np.ndarray | None,
        fps: float,
        start_frame: int = 0,
    ) -> meshcat.animation.Animation | None:
        """Draw paths, markers and the robots at ``start_frame``; return the animation (M > 1).

        ``targets`` may run past ``X`` (a run stopped part way): the whole desired path is
        drawn, the target spheres follow the points solved.
        """
        ee = self.robot.positions(X)
        obtained = ee if obtained is None else obtained
        placements = self.placements(X)
        self.draw_paths("desired", targets)
        self.draw_paths("obtained", obtained)
        if targets is None:
            self.remove_targets()
        self.show(X[start_frame])
        self.place_markers(None if targets is None else targets[start_frame], ee[start_frame])
        path = ee if targets is None else np.concatenate([ee, targets])
        everything = np.concatenate([placements[:, :, :3, 3].reshape(-1, 3), path.reshape(-1, 3)])
        self.frame_camera(everything, self.centroids(placements), path, force=True)
        if len(X) < 2:
            return None
        return self.animation(X, None if targets is None else targets[: len(X)], ee, fps, placements)


def _motion_inputs(
    robot: CooperativeRobot, X: Any, targets: Any, obtained: Any, fps: float
) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    X = robot.check_population(X, "X")
    if len(X) == 0:
        raise InputError("the joint trajectory is empty: no configuration to show")
    if not (np.isfinite(fps) and fps > 0):
        raise InputError(f"fps must be a positive number, got {fps}")
    m = len(X)
    if targets is not None:
        targets = _as_points(targets, robot.n_ee, "targets")
        if len(targets) < m:
            raise InputError(f"targets has {len(targets)} points but the joint trajectory has {m}")
    obtained = None if obtained is None else _as_points(obtained, robot.n_ee, "obtained", m)
    return X, targets, obtained


def _check_start(start_frame: int | None, m: int) -> int | None:
    if start_frame is None:
        return None
    k = int(start_frame)
    if not 0 <= k < m:
        raise InputError(f"start_frame must be in [0, {m - 1}], got {start_frame}")
    return k


# ---- HTML export ---------------------------------------------------------------------------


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

    Returns:
        The HTML text (meshcat's viewer script inlined).

    Raises:
        InputError: arrays of the wrong shape, non-finite values, or a bad ``fps``/``start_frame``.
    """
    X, targets, obtained = _motion_inputs(robot, X, targets, obtained, fps)
    start = _check_start(start_frame, len(X))
    vis = offline_visualizer()
    scene = _Scene(robot, vis)
    anim = scene.load_motion(X, targets, obtained, fps, start or 0)
    if anim is not None:
        # Infinity packs as a msgpack float and becomes JS Infinity: THREE.LoopRepeat forever.
        vis.set_animation(anim, play=start is None, repetitions=math.inf if loop else 1)
    return vis.window.get_scene(start_time=None if start is None else start / fps, title=title)


def export_html(
    result: Any,
    path: str | os.PathLike,
    *,
    robot: CooperativeRobot | None = None,
    fps: float = 20,
    start_frame: int | None = None,
    loop: bool = True,
) -> Path:
    """Write a tracking result's animation to one self-contained HTML file.

    Args:
        result: a :class:`~coopik.tracking.TrackingResult` (or anything with ``x`` (M, D),
            ``targets`` (M, n_ee, 3), ``positions`` (M, n_ee, 3) and ``robot()``).
        path: the ``.html`` file to write, or a folder (made if missing) to write
            ``animation.html`` in.
        robot: the robot, if not ``result.robot()``.
        fps: path points per second.
        start_frame: open paused at this frame (None: play on load).
        loop: repeat the animation forever.

    Returns:
        The path written.

    Raises:
        InputError: the result's arrays do not match the robot.
        VizError: the file cannot be written.
    """
    if robot is None:
        if not callable(getattr(result, "robot", None)):
            raise InputError("the result does not know its robot (no robot() method): pass robot=...")
        robot = result.robot()
    if getattr(result, "x", None) is None:
        raise InputError("the result has no joint trajectory x (M, D)")
    obtained = getattr(result, "positions", None)
    html = animation_html(
        robot, result.x, getattr(result, "targets", None), obtained, fps, start_frame=start_frame, loop=loop
    )
    out = Path(path)
    if out.is_dir() or out.suffix.lower() not in (".html", ".htm"):
        out = out / "animation.html"
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(html, encoding="utf-8")
    except OSError as err:
        raise VizError(f"cannot write {out}: {err}") from None
    return out


# ---- live viewer ---------------------------------------------------------------------------

# Run in a fresh interpreter: meshcat's server, but its web server bound to 127.0.0.1 only
# (meshcat binds its zmq socket to 127.0.0.1 and its HTTP/websocket port to every interface).
_SERVER_CODE = r"""
from meshcat.servers.zmqserver import ZMQWebSocketBridge

class LocalBridge(ZMQWebSocketBridge):
    def make_app(self):
        app = super().make_app()
        listen = app.listen
        app.listen = lambda port, **kwargs: listen(port, address="127.0.0.1", **kwargs)
        return app

bridge = LocalBridge(host="127.0.0.1")
print("zmq_url=" + bridge.zmq_url, flush=True)
print("web_url=" + bridge.web_url, flush=True)
bridge.run()
"""


def _check_local(zmq_url: str) -> None:
    host = urllib.parse.urlparse(zmq_url).hostname
    if host not in ("127.0.0.1", "localhost"):
        raise InputError(f"zmq_url must point to a meshcat server on 127.0.0.1, got {zmq_url!r}")


def _probe(zmq_url: str, timeout: float = 5.0) -> None:
    """Ask the server at ``zmq_url`` for its URL, or raise :class:`VizError` after ``timeout``.

    meshcat's own client waits forever for a server that is not there.
    """
    import zmq

    socket = zmq.Context.instance().socket(zmq.REQ)
    socket.setsockopt(zmq.LINGER, 0)
    try:
        socket.connect(zmq_url)
        socket.send(b"url")
        if not socket.poll(int(timeout * 1000)):
            raise VizError(
                f"no meshcat server answers at {zmq_url} (start one with meshcat-server, or pass zmq_url=None)"
            )
        socket.recv()
    finally:
        socket.close()


class _Server:
    """A meshcat server subprocess on 127.0.0.1, stopped by :meth:`close` or at exit."""

    def __init__(self) -> None:
        self._log = tempfile.TemporaryFile()
        self.proc = subprocess.Popen(
            [sys.executable, "-u", "-c", _SERVER_CODE],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=self._log,
            start_new_session=True,  # a Ctrl-C meant for the caller's loop should not kill it first
        )
        lines: queue.Queue[str] = queue.Queue()

        def read() -> None:
            for raw in self.proc.stdout:  # type: ignore[union-attr]
                lines.put(raw.decode("utf-8", "replace").strip())

        self._reader = threading.Thread(target=read, daemon=True)
        self._reader.start()
        found: dict[str, str] = {}
        deadline = time.monotonic() + SERVER_START_TIMEOUT
        while len(found) < 2:
            try:
                line = lines.get(timeout=max(0.0, deadline - time.monotonic()))
            except queue.Empty:
                self.close()
                raise VizError(f"the meshcat server did not start within {SERVER_START_TIMEOUT:.0f} s") from None
            for key in ("zmq_url", "web_url"):
                if line.startswith(key + "="):
                    found[key] = line.split("=", 1)[1]
            if self.proc.poll() is not None and len(found) < 2:
                err = self._stderr()
                self.close()
                raise VizError(f"the meshcat server exited with status {self.proc.returncode}: {err}")
        self.zmq_url, self.web_url = found["zmq_url"], found["web_url"]
        atexit.register(self.close)

    def _stderr(self) -> str:
        self._log.seek(0)
        return self._log.read().decode("utf-8", "replace").strip()[-2000:]

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self._reader.join(timeout=2)  # it ends at the pipe's EOF; then the pipe can close
        if self.proc.stdout is not None:
            self.proc.stdout.close()
        self._log.close()
        atexit.unregister(self.close)


class _TeeWindow:
    """Sends to a live meshcat window and keeps a recording of the scene alongside."""

    def __init__(self, live: Any, recorder: _SceneRecorder):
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

        meshcat = _meshcat()
        ViewerWindow = meshcat.visualizer.ViewerWindow

        self.robot = robot
        self._server: _Server | None = None
        if zmq_url is None:
            self._server = _Server()
            zmq_url = self._server.zmq_url
        else:
            _check_local(zmq_url)
            _probe(zmq_url)
        try:
            with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints the URL; we expose .url
                self._live = ViewerWindow(zmq_url=zmq_url, start_server=False, server_args=[])
        except Exception as err:
            self.close()
            raise VizError(f"cannot reach the meshcat server at {zmq_url}: {err}") from None
        # A dead server would otherwise block every call forever.
        self._live.zmq_socket.setsockopt(zmq.RCVTIMEO, int(SERVER_REPLY_TIMEOUT * 1000))
        self._recorder = _SceneRecorder()
        self._vis = meshcat.Visualizer(window=_TeeWindow(self._live, self._recorder))
        self._vis.delete()  # a reused server may hold an older scene
        self._scene = _Scene(robot, self._vis)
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
        """The current scene (and animation, if any) as a self-contained page."""
        start = None
        anim = self._recorder.animation
        if start_frame is not None and anim is not None and anim["animations"]:
            start = int(start_frame) / anim["animations"][0]["clip"]["fps"]
        return self._recorder.get_scene(start_time=start)

    def server_html(self) -> str:
        """The scene as the meshcat server holds it (meshcat's own static HTML)."""
        return self._live.get_scene()

    # -- drawing

    def _frame(self, path: np.ndarray | None, force: bool) -> None:
        """Frame the camera on the robots at the last configuration shown and on ``path``."""
        x = self.robot.middle if self._last_x is None else self._last_x
        placements = self._scene.placements(x[None])
        path = self.robot.positions(x) if path is None else np.asarray(path)
        points = np.concatenate([placements[0, :, :3, 3], path.reshape(-1, 3)])
        self._scene.frame_camera(points, self._scene.centroids(placements), path, force=force)

    def _stop_animation(self) -> None:
        # A loaded animation keeps driving the robots in the browser; poses sent point by
        # point would flicker against it.
        if self._animated:
            self._vis.set_animation(_meshcat().animation.Animation(), play=False)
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
        targets = _as_points(targets, self.robot.n_ee, "targets")
        obtained = None if obtained is None else _as_points(obtained, self.robot.n_ee, "obtained")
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
            target = _as_points(np.asarray(target, dtype=float)[None], self.robot.n_ee, "target")[0]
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
    ) -> None:
        """Send a joint trajectory (M, D) as a meshcat animation (play / pause / scrub controls).

        Args:
            X: joint trajectory (M, D).
            targets: desired end-effector positions (M, n_ee, 3) [m].
            obtained: reached positions (M, n_ee, 3) [m]; by default FK of ``X``.
            fps: path points per second.
            play: start playing at once.
            loop: repeat forever.
        """
        X, targets, obtained = _motion_inputs(self.robot, X, targets, obtained, fps)
        self._desired = [] if targets is None else list(targets)
        self._obtained = list(self.robot.positions(X) if obtained is None else obtained)
        anim = self._scene.load_motion(X, targets, obtained, fps)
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
        result_or_X: a tracking result (``x``, ``targets``, ``positions``) or an (M, D) array.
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
    else:
        X, obtained = result_or_X, None
    X, targets, obtained = _motion_inputs(viewer.robot, X, targets, obtained, fps)
    if not stream:
        viewer.animate(X, targets, obtained, fps, play=True, loop=loop)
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
