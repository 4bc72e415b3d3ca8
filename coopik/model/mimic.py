"""Mimic joints: the URDF's ``<mimic>`` relations, checked against a model, composed and applied to q.

A follower ``<mimic joint="L" multiplier="m" offset="o"/>`` is computed from its leader,
``q_f = m q_L + o`` (URDF defaults m = 1, o = 0); a follower of a follower mimics the first
leader, the relations composed.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from xml.etree import ElementTree

import numpy as np
import pinocchio as pin

from coopik.exceptions import ModelError

__all__ = ["mimic_relations", "resolve_mimic", "apply_mimic"]


def mimic_relations(xml: str | None) -> dict[str, tuple[str, float, float]]:
    """``follower -> (leader, multiplier, offset)`` from the ``<mimic>`` tags of a URDF text.

    The URDF defaults are multiplier 1 and offset 0; there are none without a text.
    """
    if xml is None:
        return {}
    relations = {}
    for joint in ElementTree.fromstring(xml.encode("utf-8")).findall("joint"):
        tag = joint.find("mimic")
        if tag is not None:
            relations[str(joint.get("name"))] = (
                str(tag.get("joint")),
                float(tag.get("multiplier", 1.0)),
                float(tag.get("offset", 0.0)),
            )
    return relations


def resolve_mimic(
    model: pin.Model, relations: Mapping[str, Sequence], origin: str
) -> dict[str, tuple[str, float, float]]:
    """The relations checked against ``model`` and composed through chains.

    A follower of a follower mimics the first leader, ``q = m2 (m1 q_L + o1) + o2``.

    Raises:
        ModelError: a joint the model lacks or that has not exactly one DOF, a non-finite
            multiplier or offset, or a cycle of followers (each error names the joints).
    """
    fixed = {f.name for f in model.frames if f.type == pin.FrameType.FIXED_JOINT}
    checked: dict[str, tuple[str, float, float]] = {}
    for follower, relation in relations.items():
        try:
            leader, m, o = str(relation[0]), float(relation[1]), float(relation[2])
        except (TypeError, ValueError, IndexError):
            raise ModelError(
                f"{origin}: mimic relation of '{follower}' must be (leader, multiplier, offset), got {relation!r}"
            ) from None
        if not model.existJointName(follower):
            if follower in fixed:  # a <mimic> on a fixed joint moves nothing
                continue
            raise ModelError(f"{origin}: mimic joint '{follower}' (mimicking '{leader}') is not a joint of the model")
        if not model.existJointName(leader):
            raise ModelError(
                f"{origin}: joint '{follower}' mimics '{leader}', which is not a moving joint of the model"
            )
        for name in (follower, leader):
            joint = model.joints[model.getJointId(name)]
            if joint.nv != 1:
                raise ModelError(
                    f"{origin}: joint '{follower}' mimics '{leader}': '{name}' has {joint.nv} DOF "
                    f"({joint.shortname()}); mimic joints must be revolute, continuous or prismatic"
                )
        if not (np.isfinite(m) and np.isfinite(o)):
            raise ModelError(
                f"{origin}: joint '{follower}' mimics '{leader}' with multiplier {m} and offset {o}; both must be finite"
            )
        checked[follower] = (leader, m, o)
    resolved = {}
    for follower, (leader, m, o) in checked.items():
        path = [follower, leader]
        while leader in checked:  # compose: the leader is a follower itself
            leader, m2, o2 = checked[leader]
            m, o = m * m2, m * o2 + o
            if leader in path:
                cycle = path[path.index(leader) :] + [leader]
                raise ModelError(f"{origin}: mimic joints form a cycle: {' -> '.join(cycle)} (each mimics the next)")
            path.append(leader)
        resolved[follower] = (leader, m, o)
    return resolved


def apply_mimic(model: pin.Model, q: np.ndarray, relations: Mapping[str, tuple[str, float, float]]) -> np.ndarray:
    """``q`` with every follower of ``model`` set from its leader (relations resolved)."""
    q = np.array(q, dtype=float)
    for follower, (leader, m, o) in relations.items():
        if not (model.existJointName(follower) and model.existJointName(leader)):
            continue
        jl, jf = model.joints[model.getJointId(leader)], model.joints[model.getJointId(follower)]
        value = q[jl.idx_q] if jl.nq == 1 else np.arctan2(q[jl.idx_q + 1], q[jl.idx_q])
        value = m * value + o
        if jf.nq == 1:
            q[jf.idx_q] = value
        else:  # continuous: cos, sin
            q[jf.idx_q], q[jf.idx_q + 1] = np.cos(value), np.sin(value)
    return q
