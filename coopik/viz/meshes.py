"""Robot mesh files simplified for display, and the meshcat geometry that carries them.

Triangle-mesh files (STL, OBJ, PLY) are drawn from a copy simplified by vertex clustering
within :data:`DISPLAY_MESH_TOLERANCE` (the IK never uses it), sent as Float32 vertices and
Uint16/Uint32 faces.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from coopik.viz.codec import FLOAT32_EXT, UINT16_EXT, UINT32_EXT, import_meshcat

__all__ = [
    "DISPLAY_MESH_MAX_FACES",
    "DISPLAY_MESH_TOLERANCE",
    "display_mesh",
    "mesh_geometry_class",
    "simplify_mesh",
]

#: [m] Largest displacement of a mesh vertex by the display simplification (per axis, after
#: the URDF's mesh scale): a 1.5 m robot drawn 1000 px high moves by at most 2 px.
DISPLAY_MESH_TOLERANCE = 0.003
#: A mesh still above this many triangles at :data:`DISPLAY_MESH_TOLERANCE` is simplified
#: further (scanned or CAD meshes of a million triangles would otherwise stay huge).
DISPLAY_MESH_MAX_FACES = 20_000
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
def mesh_geometry_class() -> type:
    """Meshcat's geometry of an indexed mesh: Float32 positions, Uint16 (or Uint32) faces.

    No normals are sent: the material is flat-shaded (the look of the STL files, one normal
    per triangle), three.js working them out on the GPU.
    """
    import umsgpack

    mg = import_meshcat().geometry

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
                            "array": umsgpack.Ext(FLOAT32_EXT, self.vertices.tobytes()),
                            "normalized": False,
                        }
                    },
                    "index": {
                        "itemSize": 1,
                        "type": "Uint16Array" if self.small else "Uint32Array",
                        "array": umsgpack.Ext(UINT16_EXT if self.small else UINT32_EXT, self.faces.tobytes()),
                        "normalized": False,
                    },
                },
            }

    return IndexedMeshGeometry
