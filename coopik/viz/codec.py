"""How scene commands travel: meshcat imported lazily, msgpack typed arrays, shared geometries.

meshcat serialises every command with msgpack; its browser decoder (msgpack-lite) turns a few
extension codes into JavaScript typed arrays. The helpers here pack commands that way (an
animation's keys as Float32Arrays, a geometry that an earlier command holds as a reference to
it), and read them back.
"""

from __future__ import annotations

import base64
import hashlib
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np

__all__ = [
    "FLOAT32_EXT",
    "SHARED_GEOMETRY",
    "UINT8_EXT",
    "UINT16_EXT",
    "UINT32_EXT",
    "expand_shared",
    "import_meshcat",
    "pack",
    "share_geometries",
    "unpack",
]

# msgpack extension codes that meshcat's decoder (msgpack-lite) turns into JS typed arrays.
FLOAT32_EXT = 0x17
UINT8_EXT = 0x12
UINT16_EXT = 0x14
UINT32_EXT = 0x16
_TYPED_ARRAYS = {
    UINT8_EXT: np.uint8,
    UINT16_EXT: np.uint16,
    0x15: np.int32,
    UINT32_EXT: np.uint32,
    FLOAT32_EXT: np.float32,
}

# A geometry that an earlier command of the page already holds: {"uuid", "type", "geometry"}
# (the earlier geometry's uuid), expanded by the page before meshcat sees the command.
SHARED_GEOMETRY = "_coopik_shared_geometry"
_SHARE_MIN_BYTES = 1024  # primitives (a few numbers) are not worth a reference


def import_meshcat() -> Any:
    """Meshcat, imported quietly, with its animation, geometry and visualizer modules.

    Its server module installs a pyzmq event loop that pyzmq reports as deprecated, on every
    import, in every program that shows a robot.
    """
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*zmq.eventloop.ioloop is deprecated.*")
        import meshcat
        import meshcat.animation
        import meshcat.geometry
        import meshcat.visualizer
    return meshcat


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
                    "times": umsgpack.Ext(FLOAT32_EXT, times.tobytes()),
                    "values": umsgpack.Ext(FLOAT32_EXT, values.tobytes()),
                }
            )
        animations.append({"path": animation["path"], "clip": {**clip, "tracks": tracks}})
    return {**command, "animations": animations}


def share_geometries(commands: Sequence[dict]) -> list[dict]:
    """``commands`` with each geometry that an earlier ``set_object`` holds replaced by a reference.

    A robot's left and right arms, its four wheels, its fingers... use the same mesh file, drawn
    at different places: the page carries its vertices once. The commands given are left as
    they are (the copies are shallow, only the ``geometries`` lists are new).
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
                shared.append({"uuid": geometry["uuid"], "type": SHARED_GEOMETRY, "geometry": seen[key]})
            else:
                seen[key] = geometry["uuid"]
                shared.append(geometry)
        out.append({**command, "object": {**obj, "geometries": shared}})
    return out


def expand_shared(commands: list[dict]) -> list[dict]:
    """The inverse of :func:`share_geometries` (what the page does before meshcat sees them)."""
    by_uuid: dict[str, dict] = {}
    for command in commands:
        obj = command.get("object") if command.get("type") == "set_object" else None
        if not isinstance(obj, dict):
            continue
        geometries = obj.get("geometries") or []
        for i, geometry in enumerate(geometries):
            if geometry.get("type") == SHARED_GEOMETRY:
                geometries[i] = {**by_uuid[geometry["geometry"]], "uuid": geometry["uuid"]}
            else:
                by_uuid[geometry["uuid"]] = geometry
    return commands


def pack(command: dict) -> str:
    """One command as base64 msgpack, an animation's keys as typed arrays."""
    import umsgpack

    if command.get("type") == "set_animation":
        command = _compact_animation(command)
    return base64.b64encode(umsgpack.packb(command)).decode("ascii")


def unpack(blob: str) -> dict:
    """The inverse of :func:`pack`: typed arrays come back as numpy arrays."""
    import umsgpack

    handlers = {code: (lambda ext, t=dtype: np.frombuffer(ext.data, dtype=t)) for code, dtype in _TYPED_ARRAYS.items()}
    return umsgpack.unpackb(base64.b64decode(blob), ext_handlers=handlers)
