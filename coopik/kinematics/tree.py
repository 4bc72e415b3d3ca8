"""The kinematic tree of a Pinocchio model, flattened into arrays for compiled kernels."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

__all__ = ["KinematicTree", "UnsupportedJoint", "REVOLUTE", "PRISMATIC"]

REVOLUTE = 0
PRISMATIC = 1

# Pinocchio joint short names the compiled kernel covers, with their axis (None: read it
# from the joint model). Continuous joints (RUB*) have one angle in the decision vector,
# exactly like bounded revolute joints; only their q (cos, sin) differs.
_SUPPORTED = {
    "JointModelRX": (REVOLUTE, (1.0, 0.0, 0.0)),
    "JointModelRY": (REVOLUTE, (0.0, 1.0, 0.0)),
    "JointModelRZ": (REVOLUTE, (0.0, 0.0, 1.0)),
    "JointModelRUBX": (REVOLUTE, (1.0, 0.0, 0.0)),
    "JointModelRUBY": (REVOLUTE, (0.0, 1.0, 0.0)),
    "JointModelRUBZ": (REVOLUTE, (0.0, 0.0, 1.0)),
    "JointModelRevoluteUnaligned": (REVOLUTE, None),
    "JointModelRevoluteUnboundedUnaligned": (REVOLUTE, None),
    "JointModelPX": (PRISMATIC, (1.0, 0.0, 0.0)),
    "JointModelPY": (PRISMATIC, (0.0, 1.0, 0.0)),
    "JointModelPZ": (PRISMATIC, (0.0, 0.0, 1.0)),
    "JointModelPrismaticUnaligned": (PRISMATIC, None),
}


class UnsupportedJoint(Exception):
    """The model has a joint type the compiled kernel does not cover (internal signal)."""


def _skew(a: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


@dataclass(frozen=True)
class KinematicTree:
    """Arrays that describe a model's joints and end-effector frames.

    A revolute joint's motion is written as ``R0 @ Rot(axis, q) = R0 + sin q B + (1 - cos q) C``
    with ``B = R0 K`` and ``C = R0 K^2`` (Rodrigues, K the axis' skew matrix), so the kernel
    composes one matrix per joint with no trigonometry beyond sin and cos.
    """

    parent: np.ndarray  # (nj,) int64: index of the parent joint, -1 for the universe
    kind: np.ndarray  # (nj,) int64: REVOLUTE or PRISMATIC
    x_index: np.ndarray  # (nj,) int64: the joint's column in the decision vector
    R0: np.ndarray  # (nj, 3, 3) joint placement rotation in the parent joint frame
    B: np.ndarray  # (nj, 3, 3) R0 K (revolute), zeros (prismatic)
    C: np.ndarray  # (nj, 3, 3) R0 K^2 (revolute), zeros (prismatic)
    p0: np.ndarray  # (nj, 3) joint placement translation [m]
    t: np.ndarray  # (nj, 3) R0 axis (prismatic), zeros (revolute)
    ee_joint: np.ndarray  # (n_ee,) int64: joint index each end-effector frame hangs from
    ee_R: np.ndarray  # (n_ee, 3, 3) frame placement rotation in its joint frame
    ee_p: np.ndarray  # (n_ee, 3) frame placement translation [m]

    @classmethod
    def from_model(cls, model: pin.Model, frame_ids: list[int]) -> "KinematicTree":
        """Read the tree of ``model`` (every joint must be 1-DOF and supported).

        Raises:
            UnsupportedJoint: a joint type the kernel does not cover.
        """
        nj = model.njoints - 1
        parent = np.empty(nj, dtype=np.int64)
        kind = np.empty(nj, dtype=np.int64)
        x_index = np.empty(nj, dtype=np.int64)
        R0 = np.empty((nj, 3, 3))
        B = np.zeros((nj, 3, 3))
        C = np.zeros((nj, 3, 3))
        p0 = np.empty((nj, 3))
        t = np.zeros((nj, 3))
        for j in range(1, model.njoints):
            joint = model.joints[j]
            name = joint.shortname()
            if name not in _SUPPORTED:
                raise UnsupportedJoint(f"joint '{model.names[j]}' has type {name}")
            jkind, axis = _SUPPORTED[name]
            if axis is None:
                axis = np.asarray(joint.extract().axis, dtype=float)
            axis = np.asarray(axis, dtype=float)
            placement = model.jointPlacements[j]
            i = j - 1
            parent[i] = model.parents[j] - 1
            kind[i] = jkind
            x_index[i] = joint.idx_v
            R0[i] = placement.rotation
            p0[i] = placement.translation
            if jkind == REVOLUTE:
                K = _skew(axis)
                B[i] = placement.rotation @ K
                C[i] = placement.rotation @ K @ K
            else:
                t[i] = placement.rotation @ axis
        frames = [model.frames[f] for f in frame_ids]
        return cls(
            parent=parent,
            kind=kind,
            x_index=x_index,
            R0=R0,
            B=B,
            C=C,
            p0=p0,
            t=t,
            ee_joint=np.array([f.parentJoint - 1 for f in frames], dtype=np.int64),
            ee_R=np.array([f.placement.rotation for f in frames]).reshape(-1, 3, 3),
            ee_p=np.array([f.placement.translation for f in frames]).reshape(-1, 3),
        )

    def arrays(self) -> tuple:
        """The arrays in the order the compiled kernels take them."""
        return (
            self.parent,
            self.kind,
            self.x_index,
            self.R0,
            self.B,
            self.C,
            self.p0,
            self.t,
            self.ee_joint,
            self.ee_R,
            self.ee_p,
        )
