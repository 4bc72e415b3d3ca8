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
from dataclasses import replace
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
from coopik.model.collision.fitting import fit_points
from coopik.model.collision.geometry import CollisionObject, collision_geometry, collision_objects
from coopik.model.collision.obstacles import Obstacle
from coopik.model.collision.pairs import OBJECT, CollisionPair, collision_pairs
from coopik.model.collision.reference import coal_distances, pinocchio_gradients, pinocchio_world

if TYPE_CHECKING:
    from coopik.model.robot import CooperativeRobot

__all__ = ["CollisionArrays", "CollisionModel", "joint_nodes", "grasping_joints", "ObjectPoses"]

ObjectPoses = tuple[np.ndarray, np.ndarray]  # the held object's rotations (N, 3, 3) and origins (N, 3) [m]


_SCREENED = 16  # configurations every pair is measured in by always_colliding before the rest


class CollisionArrays(NamedTuple):
    """The collision model packed for the kernels of :mod:`coopik.model.collision.clearance`."""

    obj_ints: np.ndarray  # (n_obj, 2) int64: kind (CAPSULE, BOX), node of the compiled tree (-1: the world)
    obj_reals: np.ndarray  # (n_obj, 15) float64: the primitive's row in its node's frame [m]
    pairs: np.ndarray  # (n_pairs, 2) int64: the objects of each checked pair


def grasping_joints(model: pin.Model, frames: Sequence[str], carrying: Iterable[int]) -> set[int]:
    """The joints whose objects touch a held object by the grasp: never checked against it.

    For each end-effector frame: its joint (the gripper's link and everything welded to it, the
    locked fingers included), every joint below it (fingers that move), and the nearest joint
    above it among ``carrying`` (the joints that carry geometry): the link the gripper is
    mounted on, which touches the gripper at the joint.
    """
    carrying = set(int(j) for j in carrying)
    out: set[int] = set()
    for name in frames:
        j = int(model.frames[model.getFrameId(name)].parentJoint)
        out.add(j)
        out.update(k for k in range(1, model.njoints) if j in _ancestors(model, k))
        parent = model.parents[j] if j else 0
        while parent != 0 and parent not in carrying:
            parent = model.parents[parent]
        out.add(parent)
    out.discard(0)
    return out


def _ancestors(model: pin.Model, joint: int) -> set[int]:
    out = set()
    while joint != 0:
        joint = model.parents[joint]
        out.add(joint)
    return out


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
        obstacles: Sequence[Obstacle] = (),
        held: Obstacle | None = None,
    ):
        """Build from a robot loaded from a URDF or xacro.

        Args:
            robot: the robot; its reduced model's joints carry the objects.
            disabled: ``(link_a, link_b)`` pairs never checked.
            srdf: an SRDF file whose ``<disable_collisions>`` entries are added to ``disabled``.
            obstacles: shapes fixed in the world, checked against every link (``obstacle_<k>``
                unless named).
            held: the carried object's shape, in the object's frame (``object`` unless
                named): checked against the obstacles and every link but those of
                :func:`grasping_joints` for the robot's end effectors. Its placement at each
                point comes with the configurations (``poses`` of the methods below).

        Raises:
            ModelError: a robot without a URDF, collision geometry that cannot be loaded, or a
                shape no primitive fits.
            FrameNotFound: a disabled pair names a link the model does not have.
            InputError: an SRDF file that cannot be read or parsed, or a mesh that cannot be read.
        """
        self.robot = robot
        self.model = robot.model
        self.geometry = collision_geometry(robot)
        self.n_links = len(self.geometry.geometryObjects)  # the URDF's objects come first
        extra = [o.geometry_object(f"obstacle_{k}") for k, o in enumerate(obstacles)]
        if held is not None:
            extra.append(held.geometry_object("object"))
        for geom in extra:
            self.geometry.addGeometryObject(geom)
        self.obstacles, self.held_shape = tuple(obstacles), held
        self.objects: list[CollisionObject] = collision_objects(self.model, self.geometry)
        for k, shape in enumerate([*obstacles] + ([held] if held is not None else [])):
            self.objects[self.n_links + k] = _named(self.objects[self.n_links + k], shape)
        self.held = len(self.objects) - 1 if held is not None else None  # the object's index
        fixed = self.objects if self.held is None else self.objects[: self.held]
        self.pairs: list[CollisionPair] = collision_pairs(self.model, fixed, disabled, srdf, links=self.n_links)
        if self.held is not None:
            self.pairs += self._held_pairs()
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

    def _held_pairs(self) -> list[CollisionPair]:
        """The held object against the obstacles and every link but the grasping ones."""
        held = self.objects[self.held]
        skip = grasping_joints(self.model, self.robot.end_effectors, (o.joint for o in self.objects))
        return [
            CollisionPair(o.index, held.index, (o.link, held.link), OBJECT)
            for o in self.objects[: self.held]
            if o.joint not in skip
        ]

    @property
    def grasped_links(self) -> list[str]:
        """The links never checked against the held object (their contact with it is the grasp)."""
        skip = grasping_joints(self.model, self.robot.end_effectors, (o.joint for o in self.objects))
        return sorted({o.link for o in self.objects[: self.n_links] if o.joint in skip})

    def arrays_at(self, rotation: np.ndarray, position: np.ndarray) -> CollisionArrays:
        """The kernels' arrays with the held object placed at ``rotation`` (3, 3), ``position`` (3,) [m]."""
        if self.held is None:
            return self.arrays
        reals = self.arrays.obj_reals.copy()
        reals[self.held] = self.objects[self.held].primitive.moved(rotation, position).row()
        return self.arrays._replace(obj_reals=reals)

    def _each(self, X: np.ndarray, poses: ObjectPoses | None, call) -> list | None:
        """``call(x (1, D), arrays)`` per configuration when the held object moves with them, else None."""
        if self.held is None or poses is None:
            return None
        rotations, positions = poses
        return [call(X[n : n + 1], self.arrays_at(rotations[n], positions[n])) for n in range(X.shape[0])]

    @property
    def n_pairs(self) -> int:
        """Number of checked pairs."""
        return len(self.pairs)

    def pair_kinds(self) -> np.ndarray:
        """Each pair's label (n_pairs,): ``"within"``, ``"between"``, ``"world"`` or ``"object"``."""
        return np.array([p.kind for p in self.pairs], dtype=object)

    def _population(self, X: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(self.robot.check_population(np.atleast_2d(X)), dtype=float)

    def world_rows(self, X: np.ndarray, poses: ObjectPoses | None = None) -> np.ndarray:
        """The primitives' rows in the world (N, n_obj, 15) for X (N, D) (see :mod:`~coopik.model.collision.distance`).

        ``poses``: the held object's pose per configuration (without it, it stays at the origin).
        """
        X = self._population(X)
        if self.compiled:
            rows = object_rows(X, *self._tree(), self.arrays.obj_ints, self.arrays.obj_reals)
        else:
            rows = pinocchio_world(self.model, self.geometry, self._local_rows, self._kinds, X, self.robot.to_q)
        if self.held is not None and poses is not None:  # a world-fixed row is copied as it is: set it per point
            for n in range(X.shape[0]):
                rows[n, self.held] = self.arrays_at(poses[0][n], poses[1][n]).obj_reals[self.held]
        return rows

    def clearances(self, X: np.ndarray, poses: ObjectPoses | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Clearance (N,) [m] (least signed distance over the pairs) and closest pair (N,) for X (N, D)."""
        distance, pair, _ = self._evaluate(self._population(X), False, poses)
        return distance, pair

    def clearance_gradients(
        self, X: np.ndarray, poses: ObjectPoses | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Clearance (N,) [m], closest pair (N,) and d clearance / dx (N, D) (the closest pair's) for X (N, D)."""
        return self._evaluate(self._population(X), True, poses)

    def pair_distances(
        self, X: np.ndarray, poses: ObjectPoses | None = None, among: np.ndarray | None = None
    ) -> np.ndarray:
        """Signed distance [m] of every checked pair (N, n_pairs) for X (N, D).

        ``among``: indices of the pairs to measure (default: all); the columns are theirs, in that order.
        """
        X = self._population(X)
        pairs = self.arrays.pairs if among is None else np.ascontiguousarray(self.arrays.pairs[among])
        if self.compiled:
            tree = self._tree()
            each = self._each(X, poses, lambda x, arrays: pair_distances(x, *tree, *arrays._replace(pairs=pairs)))
            return pair_distances(X, *tree, *self.arrays._replace(pairs=pairs)) if each is None else np.vstack(each)
        return world_pair_distances(self.world_rows(X, poses), self._kinds, pairs)

    def closest_points(
        self, X: np.ndarray, poses: ObjectPoses | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Clearance (N,) [m], closest pair (N,) and its witness points (N, 2, 3) [m] for X (N, D).

        ``points[:, 0]`` lies on the pair's first object, ``points[:, 1]`` on its second; they
        are the closest points of the two primitives (the deepest ones where they overlap).
        """
        distance, pair, witness = world_clearances(self.world_rows(X, poses), self._kinds, self.arrays.pairs)
        return distance, pair, witness[:, :6].reshape(-1, 2, 3)

    def placed_geometry(self, rotation: np.ndarray | None = None, position: np.ndarray | None = None):
        """The GeometryModel with the held object at ``rotation``, ``position`` (for coal's reference distances)."""
        if self.held is None or rotation is None:
            return self.geometry
        geometry = self.geometry.copy()
        pose = pin.SE3(np.asarray(rotation, dtype=float), np.asarray(position, dtype=float))
        geometry.geometryObjects[self.held].placement = pose * self.held_shape.placement
        return geometry

    def reference_distances(self, X: np.ndarray, poses: ObjectPoses | None = None) -> np.ndarray:
        """Coal's signed distance [m] of every checked pair's true shapes (N, n_pairs) for X (N, D): the reference.

        The compiled distances (:meth:`pair_distances`) never exceed these: their primitives
        hold the shapes. Meshes are coal's triangle meshes (a distance of 0 where they meet).
        """
        X = self._population(X)
        out = np.empty((X.shape[0], self.n_pairs))
        for n, x in enumerate(X):
            placed = self.geometry if poses is None else self.placed_geometry(poses[0][n], poses[1][n])
            out[n] = coal_distances(self.model, placed, self.pairs, self.robot.to_q(x))
        return out

    def _tree(self) -> tuple[np.ndarray, np.ndarray]:
        tree = self.robot.tree_arrays
        return tree.joint_ints, tree.joint_reals

    def _evaluate(
        self, X: np.ndarray, gradients: bool, poses: ObjectPoses | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        if self.compiled:
            each = self._each(X, poses, lambda x, arrays: clearances(x, *self._tree(), *arrays, gradients))
            if each is None:
                return clearances(X, *self._tree(), *self.arrays, gradients)
            return tuple(np.concatenate(parts) for parts in zip(*each))
        distance, pair, witness = world_clearances(self.world_rows(X, poses), self._kinds, self.arrays.pairs)
        if not gradients:
            return distance, pair, np.zeros((0, X.shape[1]))
        joints = [o.joint for o in self.objects]
        robot = self.robot
        return (
            distance,
            pair,
            pinocchio_gradients(self.model, joints, self.arrays.pairs, X, pair, witness, robot.to_q, robot.tangent_map),
        )

    def always_colliding(
        self, X: np.ndarray, margin: float = 0.0, among: np.ndarray | None = None
    ) -> list[CollisionPair]:
        """The pairs closer than ``margin`` [m] in every configuration of ``X`` (N, D).

        Candidates for ``disabled``: links that overlap wherever the joints go (a hub inside its
        mount, two links meeting at one joint), as a setup assistant finds them by sampling.
        ``among``: indices of the pairs to consider, in the order returned, or a mask over them
        (default: all, in order).
        """
        X = self._population(X)
        if among is None:
            candidates = np.arange(self.n_pairs)
        else:  # indices, or a mask over the pairs (as pair_distances takes both)
            among = np.asarray(among)
            candidates = np.flatnonzero(among) if among.dtype == bool else among.astype(np.int64)
        # Nearly every pair is apart in one of the first few configurations: only the rest are
        # measured in all of them (a team's thousands of pairs cost 20x less, the same answer).
        for rows in (X[:_SCREENED], X[_SCREENED:]):
            if candidates.size == 0 or rows.shape[0] == 0:
                break
            candidates = candidates[np.all(self.pair_distances(rows, among=candidates) < margin, axis=0)]
        return [self.pairs[i] for i in candidates]

    def __repr__(self) -> str:
        kinds = self.pair_kinds()
        counts = ", ".join(
            f"{k}: {int(np.sum(kinds == k))}" for k in ("within", "between", "world", OBJECT) if np.any(kinds == k)
        )
        return f"CollisionModel(objects={len(self.objects)}, pairs={self.n_pairs} ({counts}), compiled={self.compiled})"


def _named(obj: CollisionObject, shape: Obstacle) -> CollisionObject:
    """An obstacle's or the held object's entry: its own name as its link, a mesh fitted by :func:`fit_points`."""
    if shape.kind != "mesh":
        return replace(obj, link=obj.name)
    local = fit_points(shape.mesh_data()[0])
    placement = shape.placement
    return replace(obj, link=obj.name, local=local, primitive=local.moved(placement.rotation, placement.translation))
