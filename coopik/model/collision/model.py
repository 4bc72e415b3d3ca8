"""CollisionModel: a robot's collision primitives, checked pairs and compiled clearance in one object.

Built from a :class:`~coopik.model.robot.CooperativeRobot` loaded from a URDF: its collision
GeometryModel (:mod:`~coopik.model.collision.geometry`), one fitted primitive per object
(:mod:`~coopik.model.collision.fitting`), the checked pairs (:mod:`~coopik.model.collision.pairs`), packed
for the kernels of :mod:`~coopik.model.collision.clearance`. With the compiled kinematics the objects
are placed by the same FK pass as the end effectors (each Pinocchio joint of ``robot.model``
is the last node of its chain of 1-DOF nodes); on the Pinocchio backend they are placed by
``pin.updateGeometryPlacements`` (:mod:`~coopik.model.collision.reference`), one configuration at a time.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
import pinocchio as pin

from coopik.model.collision.clearance import (
    clearances,
    object_rows,
    pair_distances,
    world_clearances,
    world_pair_distances,
)
from coopik.model.collision.geometry import CollisionObject, collision_geometry, collision_objects
from coopik.model.collision.pairs import CollisionPair, collision_pairs
from coopik.model.collision.reference import pinocchio_gradients, pinocchio_world

if TYPE_CHECKING:
    from coopik.model.robot import CooperativeRobot

__all__ = ["CollisionArrays", "CollisionModel", "joint_nodes"]


class CollisionArrays(NamedTuple):
    """The collision model packed for the kernels of :mod:`coopik.model.collision.clearance`."""

    obj_ints: np.ndarray  # (n_obj, 2) int64: kind (CAPSULE, BOX), node of the compiled tree (-1: the world)
    obj_reals: np.ndarray  # (n_obj, 15) float64: the primitive's row in its node's frame [m]
    pairs: np.ndarray  # (n_pairs, 2) int64: the objects of each checked pair


def joint_nodes(model: pin.Model) -> np.ndarray:
    """For each joint of ``model``, its last node in the compiled tree (-1 for the universe).

    :class:`~coopik.model.kinematics.KinematicTree` turns joint j into ``nv_j`` nodes of one DOF, in
    joint order, the last one carrying the joint's frame.
    """
    nodes = np.full(model.njoints, -1, dtype=np.int64)
    for j in range(1, model.njoints):
        nodes[j] = model.joints[j].idx_v + model.joints[j].nv - 1
    return nodes


class CollisionModel:
    """The collision model of a robot: objects, checked pairs, and batched clearances.

    Example:
        >>> robot = coopik.CooperativeRobot.youbots()
        >>> collision = CollisionModel(robot, srdf="coop_youbots.srdf")
        >>> distance, pair, gradient = collision.clearance_gradients(X)   # (N,), (N,), (N, D)
        >>> collision.pairs[pair[0]].name
    """

    def __init__(
        self,
        robot: CooperativeRobot,
        *,
        disabled: Iterable[Sequence[str]] = (),
        srdf: str | Path | None = None,
    ):
        """Build from a robot loaded from a URDF or xacro.

        Args:
            robot: the robot; its reduced model's joints carry the objects.
            disabled: ``(link_a, link_b)`` pairs never checked.
            srdf: an SRDF file whose ``<disable_collisions>`` entries are added to ``disabled``.

        Raises:
            ModelError: a robot without a URDF, collision geometry that cannot be loaded, or a
                shape no primitive fits.
            FrameNotFound: a disabled pair names a link the model does not have.
            InputError: an SRDF file that cannot be read or parsed.
        """
        self.robot = robot
        self.model = robot.model
        self.geometry = collision_geometry(robot)
        self.objects: list[CollisionObject] = collision_objects(self.model, self.geometry)
        self.pairs: list[CollisionPair] = collision_pairs(self.model, self.objects, disabled, srdf)
        nodes = joint_nodes(self.model)
        tree = robot.tree_arrays
        # the compiled tree must hold one node per velocity DOF for the joint-node map to hold
        self.compiled = tree is not None and tree.joint_ints.shape[0] == self.model.nv
        self.arrays = CollisionArrays(
            np.array([[o.primitive.kind, nodes[o.joint]] for o in self.objects], dtype=np.int64).reshape(-1, 2),
            np.array([o.primitive.row() for o in self.objects], dtype=float).reshape(-1, 15),
            np.array([[p.first, p.second] for p in self.pairs], dtype=np.int64).reshape(-1, 2),
        )
        self._kinds = np.ascontiguousarray(self.arrays.obj_ints[:, 0])
        self._local_rows = np.array([o.local.row() for o in self.objects], dtype=float).reshape(-1, 15)

    @property
    def n_pairs(self) -> int:
        """Number of checked pairs."""
        return len(self.pairs)

    def pair_kinds(self) -> np.ndarray:
        """Each pair's label (n_pairs,): ``"within"``, ``"between"`` or ``"world"``."""
        return np.array([p.kind for p in self.pairs], dtype=object)

    def _population(self, X: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(self.robot.check_population(np.atleast_2d(X)), dtype=float)

    def world_rows(self, X: np.ndarray) -> np.ndarray:
        """The primitives' rows in the world (N, n_obj, 15) for X (N, D) (see :mod:`~coopik.model.collision.distance`)."""
        X = self._population(X)
        if self.compiled:
            return object_rows(X, *self._tree(), self.arrays.obj_ints, self.arrays.obj_reals)
        return pinocchio_world(self.model, self.geometry, self._local_rows, self._kinds, X, self.robot.to_q)

    def clearances(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Clearance (N,) [m] (least signed distance over the pairs) and closest pair (N,) for X (N, D)."""
        distance, pair, _ = self._evaluate(self._population(X), False)
        return distance, pair

    def clearance_gradients(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Clearance (N,) [m], closest pair (N,) and d clearance / dx (N, D) (the closest pair's) for X (N, D)."""
        return self._evaluate(self._population(X), True)

    def pair_distances(self, X: np.ndarray) -> np.ndarray:
        """Signed distance [m] of every checked pair (N, n_pairs) for X (N, D)."""
        X = self._population(X)
        if self.compiled:
            return pair_distances(X, *self._tree(), *self.arrays)
        return world_pair_distances(self.world_rows(X), self._kinds, self.arrays.pairs)

    def closest_points(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Clearance (N,) [m], closest pair (N,) and its witness points (N, 2, 3) [m] for X (N, D).

        ``points[:, 0]`` lies on the pair's first object, ``points[:, 1]`` on its second; they
        are the closest points of the two primitives (the deepest ones where they overlap).
        """
        distance, pair, witness = world_clearances(self.world_rows(X), self._kinds, self.arrays.pairs)
        return distance, pair, witness[:, :6].reshape(-1, 2, 3)

    def _tree(self) -> tuple[np.ndarray, np.ndarray]:
        tree = self.robot.tree_arrays
        return tree.joint_ints, tree.joint_reals

    def _evaluate(self, X: np.ndarray, gradients: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if self.compiled:
            return clearances(X, *self._tree(), *self.arrays, gradients)
        distance, pair, witness = world_clearances(self.world_rows(X), self._kinds, self.arrays.pairs)
        if not gradients:
            return distance, pair, np.zeros((0, X.shape[1]))
        joints = [o.joint for o in self.objects]
        robot = self.robot
        return (
            distance,
            pair,
            pinocchio_gradients(self.model, joints, self.arrays.pairs, X, pair, witness, robot.to_q, robot.tangent_map),
        )

    def always_colliding(self, X: np.ndarray, margin: float = 0.0) -> list[CollisionPair]:
        """The pairs closer than ``margin`` [m] in every configuration of ``X`` (N, D).

        Candidates for ``disabled``: links that overlap wherever the joints go (a hub inside its
        mount, two links meeting at one joint), as a setup assistant finds them by sampling.
        """
        distances = self.pair_distances(X)
        return [p for p, always in zip(self.pairs, np.all(distances < margin, axis=0)) if always]

    def __repr__(self) -> str:
        kinds = self.pair_kinds()
        counts = ", ".join(
            f"{k}: {int(np.sum(kinds == k))}" for k in ("within", "between", "world") if np.any(kinds == k)
        )
        return f"CollisionModel(objects={len(self.objects)}, pairs={self.n_pairs} ({counts}), compiled={self.compiled})"
