"""Meshcat views of cooperative mobile manipulators: a live browser tab and HTML exports.

Two ways to look at a robot and its motion:

* :class:`Viewer` talks to a meshcat server on 127.0.0.1 (started here, or an existing one)
  for a live view: :meth:`Viewer.show`, :meth:`Viewer.add_point` while a path is solved,
  :meth:`Viewer.animate` (meshcat's play / pause / scrub controls) and :func:`play_live`.
* :func:`animation_html` and :func:`export_html` build one self-contained ``animation.html``
  with no server at all; :func:`read_scene` reads back what such a page holds, and
  :func:`offline_visualizer` is a meshcat visualizer that records instead of sending.

The modules, from the bottom up (each imports only those above it):

* ``codec``: meshcat imported lazily, commands packed as msgpack with typed arrays.
* ``page``: the self-contained HTML page replaying commands in meshcat's inlined viewer.
* ``recording``: the meshcat "window" that records a scene instead of sending it.
* ``meshes``: mesh files of any format simplified for display, within a triangle budget
  (:func:`simplify_mesh`, :func:`display_mesh`, :func:`display_meshes`).
* ``visuals``: the robots' visual geometry as drawn, unreadable meshes as grey boxes.
* ``poses``: placements of the markers (unit cylinders spanning two points).
* ``goal_markers``: a run's goals over its motion: orientation arrows, the clearance line.
* ``scene``: robots, paths, targets, the held object, camera and floor; motions as animations.
* ``export``: a joint trajectory as one HTML animation.
* ``server``: the meshcat server subprocess on 127.0.0.1.
* ``viewer``: the live :class:`Viewer` and :func:`play_live`.

Nothing here imports meshcat, Pinocchio's visualizer or trimesh until a view is built (meshcat
pulls in zmq, IPython and Pillow).
"""

from coopik.exceptions import VizError
from coopik.viz.export import animation_html, export_html
from coopik.viz.meshes import (
    DISPLAY_MESH_MAX_FACES,
    DISPLAY_MESH_TOLERANCE,
    DISPLAY_TOTAL_FACES,
    DisplayMesh,
    display_mesh,
    display_meshes,
    simplify_mesh,
)
from coopik.viz.page import read_scene
from coopik.viz.recording import offline_visualizer
from coopik.viz.scene import COLORS, MAX_FRAMES, sampled_frames
from coopik.viz.viewer import Viewer, play_live
from coopik.viz.visuals import PLACEHOLDER_RGBA, PLACEHOLDER_SIZE

__all__ = [
    "Viewer",
    "VizError",
    "animation_html",
    "export_html",
    "offline_visualizer",
    "play_live",
    "read_scene",
    "COLORS",
    "MAX_FRAMES",
    "sampled_frames",
    "DISPLAY_MESH_MAX_FACES",
    "DISPLAY_MESH_TOLERANCE",
    "DISPLAY_TOTAL_FACES",
    "DisplayMesh",
    "PLACEHOLDER_RGBA",
    "PLACEHOLDER_SIZE",
    "display_mesh",
    "display_meshes",
    "simplify_mesh",
]
