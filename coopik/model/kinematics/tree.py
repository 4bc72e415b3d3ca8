"""The kinematic tree of a Pinocchio model, flattened into arrays for compiled kernels."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin

from coopik.exceptions import UnsupportedJoint

__all__ = [
    "KinematicTree",
    "TreeArrays",
    "UnsupportedJoint",
    "PRISMATIC",
    "REVOLUTE_X",
    "REVOLUTE_Y",
    "REVOLUTE_Z",
    "REVOLUTE",
]

# Joint kinds of the kernel. Axis-aligned revolute joints get their own kinds because
# rotating two columns costs far less than a general Rodrigues product.
PRISMATIC = 0
REVOLUTE_X = 1
REVOLUTE_Y = 2
REVOLUTE_Z = 3
REVOLUTE = 4  # any other axis

# Pinocchio joint short names the compiled kernel covers, with their axis (None: read it
# from the joint model). Continuous joints (RUB*) have one angle in the decision vector,
# exactly like bounded revolute joints; only their q (cos, sin) differs.
_SUPPORTED = {
    "JointModelRX": (REVOLUTE_X, (1.0, 0.0, 0.0)),
    "JointModelRY": (REVOLUTE_Y, (0.0, 1.0, 0.0)),
    "JointModelRZ": (REVOLUTE_Z, (0.0, 0.0, 1.0)),
    "JointModelRUBX": (REVOLUTE_X, (1.0, 0.0, 0.0)),
    "JointModelRUBY": (REVOLUTE_Y, (0.0, 1.0, 0.0)),
    "JointModelRUBZ": (REVOLUTE_Z, (0.0, 0.0, 1.0)),
    "JointModelRevoluteUnaligned": (REVOLUTE, None),
    "JointModelRevoluteUnboundedUnaligned": (REVOLUTE, None),
    "JointModelPX": (PRISMATIC, (1.0, 0.0, 0.0)),
    "JointModelPY": (PRISMATIC, (0.0, 1.0, 0.0)),
    "JointModelPZ": (PRISMATIC, (0.0, 0.0, 1.0)),
    "JointModelPrismaticUnaligned": (PRISMATIC, None),
}


class TreeArrays(NamedTuple):
    """A :class:`KinematicTree` packed for the compiled kernels (few arguments: each costs call time)."""

    joint_ints: np.ndarray  # (nj, 6) int64: parent, kind, x_index, plain, spin, follower
    joint_reals: np.ndarray  # (nj, 17) float64: R0 row by row, p0 [m], axis, scale, offset
    frame_ints: np.ndarray  # (n_ee,) int64: the joint each end-effector frame hangs from (-1: universe)
    frame_reals: np.ndarray  # (n_ee, 12) float64: frame rotation row by row, frame translation [m]


# Multi-DOF joints as chains of 1-DOF nodes: (kind, axis, offset of the node's decision variable).
_X, _Y, _Z = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)
_MULTI_DOF = {
    "JointModelPlanar": ((PRISMATIC, _X, 0), (PRISMATIC, _Y, 1), (REVOLUTE_Z, _Z, 2)),
    "JointModelFreeFlyer": (
        (PRISMATIC, _X, 0),
        (PRISMATIC, _Y, 1),
        (PRISMATIC, _Z, 2),
        (REVOLUTE_Z, _Z, 5),
        (REVOLUTE_Y, _Y, 4),
        (REVOLUTE_X, _X, 3),
    ),
}


@dataclass(frozen=True)
class KinematicTree:
    """Arrays that describe a model's joints and end-effector frames.

    Joint j's world placement is ``oMj = oM(parent) * (R0_j, p0_j) * motion_j(q)``, with the
    motion a rotation about, or a translation along, ``axis_j`` in the joint frame.

    A node's value is ``x[x_index]``; a mimic follower's (``follower``) is
    ``scale * x[x_index] + offset``, with ``x_index`` its leader's column: followers are not
    decision variables, so the columns are numbered in the model's joint order without them.
    """

    parent: np.ndarray  # (nj,) int64: index of the parent joint, -1 for the universe
    kind: np.ndarray  # (nj,) int64: PRISMATIC, REVOLUTE_X/Y/Z or REVOLUTE (general axis)
    x_index: np.ndarray  # (nj,) int64: the joint's column in the decision vector (a follower: its leader's)
    R0: np.ndarray  # (nj, 3, 3) joint placement rotation in the parent joint frame
    p0: np.ndarray  # (nj, 3) joint placement translation [m]
    axis: np.ndarray  # (nj, 3) unit axis in the joint frame
    plain: np.ndarray  # (nj,) bool: R0 is the identity (skips a matrix product)
    spin: np.ndarray  # (nj,) bool: a leaf revolute joint whose frames lie on its axis (no effect on positions)
    ee_joint: np.ndarray  # (n_ee,) int64: joint index each end-effector frame hangs from (-1: universe)
    ee_R: np.ndarray  # (n_ee, 3, 3) frame placement rotation in its joint frame
    ee_p: np.ndarray  # (n_ee, 3) frame placement translation [m]
    follower: np.ndarray | None = None  # (nj,) bool: a mimic follower (None: no node is one)
    scale: np.ndarray | None = None  # (nj,) a follower's multiplier (1 for the others)
    offset: np.ndarray | None = None  # (nj,) a follower's offset [m or rad] (0 for the others)

    @classmethod
    def from_model(
        cls, model: pin.Model, frame_ids: list[int], mimic: Mapping[str, tuple[str, float, float]] | None = None
    ) -> KinematicTree:
        """Read the tree of ``model``; multi-DOF joints become chains of 1-DOF nodes.

        A planar joint is a prismatic x, a prismatic y and a revolute z node (its decision
        variables are the child frame's x, y, theta in the parent frame); a free-flyer is
        prismatic x, y, z then revolute z (yaw), y (pitch), x (roll): R = Rz Ry Rx, the URDF
        roll-pitch-yaw convention. The kernels then only ever see 1-DOF nodes.

        ``mimic`` maps a follower joint's name to ``(leader's name, multiplier, offset)``: both
        1-DOF joints of ``model``, the leader no follower itself (``CooperativeRobot`` resolves
        chains and checks this); the follower's node reads its leader's column.

        Raises:
            UnsupportedJoint: a joint type the kernel does not cover.
        """
        mimic = dict(mimic or {})
        # decision columns: the model's v indices without the followers' (1-DOF joints each)
        skipped = sorted(model.joints[model.getJointId(f)].idx_v for f in mimic)
        columns = {
            j: model.joints[j].idx_v - int(np.searchsorted(skipped, model.joints[j].idx_v))
            for j in range(1, model.njoints)
        }
        # lists while the nodes are collected, arrays after
        parent: Any
        kind: Any
        x_index: Any
        R0: Any
        p0: Any
        axes: Any
        parent, kind, x_index, R0, p0, axes, follows = [], [], [], [], [], [], []
        last = {0: -1}  # Pinocchio joint -> its last node (children hang from it)
        data = q_ref = None
        for j in range(1, model.njoints):
            joint = model.joints[j]
            name = joint.shortname()
            if name in _MULTI_DOF:
                nodes = _MULTI_DOF[name]
            elif name in _SUPPORTED:
                jkind, axis = _SUPPORTED[name]
                if axis is None:
                    # Not every unaligned joint exposes .axis to Python; its motion subspace, the
                    # joint's column of the local Jacobian, gives the axis for any of them.
                    if data is None:
                        data, q_ref = model.createData(), pin.neutral(model)
                    column = pin.computeJointJacobian(model, data, q_ref, j)[:, joint.idx_v]
                    axis = column[:3] if jkind == PRISMATIC else column[3:]
                nodes = ((jkind, axis, 0),)
            else:
                raise UnsupportedJoint(f"joint '{model.names[j]}' has type {name}", joint=model.names[j], kind=name)
            lead = mimic.get(model.names[j])
            for n, (jkind, axis, offset) in enumerate(nodes):
                parent.append(last[model.parents[j]] if n == 0 else len(parent) - 1)
                kind.append(jkind)
                if lead is None:
                    x_index.append(columns[j] + offset)
                    follows.append((False, 1.0, 0.0))
                else:
                    x_index.append(columns[model.getJointId(lead[0])])
                    follows.append((True, float(lead[1]), float(lead[2])))
                # the joint's placement goes on its first node; the others sit on their predecessor
                R0.append(model.jointPlacements[j].rotation if n == 0 else np.eye(3))
                p0.append(model.jointPlacements[j].translation if n == 0 else np.zeros(3))
                axes.append(np.asarray(axis, dtype=float) / np.linalg.norm(axis))
            last[j] = len(parent) - 1
        nj = len(parent)
        parent = np.array(parent, dtype=np.int64)
        kind = np.array(kind, dtype=np.int64)
        x_index = np.array(x_index, dtype=np.int64)
        R0, p0, axes = np.array(R0).reshape(nj, 3, 3), np.array(p0).reshape(nj, 3), np.array(axes).reshape(nj, 3)
        frames = [model.frames[f] for f in frame_ids]
        has_child = np.zeros(nj, dtype=bool)
        for i in range(nj):
            if parent[i] >= 0:
                has_child[parent[i]] = True
        spin = np.zeros(nj, dtype=np.bool_)
        for i in range(nj):
            if kind[i] != PRISMATIC and not has_child[i]:
                offsets = [f.placement.translation for f in frames if last[f.parentJoint] == i]
                spin[i] = all(np.linalg.norm(np.cross(axes[i], p)) < 1e-12 for p in offsets)
        return cls(
            parent=parent,
            kind=kind,
            x_index=x_index,
            R0=R0,
            p0=p0,
            axis=axes,
            plain=np.array([np.array_equal(R, np.eye(3)) for R in R0], dtype=np.bool_),
            spin=spin,
            ee_joint=np.array([last[f.parentJoint] for f in frames], dtype=np.int64),
            ee_R=np.array([f.placement.rotation for f in frames]).reshape(-1, 3, 3),
            ee_p=np.array([f.placement.translation for f in frames]).reshape(-1, 3),
            follower=np.array([f[0] for f in follows], dtype=np.bool_),
            scale=np.array([f[1] for f in follows], dtype=float).reshape(nj),
            offset=np.array([f[2] for f in follows], dtype=float).reshape(nj),
        )

    def arrays(self) -> TreeArrays:
        """The tree packed for the compiled kernels (see :class:`TreeArrays`)."""
        nj = self.parent.shape[0]
        follower = self.follower if self.follower is not None else np.zeros(nj, dtype=np.bool_)
        scale = self.scale if self.scale is not None else np.ones(nj)
        offset = self.offset if self.offset is not None else np.zeros(nj)
        joint_ints = np.ascontiguousarray(
            np.column_stack([self.parent, self.kind, self.x_index, self.plain, self.spin, follower]).astype(np.int64)
        )
        joint_reals = np.ascontiguousarray(
            np.hstack([self.R0.reshape(nj, 9), self.p0, self.axis, scale[:, None], offset[:, None]])
        )
        frame_reals = np.ascontiguousarray(np.hstack([self.ee_R.reshape(-1, 9), self.ee_p]))
        return TreeArrays(joint_ints, joint_reals, np.ascontiguousarray(self.ee_joint), frame_reals)
