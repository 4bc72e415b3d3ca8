"""Robot mesh files simplified for display, and the meshcat geometry that carries them.

Every mesh file trimesh reads (STL, OBJ, PLY, and COLLADA ``.dae`` through pycollada) is drawn
from a copy simplified in two steps: vertex clustering within :data:`DISPLAY_MESH_TOLERANCE`
(details smaller than that go), then quadric decimation (fast-simplification) down to
:data:`DISPLAY_MESH_MAX_FACES` per file and :data:`DISPLAY_TOTAL_FACES` for the whole scene, so
that a page stays a few megabytes whatever the robot (baxter's COLLADA meshes alone are 26 MB).
The IK never uses these copies. They are sent as Float32 vertices and Uint16/Uint32 faces; a
COLLADA file's own colours ride along as one Uint8 colour per vertex.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from coopik.viz.codec import FLOAT32_EXT, UINT8_EXT, UINT16_EXT, UINT32_EXT, import_meshcat

__all__ = [
    "DISPLAY_MESH_MAX_FACES",
    "DISPLAY_MESH_TOLERANCE",
    "DISPLAY_TOTAL_FACES",
    "DisplayMesh",
    "display_mesh",
    "display_meshes",
    "mesh_geometry_class",
    "simplify_mesh",
]

#: [m] Largest displacement of a mesh vertex by the clustering step (per axis, after the URDF's
#: mesh scale): a 1.5 m robot drawn 1000 px high moves by at most 2 px.
DISPLAY_MESH_TOLERANCE = 0.003
#: A mesh file is drawn with at most this many triangles (scanned or CAD meshes of a million
#: triangles would otherwise stay huge).
DISPLAY_MESH_MAX_FACES = 20_000
#: All the distinct meshes of a scene together are drawn with at most this many triangles:
#: about 1.2 MB of page. baxter, drawn from 120,000, looked the same and took headless
#: Chromium's software renderer twice as long.
DISPLAY_TOTAL_FACES = 60_000
# Formats whose own colours are drawn (as the file is, by three.js's COLLADA loader, when
# Pinocchio sends the file); other formats take the URDF's colour.
_COLOURED_FORMATS = (".dae",)


@dataclass(frozen=True)
class DisplayMesh:
    """The display copy of a mesh file, in the file's own units (the URDF scale not applied)."""

    vertices: np.ndarray  # (N, 3) float32 positions, in the file's units (metres for COLLADA)
    faces: np.ndarray  # (M, 3) int64 vertex indices
    colors: np.ndarray | None = None  # (N, 3) uint8 RGB per vertex, or None: the URDF's colour


def _unique_rows(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``np.unique(a, axis=0, return_index=True, return_inverse=True)`` of an (N, 3) array, sorted alike.

    The distinct rows in lexicographic order, the first occurrence of each and every row's
    index among them. numpy's own sorts the rows as structured records, three times slower:
    half of the clustering's time on baxter's meshes.
    """
    order = np.lexsort((a[:, 2], a[:, 1], a[:, 0]))  # stable: equal rows keep their order
    rows = a[order]
    first = np.ones(len(rows), dtype=bool)
    first[1:] = np.any(rows[1:] != rows[:-1], axis=1)
    inverse = np.empty(len(a), dtype=np.int64)
    inverse[order] = np.cumsum(first) - 1
    return rows[first], order[first], inverse


def _weld(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """One vertex per distinct position (an STL file repeats each corner for every triangle)."""
    unique, _, inverse = _unique_rows(vertices)
    return unique, inverse[faces]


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
    unique_keys, _, cluster = _unique_rows(keys)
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
    _, first, _ = _unique_rows(np.sort(f, axis=1))
    f = f[np.sort(first)]
    used, f = np.unique(f, return_inverse=True)
    return merged[used], f.reshape(-1, 3)


def _decimate(vertices: np.ndarray, faces: np.ndarray, max_faces: int) -> tuple[np.ndarray, np.ndarray]:
    """Quadric edge-collapse decimation (fast-simplification) down to ``max_faces`` triangles, as near as it gets."""
    if len(faces) <= max_faces:
        return vertices, faces
    import fast_simplification

    target = max(int(max_faces), 4)
    v = np.ascontiguousarray(vertices, dtype=np.float32)
    f = np.ascontiguousarray(faces, dtype=np.int64)
    # The collapse count is aimed at, not guaranteed (small parts with open borders stop short):
    # aim lower on each further pass, and stop when a pass no longer removes anything.
    for aim in (1.0, 0.9, 0.7, 0.5):
        if len(f) <= target:
            break
        before = len(f)
        v, f = fast_simplification.simplify(v, f, target_reduction=1.0 - aim * target / len(f))
        if len(f) >= before:
            break
    return np.asarray(v, dtype=float), np.asarray(f, dtype=np.int64)


def simplify_mesh(
    vertices: np.ndarray,
    faces: np.ndarray,
    tolerance: float | Sequence[float] = DISPLAY_MESH_TOLERANCE,
    max_faces: int = DISPLAY_MESH_MAX_FACES,
) -> tuple[np.ndarray, np.ndarray]:
    """A triangle mesh simplified for display: clustered within ``tolerance``, then decimated.

    Args:
        vertices: (N, 3) positions (a triangle soup is welded first).
        faces: (M, 3) vertex indices.
        tolerance: largest vertex displacement along each axis by the clustering, in the
            vertices' units (a number, or one per axis); small parts move by at most 2 % of
            their size.
        max_faces: quadric decimation then leaves at most this many triangles.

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
    if np.all(cell > 0):
        v, f = _cluster(v, f, cell)
    v, f = _decimate(v, f, max_faces)
    return v.astype(np.float32), f


def _part_colour(visual: Any) -> np.ndarray | None:
    """One RGB colour (0-255) for a part: its material's, or the mean of its face or vertex colours.

    None for a part without colours of its own (trimesh then reports its default grey).
    """
    material = getattr(visual, "material", None)
    if material is not None:
        return np.asarray(material.main_color, dtype=np.uint8)[:3]
    kind = getattr(visual, "kind", None)
    if kind in ("face", "vertex"):
        colours = visual.face_colors if kind == "face" else visual.vertex_colors
        return np.asarray(colours, dtype=float)[:, :3].mean(axis=0).round().astype(np.uint8)
    return None


def _file_parts(path: str) -> list[tuple[np.ndarray, np.ndarray, np.ndarray | None]]:
    """A mesh file's parts, placed by the file's own scene graph: ``(vertices, faces, rgb or None)``.

    A COLLADA file's parts keep their material colour (RGB, 0-255); other formats have one
    part and no colour of their own.
    """
    import trimesh

    scene = trimesh.load(path, force="scene", process=False)
    coloured = Path(path).suffix.lower() in _COLOURED_FORMATS
    parts = []
    for mesh in scene.dump(concatenate=False):
        if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
            continue
        rgb = _part_colour(mesh.visual) if coloured else None
        parts.append((np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int64), rgb))
    if not parts:
        raise ValueError("no triangles")
    return parts


@lru_cache(maxsize=256)
def _clustered_file(
    path: str, stamp: tuple[int, int], tolerance: tuple[float, float, float]
) -> list[tuple[np.ndarray, np.ndarray, np.ndarray | None]]:
    """A file's parts clustered within ``tolerance`` (cached per file version, ``stamp``: mtime and size)."""
    parts = []
    for vertices, faces, rgb in _file_parts(path):
        v, f = simplify_mesh(vertices, faces, tolerance, max_faces=len(faces))
        if len(f):
            parts.append((v, f, rgb))
    if not parts:
        raise ValueError("no triangles left")
    return parts


def _budget(counts: Sequence[int], total: int) -> list[int]:
    """Triangles for each of ``counts`` when they must add up to ``total`` at most (shares by size)."""
    have = sum(counts)
    if have <= total:
        return list(counts)
    return [min(n, max(4, math.floor(total * n / have))) for n in counts]


def _joined(parts: Sequence[tuple[np.ndarray, np.ndarray, np.ndarray | None]], max_faces: int) -> DisplayMesh:
    """The parts decimated to ``max_faces`` triangles in all, as one mesh (vertex colours if any part has one)."""
    budgets = _budget([len(f) for _, f, _ in parts], max_faces)
    vertices, faces, colors, offset = [], [], [], 0
    for (v, f, rgb), budget in zip(parts, budgets):
        v, f = _decimate(v, f, budget)
        vertices.append(v)
        faces.append(f + offset)
        colors.append(np.broadcast_to(rgb if rgb is not None else np.uint8(255), (len(v), 3)))
        offset += len(v)
    has_colour = any(rgb is not None for _, _, rgb in parts)
    mesh = DisplayMesh(
        np.concatenate(vertices).astype(np.float32),
        np.concatenate(faces),
        np.concatenate(colors).astype(np.uint8) if has_colour else None,
    )
    for a in (mesh.vertices, mesh.faces, mesh.colors):
        if a is not None:
            a.setflags(write=False)
    return mesh


def _clustered(path: str | os.PathLike, scale: Sequence[float]) -> list | None:
    """The clustered parts of a mesh file at the URDF ``scale``, or None if it cannot be read."""
    path = os.fspath(path)
    try:
        st = os.stat(path)
        scale = np.abs(np.asarray(scale, dtype=float).reshape(3))
        tolerance = tuple(float(DISPLAY_MESH_TOLERANCE / s) if s > 0 else DISPLAY_MESH_TOLERANCE for s in scale)
        return _clustered_file(path, (st.st_mtime_ns, st.st_size), tolerance)
    except Exception:  # noqa: BLE001 - trimesh raises anything; Pinocchio's own loader gets its chance
        return None


def display_mesh(
    path: str | os.PathLike, scale: Sequence[float] = (1.0, 1.0, 1.0), max_faces: int = DISPLAY_MESH_MAX_FACES
) -> DisplayMesh | None:
    """The display copy of one mesh file, at most ``max_faces`` triangles, unscaled.

    ``scale`` is the URDF's mesh scale (the viewer applies it): the clustering stays within
    :data:`DISPLAY_MESH_TOLERANCE` metres once scaled. None for a file trimesh cannot read.
    """
    parts = _clustered(path, scale)
    return None if parts is None else _joined(parts, min(int(max_faces), DISPLAY_MESH_MAX_FACES))


def display_meshes(
    files: Iterable[tuple[str, Sequence[float]]],
    total_faces: int = DISPLAY_TOTAL_FACES,
    progress: Callable[[str], None] | None = None,
) -> dict[tuple[str, tuple[float, ...]], DisplayMesh | None]:
    """The display copies of a scene's mesh files, at most ``total_faces`` triangles together.

    Each distinct file is counted once (the page sends it once, however many links use it);
    each gets at most :data:`DISPLAY_MESH_MAX_FACES`, and a share of ``total_faces`` in
    proportion to its clustered size when they would exceed it together.

    Args:
        files: ``(path, URDF scale)`` of the meshes to draw (repeats are fine).
        total_faces: the scene's triangle budget.
        progress: called with each file's name once it is read (a progress line).

    Returns:
        ``{(path, scale): DisplayMesh}``, None for a file trimesh cannot read.
    """
    keys = list(dict.fromkeys((os.fspath(p), tuple(float(s) for s in scale)) for p, scale in files))
    clustered = {}
    for path, scale in keys:
        clustered[path, scale] = _clustered(path, scale)
        if progress is not None:
            progress(Path(path).name)
    readable = [k for k in keys if clustered[k] is not None]
    counts = [min(sum(len(f) for _, f, _ in clustered[k]), DISPLAY_MESH_MAX_FACES) for k in readable]
    budgets = dict(zip(readable, _budget(counts, int(total_faces))))
    meshes = {k: None if clustered[k] is None else _joined(clustered[k], budgets[k]) for k in keys}
    # Small parts with open borders stop short of their share: the largest mesh gives up the excess.
    excess = sum(len(meshes[k].faces) for k in readable) - int(total_faces)
    if excess > 0:
        largest = max(readable, key=lambda k: len(meshes[k].faces))
        meshes[largest] = _joined(clustered[largest], max(len(meshes[largest].faces) - excess, 4))
    return meshes


@lru_cache(maxsize=1)
def mesh_geometry_class() -> type:
    """Meshcat's geometry of a :class:`DisplayMesh`: Float32 positions, Uint16/Uint32 faces.

    A mesh with colours of its own sends them as normalised Uint8 RGB per vertex. No normals are sent: the material is flat-shaded (the look of the STL files, one normal
    per triangle), three.js working them out on the GPU.
    """
    import umsgpack

    mg = import_meshcat().geometry

    class IndexedMeshGeometry(mg.Geometry):
        def __init__(self, mesh: DisplayMesh):
            super().__init__()
            self.small = len(mesh.vertices) <= np.iinfo(np.uint16).max
            self.vertices = np.ascontiguousarray(mesh.vertices, dtype=np.float32).reshape(-1, 3)
            self.faces = np.ascontiguousarray(mesh.faces, dtype=np.uint16 if self.small else np.uint32).reshape(-1, 3)
            self.colors = None if mesh.colors is None else np.ascontiguousarray(mesh.colors, dtype=np.uint8)

        def lower(self, object_data: Any) -> dict:
            attributes = {
                "position": {
                    "itemSize": 3,
                    "type": "Float32Array",
                    "array": umsgpack.Ext(FLOAT32_EXT, self.vertices.tobytes()),
                    "normalized": False,
                }
            }
            if self.colors is not None:
                # three.js reads normalised bytes as colours in [0, 1]
                attributes["color"] = {
                    "itemSize": 3,
                    "type": "Uint8Array",
                    "array": umsgpack.Ext(UINT8_EXT, self.colors.tobytes()),
                    "normalized": True,
                }
            return {
                "uuid": self.uuid,
                "type": "BufferGeometry",
                "data": {
                    "attributes": attributes,
                    "index": {
                        "itemSize": 1,
                        "type": "Uint16Array" if self.small else "Uint32Array",
                        "array": umsgpack.Ext(UINT16_EXT if self.small else UINT32_EXT, self.faces.tobytes()),
                        "normalized": False,
                    },
                },
            }

    return IndexedMeshGeometry
