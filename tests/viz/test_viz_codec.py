"""Tests of coopik.viz.codec: commands packed for the page come back as they were sent."""

from __future__ import annotations

import numpy as np

from coopik.viz.codec import SHARED_GEOMETRY, expand_shared, pack, share_geometries, unpack


def animation_command() -> dict:
    """A meshcat ``set_animation`` command as meshcat lowers it: one {time, value} per key."""
    keys = [{"time": 0, "value": [1.0, 2.0, 3.0]}, {"time": 1, "value": [4.0, 5.0, 6.5]}]
    track = {"name": ".position", "type": "vector3", "keys": keys}
    clip = {"fps": 10, "name": "default", "tracks": [track]}
    return {"type": "set_animation", "animations": [{"path": "/meshcat/a", "clip": clip}], "options": {"play": True}}


def mesh_command(path: str, uuid: str, vertices: np.ndarray) -> dict:
    geometry = {"uuid": uuid, "type": "BufferGeometry", "data": {"position": vertices.tobytes()}}
    return {"type": "set_object", "path": path, "object": {"geometries": [geometry], "object": {"geometry": uuid}}}


def test_animation_keys_travel_as_float32_times_and_values():
    back = unpack(pack(animation_command()))
    (track,) = back["animations"][0]["clip"]["tracks"]
    assert "keys" not in track and track["name"] == ".position" and track["type"] == "vector3"
    assert track["times"].dtype == np.float32 and track["values"].dtype == np.float32
    assert track["times"].tolist() == [0.0, 1.0]
    assert track["values"].tolist() == [1.0, 2.0, 3.0, 4.0, 5.0, 6.5]
    assert back["animations"][0]["clip"]["fps"] == 10 and back["options"] == {"play": True}


def test_a_big_geometry_is_packed_once_and_expanded_for_every_object_using_it():
    big = np.arange(3000, dtype=np.float32)
    small = np.arange(3, dtype=np.float32)
    commands = [
        mesh_command("/left", "u1", big),
        mesh_command("/right", "u2", big),  # the same mesh, mirrored elsewhere
        mesh_command("/tip", "u3", small),
        mesh_command("/tip2", "u4", small),  # too small to be worth a reference
    ]
    shared = share_geometries(commands)
    kinds = [c["object"]["geometries"][0]["type"] for c in shared]
    assert kinds == ["BufferGeometry", SHARED_GEOMETRY, "BufferGeometry", "BufferGeometry"]
    assert shared[1]["object"]["geometries"][0] == {"uuid": "u2", "type": SHARED_GEOMETRY, "geometry": "u1"}
    assert commands[1]["object"]["geometries"][0]["type"] == "BufferGeometry"  # the input is left as it was

    back = expand_shared([unpack(pack(c)) for c in shared])
    assert back == commands
