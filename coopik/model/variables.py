"""The decision vector x of a Pinocchio model: its layout in q and v, names, bounds, and x <-> q.

One real per velocity DOF of the model's joints, in joint order, but for mimic followers
(computed from their leaders, see :mod:`coopik.model.mimic`): a revolute or prismatic joint's value,
a continuous joint's angle (q holds its cos and sin), a planar joint's x, y, theta and a
floating joint's x, y, z, roll, pitch, yaw (q holds a quaternion), Pinocchio's tangent
coordinates for any other multi-DOF joint.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from coopik.exceptions import BoundsError, JointNotFound

__all__ = ["DecisionVariables", "Slot", "decision_bounds", "PRISMATIC_JOINTS", "is_finite_limit"]

PRISMATIC_JOINTS = ("JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned")
# names of the decision variables of multi-DOF joints, after the joint's name and a colon
_VARIABLES = {"JointModelPlanar": ("x", "y", "theta"), "JointModelFreeFlyer": ("x", "y", "z", "roll", "pitch", "yaw")}


class Slot(NamedTuple):
    """How one joint of the model maps x to q."""

    how: str  # value, angle, planar, floating, tangent, mimic or mimic_angle
    iq: int  # the joint's first index in q
    nq: int  # its number of q entries
    iv: int  # its first index in v
    nv: int  # its velocity DOF
    ix: int  # its first column in x (a follower's: its leader's)
    m: float  # a follower's multiplier (1 for the others)
    o: float  # a follower's offset [m or rad] (0 for the others)


def is_finite_limit(value: float) -> bool:
    """Whether a Pinocchio position limit is a real limit (it stores "none" as +-inf or +-max double)."""
    return bool(np.isfinite(value)) and abs(value) < 1e10


def _slot(model: pin.Model, j: int, skipped: list[int], mimic: Mapping[str, tuple[str, float, float]]) -> Slot:
    joint = model.joints[j]
    # the joint's first column in x: its v index less the followers before it
    ix = joint.idx_v - int(np.searchsorted(skipped, joint.idx_v))
    if model.names[j] in mimic:
        leader, m, o = mimic[model.names[j]]
        lead = model.joints[model.getJointId(leader)]
        ix = lead.idx_v - int(np.searchsorted(skipped, lead.idx_v))
        return Slot("mimic" if joint.nq == 1 else "mimic_angle", joint.idx_q, joint.nq, joint.idx_v, 1, ix, m, o)
    name = joint.shortname()
    if name == "JointModelPlanar":
        how = "planar"
    elif name == "JointModelFreeFlyer":
        how = "floating"
    elif joint.nq == 1 and joint.nv == 1:
        how = "value"
    elif joint.nq == 2 and joint.nv == 1:
        how = "angle"  # continuous: q holds cos and sin
    else:
        how = "tangent"  # any other multi-DOF joint: Pinocchio's tangent coordinates
    return Slot(how, joint.idx_q, joint.nq, joint.idx_v, joint.nv, ix, 1.0, 0.0)


class DecisionVariables:
    """The decision variables of a (reduced) Pinocchio model and the maps x -> q, q -> x, x -> v."""

    def __init__(self, model: pin.Model, mimic: Mapping[str, tuple[str, float, float]]):
        """Lay out the variables of ``model``.

        Args:
            model: the model whose joints all move the end-effectors (the locked ones removed).
            mimic: ``follower -> (leader, multiplier, offset)`` of its followers, resolved.
        """
        self.model = model
        self.mimic = dict(mimic)
        self.dof = model.nv - len(self.mimic)  # followers are 1-DOF joints
        self.neutral_q = pin.neutral(model)
        skipped = sorted(model.joints[model.getJointId(f)].idx_v for f in self.mimic)
        self.layout = [_slot(model, j, skipped, self.mimic) for j in range(1, model.njoints)]
        self.names = self._names()
        # the v index of each decision variable (followers have none)
        self.v_of_x = np.array(
            [s.iv + k for s in self.layout if not s.how.startswith("mimic") for k in range(s.nv)], dtype=np.int64
        )
        self.angular = self._angular()  # (D,) bool: angles [rad]; the others are lengths [m]

    def _names(self) -> list[str]:
        names = []
        for j in range(1, self.model.njoints):
            joint = self.model.joints[j]
            base = self.model.names[j]
            if base in self.mimic:  # computed from its leader, not a decision variable
                continue
            suffixes = _VARIABLES.get(joint.shortname())
            if suffixes is not None:
                names += [f"{base}:{k}" for k in suffixes]
            else:
                names += [base] if joint.nv == 1 else [f"{base}:{k}" for k in range(joint.nv)]
        return names

    def _angular(self) -> np.ndarray:
        angular = np.ones(self.dof, dtype=bool)
        for slot, j in zip(self.layout, range(1, self.model.njoints)):
            if slot.how.startswith("mimic"):
                continue  # the leader's column, set by the leader
            if slot.how == "planar":
                angular[slot.ix : slot.ix + 2] = False
            elif slot.how == "floating":
                angular[slot.ix : slot.ix + 3] = False
            elif self.model.joints[j].shortname() in PRISMATIC_JOINTS:
                angular[slot.ix] = False
        return angular

    def to_q(self, x: np.ndarray) -> np.ndarray:
        """Decision vector (D,) -> configuration (nq,) (shapes unchecked; see ``CooperativeRobot.to_q``)."""
        q = self.neutral_q.copy()
        tangent = None
        for how, iq, nq, _iv, _nv, ix, m, o in self.layout:
            if how == "value":
                q[iq] = x[ix]
            elif how == "angle":
                q[iq], q[iq + 1] = np.cos(x[ix]), np.sin(x[ix])
            elif how == "mimic":
                q[iq] = m * x[ix] + o
            elif how == "mimic_angle":
                q[iq], q[iq + 1] = np.cos(m * x[ix] + o), np.sin(m * x[ix] + o)
            elif how == "planar":
                q[iq], q[iq + 1], q[iq + 2], q[iq + 3] = x[ix], x[ix + 1], np.cos(x[ix + 2]), np.sin(x[ix + 2])
            elif how == "floating":
                q[iq : iq + 3] = x[ix : ix + 3]
                q[iq + 3 : iq + 7] = pin.Quaternion(pin.rpy.rpyToMatrix(x[ix + 3 : ix + 6])).coeffs()
            else:
                if tangent is None:
                    v = np.zeros(self.model.nv)
                    v[self.v_of_x] = x
                    tangent = pin.integrate(self.model, self.neutral_q, v)
                q[iq : iq + nq] = tangent[iq : iq + nq]
        return q

    def from_q(self, q: np.ndarray) -> np.ndarray:
        """Configuration (nq,) -> decision vector (D,), followers dropped (shapes unchecked)."""
        x = np.empty(self.dof)
        tangent = None
        for how, iq, _nq, iv, nv, ix, _m, _o in self.layout:
            if how == "value":
                x[ix] = q[iq]
            elif how == "angle":
                x[ix] = np.arctan2(q[iq + 1], q[iq])
            elif how.startswith("mimic"):
                continue
            elif how == "planar":
                x[ix], x[ix + 1], x[ix + 2] = q[iq], q[iq + 1], np.arctan2(q[iq + 3], q[iq + 2])
            elif how == "floating":
                x[ix : ix + 3] = q[iq : iq + 3]
                x[ix + 3 : ix + 6] = pin.rpy.matrixToRpy(pin.Quaternion(q[iq + 3 : iq + 7]).normalized().matrix())
            else:
                tangent = pin.difference(self.model, self.neutral_q, q) if tangent is None else tangent
                x[ix : ix + nv] = tangent[iv : iv + nv]
        return x

    def tangent_map(self, x: np.ndarray) -> np.ndarray:
        """(nv, D): Pinocchio's velocity ``v`` per unit change of the decision variables at ``x``.

        The identity but for planar (v is in the child frame: ``R(theta)^T (dx, dy)``) and
        floating joints (``R^T dp`` and the local angular velocity of roll-pitch-yaw rates), so
        that Jacobians from Pinocchio turn into Jacobians in x. A mimic follower's row is its
        multiplier in its leader's column (D < nv then).
        """
        T = np.zeros((self.model.nv, self.dof))
        for how, _iq, _nq, iv, nv, ix, m, _o in self.layout:
            if how.startswith("mimic"):
                T[iv, ix] = m
                continue
            T[iv : iv + nv, ix : ix + nv] = np.eye(nv)
            if how == "planar":
                c, s = np.cos(x[ix + 2]), np.sin(x[ix + 2])
                T[iv : iv + 2, ix : ix + 2] = [[c, s], [-s, c]]
            elif how == "floating":
                rpy = x[ix + 3 : ix + 6]
                R = pin.rpy.rpyToMatrix(rpy)
                T[iv : iv + 3, ix : ix + 3] = R.T
                T[iv + 3 : iv + 6, ix + 3 : ix + 6] = pin.rpy.computeRpyJacobian(rpy, pin.LOCAL)
        return T


def _limits(model: pin.Model, joint) -> tuple[float, float]:
    lo, hi = model.lowerPositionLimit[joint.idx_q], model.upperPositionLimit[joint.idx_q]
    return (lo if is_finite_limit(lo) else -np.inf, hi if is_finite_limit(hi) else np.inf)


def decision_bounds(
    variables: DecisionVariables,
    full_model: pin.Model,
    mimic_full: Mapping[str, tuple[str, float, float]],
    overrides: Mapping[str, Sequence[float]],
    origin: str,
) -> tuple[np.ndarray, np.ndarray]:
    """``(lower, upper)`` (D,): the model's limits, the overrides, the followers' limits.

    The model's limits come first, then the overrides, then each mimic follower's limits
    mapped onto its leader.

    A follower ``q_f = m q_L + o`` within ``[lo, hi]`` holds its leader within
    ``[(lo - o) / m, (hi - o) / m]`` (the ends swapped for ``m < 0``; no constraint for
    ``m = 0`` if ``o`` lies within them): the leader's bounds are the intersection of its own
    (the model's or an override) with those of every follower, on the end-effector chains
    or locked off them (the viewer shows those too). An override naming a follower replaces
    the follower's limits, not the leader's.

    Args:
        variables: the decision variables of the reduced model.
        full_model: the whole model (the locked followers' limits count too).
        mimic_full: every follower of the full model, resolved.
        overrides: ``name -> (lower, upper)`` of decision variables or followers.
        origin: the model's file, for the messages.

    Raises:
        JointNotFound: an override of a name that is neither a decision variable nor a follower.
        BoundsError: malformed overrides, bounds a follower cannot meet, or a revolute or
            prismatic joint without finite limits.
    """
    model, names = variables.model, variables.names
    lower = np.full(variables.dof, -np.inf)
    upper = np.full(variables.dof, np.inf)
    for j, slot in zip(range(1, model.njoints), variables.layout):
        joint = model.joints[j]
        if joint.nq == 1 and joint.nv == 1 and slot.how != "mimic":
            lower[slot.ix], upper[slot.ix] = _limits(model, joint)
    followed: dict[str, tuple[float, float]] = {}  # follower of a decision variable -> its limits
    for follower, (leader, _, _) in mimic_full.items():
        joint = full_model.joints[full_model.getJointId(follower)]
        if leader in names:  # a continuous follower has no limits
            followed[follower] = _limits(full_model, joint) if joint.nq == 1 else (-np.inf, np.inf)
    for name, value in overrides.items():
        if name not in names and name not in followed:
            followers = f" (or the mimic followers: {', '.join(followed)})" if followed else ""
            raise JointNotFound(
                f"{origin}: bounds given for '{name}', which is not a decision variable; "
                f"the decision variables are: {', '.join(names)}{followers}",
                name=str(name),
                joints=names,
            )
        try:
            lo, hi = (float(v) for v in value)
        except (TypeError, ValueError):
            raise BoundsError(
                f"{origin}: bounds of '{name}' must be two numbers [lower, upper], got {value!r}"
            ) from None
        if not (np.isfinite(lo) and np.isfinite(hi) and lo <= hi):
            raise BoundsError(f"{origin}: bounds of '{name}' must be finite with lower <= upper, got [{lo}, {hi}]")
        if name in followed:
            followed[name] = (lo, hi)
            continue
        i = names.index(name)
        lower[i], upper[i] = lo, hi
    bad = [n for n, lo, hi in zip(names, lower, upper) if not lo <= hi]
    if bad:
        raise BoundsError(f"{origin}: joint(s) {', '.join(bad)} have lower > upper limits")
    for follower, (lo, hi) in followed.items():
        leader, m, o = mimic_full[follower]
        i = names.index(leader)
        if m == 0.0:
            if not lo <= o <= hi:
                raise BoundsError(
                    f"{origin}: mimic joint '{follower}' = 0 x '{leader}' + {o:g} lies outside its limits [{lo:g}, {hi:g}]"
                )
            continue
        a, b = (lo - o) / m, (hi - o) / m
        a, b = (a, b) if m > 0 else (b, a)
        if max(lower[i], a) > min(upper[i], b):
            raise BoundsError(
                f"{origin}: mimic joint '{follower}' = {m:g} x '{leader}' + {o:g} within [{lo:g}, {hi:g}] needs "
                f"'{leader}' in [{a:g}, {b:g}], which misses its bounds [{lower[i]:g}, {upper[i]:g}]"
            )
        lower[i], upper[i] = max(lower[i], a), min(upper[i], b)
    # a revolute or prismatic joint declares its range in the URDF; without one it is a
    # mistake (continuous joints and planar or floating bases are unbounded by design)
    ranged = {
        names.index(model.names[j])
        for j in range(1, model.njoints)
        if model.joints[j].nq == 1 and model.joints[j].nv == 1 and model.names[j] not in variables.mimic
    }
    missing = [names[i] for i in sorted(ranged) if not (np.isfinite(lower[i]) and np.isfinite(upper[i]))]
    if missing:
        raise BoundsError(
            f"{origin}: revolute/prismatic joint(s) {', '.join(missing)} have no finite limits in the model; "
            "give explicit bounds, e.g. bounds={'" + missing[0] + "': (-3.14, 3.14)}"
        )
    return lower, upper
