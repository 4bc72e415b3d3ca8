"""The collision geometry of a robot: Pinocchio's GeometryModel and one fitted primitive per object.

The geometry model is built on the robot's reduced model (``robot.model``, the joints off the
end-effector chains locked), so that every object hangs from a joint the kinematics moves:
``geom.parentJoint`` is a joint of ``robot.model``, ``geom.placement`` the object's placement in
that joint's frame. Each object's primitive (:func:`~coopik.model.collision.fitting.fit_primitive`) is
then expressed in its joint's frame, ready for placements from the forward kinematics.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from coopik.exceptions import ModelError
from coopik.model.collision.fitting import Primitive, fit_primitive

if TYPE_CHECKING:
    from coopik.model.robot import CooperativeRobot

__all__ = ["CollisionObject", "collision_geometry", "collision_objects", "robot_roots"]


@dataclass(frozen=True)
class CollisionObject:
    """One collision geometry object and the primitive that stands for it."""

    index: int  # the object's index in the GeometryModel
    name: str  # the geometry object's name, e.g. "mm1_arm_link_2_0"
    link: str  # the URDF link it belongs to (its parent frame's name)
    joint: int  # the Pinocchio joint of robot.model it moves with (0: fixed in the world)
    robot: int  # the joint at the root of its robot's subtree (0: fixed in the world)
    local: Primitive  # the primitive in the geometry object's own frame
    primitive: Primitive  # the same primitive in the joint's frame


def collision_geometry(robot: CooperativeRobot) -> pin.GeometryModel:
    """The collision GeometryModel of ``robot`` on its reduced model (``package://`` resolved).

    Raises:
        ModelError: a robot built from a bare Pinocchio model (no URDF), or a URDF whose collision
            geometry cannot be loaded.
    """
    source = getattr(robot, "source", None)
    if source is None:
        raise ModelError("this robot was built from a bare Pinocchio model and has no collision geometry")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            return pin.buildGeomFromUrdfString(
                robot.model, source.xml, pin.GeometryType.COLLISION, package_dirs=source.package_dirs
            )
        except Exception as err:
            raise ModelError(f"{source.origin}: could not load the collision geometry: {err}") from None


def robot_roots(model: pin.Model) -> np.ndarray:
    """For every joint of ``model``, the joint at the root of its subtree (0 for the universe).

    Each subtree hanging from the root is one robot (a team's members, the youBots of a pair);
    a dual-arm robot on one torso is one subtree.
    """
    roots = np.zeros(model.njoints, dtype=np.int64)
    for j in range(1, model.njoints):
        parent = model.parents[j]
        roots[j] = j if parent == 0 else roots[parent]
    return roots


def collision_objects(model: pin.Model, geometry: pin.GeometryModel) -> list[CollisionObject]:
    """The objects of ``geometry`` with their fitted primitives, in the GeometryModel's order.

    Raises:
        ModelError: an object whose shape no primitive fits (see
            :func:`~coopik.model.collision.fitting.fit_primitive`).
    """
    roots = robot_roots(model)
    objects = []
    for k, geom in enumerate(geometry.geometryObjects):
        local = fit_primitive(geom.geometry, geom.name)
        placement = geom.placement
        objects.append(
            CollisionObject(
                index=k,
                name=geom.name,
                link=model.frames[geom.parentFrame].name,
                joint=int(geom.parentJoint),
                robot=int(roots[geom.parentJoint]),
                local=local,
                primitive=local.moved(placement.rotation, placement.translation),
            )
        )
    return objects
