"""One conservative primitive per collision shape: a capsule (or sphere) or a box that contains it.

Spheres, capsules and boxes are kept as they are. A cylinder, a cone or a mesh becomes the
capsule of least volume among those that contain it and share its axis (a mesh's axis: the
principal axis of its vertices). A capsule about an axis is described, for a point at height
``t`` along the axis and distance ``rho`` from it, by its radius ``R`` and segment ``[lo, hi]``:
it holds the point iff ``t - sqrt(R^2 - rho^2) <= hi`` and ``t + sqrt(R^2 - rho^2) >= lo``. For
each ``R`` from the largest ``rho`` up to the enclosing sphere's radius the tightest segment
follows, so every candidate holds every point; the smallest volume wins. A mesh's capsule holds
its vertices, hence their convex hull, hence the mesh; a cylinder's or cone's holds its rim
circles (a circle at height ``t`` of radius ``rho`` is one such point, the capsule being round).

Rows for the kernels (:mod:`coopik.model.collision.distance`) come from :meth:`Primitive.row`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import coal
import numpy as np

from coopik.exceptions import ModelError
from coopik.model.collision.distance import BOX, CAPSULE

__all__ = ["Primitive", "fit_primitive", "fit_points", "axial_capsule", "row_of"]

_STEPS = 512  # radii tried between the thinnest and the spherical capsule
_BLOCK = 1 << 20  # radii x points measured at once by axial_capsule


@dataclass(frozen=True)
class Primitive:
    """A capsule (a sphere when ``a == b``) or a box, in the frame of the shape it stands for."""

    kind: int  # CAPSULE or BOX (coopik.model.collision.distance)
    a: np.ndarray  # (3,) capsule: one end of the segment [m]; box: the centre [m]
    b: np.ndarray  # (3,) capsule: the other end [m]; box: the centre too [m]
    radius: float  # [m] capsule radius; 0 for a box
    rotation: np.ndarray  # (3, 3) box axes as columns (identity for a capsule)
    half: np.ndarray  # (3,) [m] box half-sides (zeros for a capsule)

    @classmethod
    def capsule(cls, a: np.ndarray, b: np.ndarray, radius: float) -> Primitive:
        """A capsule from ``a`` to ``b`` [m] of ``radius`` [m]."""
        return cls(CAPSULE, np.asarray(a, float), np.asarray(b, float), float(radius), np.eye(3), np.zeros(3))

    @classmethod
    def box(cls, centre: np.ndarray, rotation: np.ndarray, half: np.ndarray) -> Primitive:
        """A box of half-sides ``half`` [m] about ``centre`` [m], axes the columns of ``rotation``."""
        c = np.asarray(centre, float)
        return cls(BOX, c, c, 0.0, np.asarray(rotation, float), np.asarray(half, float))

    @property
    def volume(self) -> float:
        """The primitive's volume [m^3]."""
        if self.kind == BOX:
            return float(8.0 * np.prod(self.half))
        length = float(np.linalg.norm(self.b - self.a))
        return math.pi * self.radius**2 * length + 4.0 / 3.0 * math.pi * self.radius**3

    def moved(self, rotation: np.ndarray, translation: np.ndarray) -> Primitive:
        """The primitive after the rigid motion ``p -> rotation p + translation``."""
        rotation, translation = np.asarray(rotation, float), np.asarray(translation, float)
        return Primitive(
            self.kind,
            rotation @ self.a + translation,
            rotation @ self.b + translation,
            self.radius,
            rotation @ self.rotation if self.kind == BOX else np.eye(3),
            self.half.copy(),
        )

    def row(self) -> np.ndarray:
        """The kernels' row (15,): see :mod:`coopik.model.collision.distance`."""
        return row_of(self.kind, self.a, self.b, self.radius, self.rotation, self.half)

    def contains(self, points: np.ndarray, tol: float = 1e-12) -> np.ndarray:
        """Whether each of ``points`` (M, 3) [m] lies inside (within ``tol`` [m])."""
        points = np.atleast_2d(np.asarray(points, float))
        if self.kind == BOX:
            local = (points - self.a) @ self.rotation
            return np.all(np.abs(local) <= self.half + tol, axis=1)
        d = self.b - self.a
        dd = float(d @ d)
        t = np.clip((points - self.a) @ d / dd, 0.0, 1.0) if dd > 0 else np.zeros(len(points))
        closest = self.a + t[:, None] * d
        return np.linalg.norm(points - closest, axis=1) <= self.radius + tol


def row_of(
    kind: int, a: np.ndarray, b: np.ndarray, radius: float, rotation: np.ndarray, half: np.ndarray
) -> np.ndarray:
    """A kernels' row (15,) from a primitive's parts (see :class:`Primitive`)."""
    row = np.zeros(15)
    if kind == BOX:
        row[0:3] = a
        row[3:12] = np.asarray(rotation, float).reshape(9)
        row[12:15] = half
    else:
        row[0:3] = a
        row[3:6] = b
        row[6] = radius
    return row


def axial_capsule(t: np.ndarray, rho: np.ndarray) -> tuple[float, float, float]:
    """The least-volume capsule about an axis that holds points at heights ``t``, distances ``rho`` [m].

    Returns:
        ``(lo, hi, radius)``: the segment from height ``lo`` to ``hi`` on the axis, and the radius [m].
    """
    t, rho = np.asarray(t, float).ravel(), np.asarray(rho, float).ravel()
    r_min = float(rho.max())
    r_max = math.hypot(0.5 * float(t.max() - t.min()), r_min)  # a sphere about the middle holds them
    radii = np.linspace(r_min, r_max, _STEPS)
    lo, hi = np.empty(_STEPS), np.empty(_STEPS)
    rho2 = rho * rho
    block = max(1, _BLOCK // max(t.size, 1))  # radii at a time: a bounded (radii, points) array
    for s in range(0, _STEPS, block):
        r = radii[s : s + block, None]
        reach = np.sqrt(np.maximum(r * r - rho2, 0.0))
        hi[s : s + block] = (t - reach).max(axis=1)
        lo[s : s + block] = (t + reach).min(axis=1)
    sphere = lo >= hi  # a sphere anywhere in [hi, lo] holds them all
    lo[sphere] = hi[sphere] = 0.5 * (lo[sphere] + hi[sphere])
    # each radius cubed as a scalar, as the one-radius-at-a-time search did: numpy's array power
    # may take a vectorised path that differs in the last bit, and the fits must not move
    cubes = np.array([r**3 for r in radii])
    volume = math.pi * radii * radii * (hi - lo) + 4.0 / 3.0 * math.pi * cubes
    best = int(np.argmin(np.where(np.isnan(volume), math.inf, volume)))  # the first least one
    if not volume[best] < math.inf:
        return 0.0, 0.0, r_max
    return float(lo[best]), float(hi[best]), float(radii[best])


def _mesh_points(geometry: coal.CollisionGeometry) -> np.ndarray | None:
    if isinstance(geometry, coal.ConvexBase):
        return np.asarray(geometry.points(), float).reshape(-1, 3)
    if isinstance(geometry, coal.BVHModelBase):
        return np.asarray(geometry.vertices(), float).reshape(-1, 3)
    return None


def _point_capsule(points: np.ndarray) -> Primitive:
    """The capsule about the points' principal axis that holds them (the axis through the middle of their spread across it)."""
    centred = points - points.mean(axis=0)
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    axis = vt[0]
    # the axis line through the middle of the points' extent across it
    across = points - np.outer(points @ axis, axis)
    base = 0.5 * (across.min(axis=0) + across.max(axis=0))
    base = base - (base @ axis) * axis
    t = points @ axis
    rho = np.linalg.norm(across - base, axis=1)
    lo, hi, radius = axial_capsule(t, rho)
    return Primitive.capsule(base + lo * axis, base + hi * axis, radius)


def _point_box(points: np.ndarray) -> Primitive:
    """The box along the points' principal axes that holds them."""
    centred = points - points.mean(axis=0)
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    axes = vt.T if np.linalg.det(vt) > 0 else vt.T * np.array([1.0, 1.0, -1.0])
    local = points @ axes
    lo, hi = local.min(axis=0), local.max(axis=0)
    return Primitive.box(axes @ (0.5 * (lo + hi)), axes, 0.5 * (hi - lo))


def fit_points(points: np.ndarray) -> Primitive:
    """The smaller of the principal-axis capsule and box that hold ``points`` (V, 3) [m], hence their convex hull.

    For the meshes of obstacles and held objects (a table, a crate), which a box often holds far
    more tightly than a capsule; the links keep :func:`fit_primitive`'s capsules.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    capsule, box = _point_capsule(points), _point_box(points)
    return box if box.volume < capsule.volume else capsule


def fit_primitive(geometry: coal.CollisionGeometry, name: str = "") -> Primitive:
    """The primitive, in the shape's own frame, that contains the coal shape ``geometry``.

    Args:
        geometry: a coal Sphere, Capsule, Box, Cylinder, Cone, Convex or BVH mesh.
        name: the geometry object's name, for the error message.

    Raises:
        ModelError: a shape of another kind (a plane, an ellipsoid, an octree, ...).
    """
    z = np.array([0.0, 0.0, 1.0])
    if isinstance(geometry, coal.Sphere):
        return Primitive.capsule(np.zeros(3), np.zeros(3), geometry.radius)
    if isinstance(geometry, coal.Capsule):
        return Primitive.capsule(-geometry.halfLength * z, geometry.halfLength * z, geometry.radius)
    if isinstance(geometry, coal.Box):
        return Primitive.box(np.zeros(3), np.eye(3), np.asarray(geometry.halfSide, float))
    if isinstance(geometry, coal.Cylinder):
        h, r = geometry.halfLength, geometry.radius
        lo, hi, radius = axial_capsule(np.array([-h, h]), np.array([r, r]))
        return Primitive.capsule(lo * z, hi * z, radius)
    if isinstance(geometry, coal.Cone):  # base circle at -halfLength, apex at +halfLength
        h, r = geometry.halfLength, geometry.radius
        lo, hi, radius = axial_capsule(np.array([-h, h]), np.array([r, 0.0]))
        return Primitive.capsule(lo * z, hi * z, radius)
    points = _mesh_points(geometry)
    if points is not None and len(points):
        return _point_capsule(points)
    raise ModelError(f"collision geometry '{name}': no primitive fits a {type(geometry).__name__}")
