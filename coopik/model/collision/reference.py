"""Pinocchio and coal as the reference and fallback of the compiled clearance.

- :func:`pinocchio_world`: the primitives placed by ``pin.updateGeometryPlacements`` (the
  fallback for robots on the Pinocchio kinematics backend, and the compiled placements' check).
- :func:`pinocchio_gradients`: the closest pair's gradient from Pinocchio's joint Jacobians.
- :func:`coal_distances`: coal's signed distances of the true shapes (cylinders, meshes, ...)
  of the checked pairs, which the fitted primitives' distances never exceed.
- :func:`with_pairs`: a copy of the GeometryModel holding the checked pairs, for
  ``pin.computeDistances``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import coal
import numpy as np
import pinocchio as pin

from coopik.model.collision.distance import BOX
from coopik.model.collision.pairs import CollisionPair

__all__ = ["pinocchio_world", "pinocchio_gradients", "coal_distances", "with_pairs"]


def _moved_row(kind: int, row: np.ndarray, rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    out = row.copy()
    if kind == BOX:
        out[0:3] = rotation @ row[0:3] + translation
        out[3:12] = (rotation @ row[3:12].reshape(3, 3)).reshape(9)
    else:
        out[0:3] = rotation @ row[0:3] + translation
        out[3:6] = rotation @ row[3:6] + translation
    return out


def pinocchio_world(
    model: pin.Model,
    geometry: pin.GeometryModel,
    local_rows: np.ndarray,
    kinds: np.ndarray,
    X: np.ndarray,
    to_q: Callable[[np.ndarray], np.ndarray],
) -> np.ndarray:
    """Rows (N, n_obj, 15) of the primitives in the world for X (N, D), placed by Pinocchio.

    Args:
        model: the model the geometry hangs from.
        geometry: its collision GeometryModel.
        local_rows: (n_obj, 15) each primitive's row in its geometry object's own frame.
        kinds: (n_obj,) CAPSULE or BOX.
        X: the configurations (decision vectors).
        to_q: decision vector -> Pinocchio configuration of ``model``.
    """
    data, gdata = model.createData(), pin.GeometryData(geometry)
    out = np.empty((X.shape[0], len(local_rows), 15))
    for n, x in enumerate(X):
        pin.updateGeometryPlacements(model, data, geometry, gdata, to_q(x))
        for k, row in enumerate(local_rows):
            placement = gdata.oMg[k]
            out[n, k] = _moved_row(int(kinds[k]), row, placement.rotation, placement.translation)
    return out


def pinocchio_gradients(
    model: pin.Model,
    joints: Sequence[int],
    pairs: np.ndarray,
    X: np.ndarray,
    index: np.ndarray,
    witness: np.ndarray,
    to_q: Callable[[np.ndarray], np.ndarray],
    tangent_map: Callable[[np.ndarray], np.ndarray],
) -> np.ndarray:
    """The gradient d clearance / dx (N, D) of the closest pairs, from Pinocchio's joint Jacobians.

    Args:
        model: the model the objects hang from.
        joints: each object's joint in ``model``.
        pairs: (n_pairs, 2) the objects of each pair.
        X: (N, D) the configurations.
        index: (N,) the closest pair of each (-1: none, a zero gradient).
        witness: (N, 9) its witness points and normal (see :mod:`~coopik.model.collision.distance`).
        to_q: decision vector -> configuration.
        tangent_map: decision vector -> (nv, D) velocity per unit change of x.
    """
    data = model.createData()
    grad = np.zeros(X.shape)
    for n, x in enumerate(X):
        if index[n] < 0:
            continue
        pin.computeJointJacobians(model, data, to_q(x))
        normal = witness[n, 6:9]
        g = np.zeros(model.nv)
        for sign, obj, point in (
            (-1.0, pairs[index[n], 0], witness[n, 0:3]),
            (1.0, pairs[index[n], 1], witness[n, 3:6]),
        ):
            j = int(joints[obj])
            if j == 0:
                continue
            J = pin.getJointJacobian(model, data, j, pin.LOCAL_WORLD_ALIGNED)
            lever = np.cross(point - data.oMi[j].translation, normal)
            g += sign * (normal @ J[:3] + lever @ J[3:])
        grad[n] = g @ tangent_map(x)
    return grad


def coal_distances(
    model: pin.Model, geometry: pin.GeometryModel, pairs: Sequence[CollisionPair], q: np.ndarray
) -> np.ndarray:
    """The signed distance [m], by coal, of each pair's true shapes at configuration ``q`` (n_pairs,)."""
    data, gdata = model.createData(), pin.GeometryData(geometry)
    pin.updateGeometryPlacements(model, data, geometry, gdata, q)
    out = np.empty(len(pairs))
    request = coal.DistanceRequest()
    for i, pair in enumerate(pairs):
        result = coal.DistanceResult()
        transforms = []
        for k in (pair.first, pair.second):
            placement = gdata.oMg[k]
            transforms.append(coal.Transform3s(placement.rotation, placement.translation))
        out[i] = coal.distance(
            geometry.geometryObjects[pair.first].geometry,
            transforms[0],
            geometry.geometryObjects[pair.second].geometry,
            transforms[1],
            request,
            result,
        )
    return out


def with_pairs(geometry: pin.GeometryModel, pairs: Sequence[CollisionPair]) -> pin.GeometryModel:
    """A copy of ``geometry`` whose collision pairs are ``pairs`` (for ``pin.computeDistances``)."""
    copy = geometry.copy()
    copy.removeAllCollisionPairs()
    for pair in pairs:
        copy.addCollisionPair(pin.CollisionPair(pair.first, pair.second))
    return copy
