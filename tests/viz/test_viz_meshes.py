"""Tests of coopik.viz.meshes: the display copies of mesh files keep their place and size."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from coopik import viz


def test_display_meshes_keep_their_place_and_size(tiago_visuals, tmp_path):
    import trimesh

    geom = tiago_visuals
    before = after = 0
    for g in geom.geometryObjects:
        if Path(g.meshPath).suffix != ".stl":
            continue
        original = trimesh.load(g.meshPath, force="mesh", process=False)
        vertices, faces = viz.display_mesh(g.meshPath, g.meshScale)
        scale = np.abs(g.meshScale)
        lo, hi = original.vertices.min(axis=0), original.vertices.max(axis=0)
        for a, b in ((vertices.min(axis=0), lo), (vertices.max(axis=0), hi)):
            assert np.all(np.abs(a - b) * scale <= viz.DISPLAY_MESH_TOLERANCE), g.meshPath
        assert faces.max() < len(vertices)
        before, after = before + len(original.faces), after + len(faces)
    assert after < 0.5 * before, f"{after} triangles left of {before}"

    # A mesh in millimetres (URDF scale 0.001): simplified within 3 mm once scaled, not 3 um.
    ball = trimesh.creation.icosphere(subdivisions=5, radius=50.0)  # 20480 triangles, 2 mm edges
    ball.export(tmp_path / "ball_mm.stl")
    vertices, faces = viz.display_mesh(tmp_path / "ball_mm.stl", [0.001] * 3)
    assert 500 < len(faces) < 0.5 * len(ball.faces)
    assert np.allclose(vertices.min(axis=0), -50.0, atol=3.0) and np.allclose(vertices.max(axis=0), 50.0, atol=3.0)
    radii = np.linalg.norm(vertices, axis=1)
    assert np.all(np.abs(radii - 50.0) < 3.0 * np.sqrt(3))
    assert viz.display_mesh(tmp_path / "missing.stl") is None
