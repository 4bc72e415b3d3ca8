"""Collision geometry and clearance: fitted primitives, checked pairs, compiled signed distances.

The robot's URDF collision geometry (Pinocchio's GeometryModel, coal shapes) is the reference;
the kernels work on one conservative primitive per object (capsule, sphere or box, each holding
its shape), so a clearance they find is never larger than the true geometry's.

The modules: :mod:`~coopik.model.collision.geometry` (the GeometryModel of a robot, its objects),
:mod:`~coopik.model.collision.fitting` (the primitive of each shape), :mod:`~coopik.model.collision.pairs`
(which pairs are checked, SRDF entries), :mod:`~coopik.model.collision.distance` (the signed
distance of two primitives: :mod:`~coopik.model.collision.segments` for capsules and spheres,
:mod:`~coopik.model.collision.boxes` for boxes, on :mod:`~coopik.model.collision.vectors`),
:mod:`~coopik.model.collision.clearance` (batched clearance and its gradient),
:mod:`~coopik.model.collision.reference` (Pinocchio and coal, reference and fallback),
:mod:`~coopik.model.collision.obstacles` (:class:`Obstacle`: world obstacles and the held
object's shape, more objects of the model) and :mod:`~coopik.model.collision.model`
(:class:`CollisionModel`, all of it for one robot).
"""

from coopik._core import numba_cache as _numba_cache  # noqa: F401  (first: importing it sets numba's cache folder, before any kernel)

# isort: split
from coopik.model.collision.distance import BOX, CAPSULE
from coopik.model.collision.fitting import Primitive, fit_primitive
from coopik.model.collision.geometry import CollisionObject, collision_geometry, collision_objects
from coopik.model.collision.model import CollisionArrays, CollisionModel
from coopik.model.collision.obstacles import Obstacle
from coopik.model.collision.pairs import (
    BETWEEN,
    OBJECT,
    WITHIN,
    WORLD,
    CollisionPair,
    collision_pairs,
    parse_srdf,
    read_srdf,
)

__all__ = [
    "BOX",
    "CAPSULE",
    "BETWEEN",
    "WITHIN",
    "WORLD",
    "OBJECT",
    "CollisionArrays",
    "CollisionModel",
    "CollisionObject",
    "CollisionPair",
    "Obstacle",
    "Primitive",
    "collision_geometry",
    "collision_objects",
    "collision_pairs",
    "fit_primitive",
    "parse_srdf",
    "read_srdf",
]
