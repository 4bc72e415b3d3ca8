"""The chains from a model's root to its end-effector frames: the frames, their joints, their reach.

The joints on the chains (and the leaders of mimic followers on them) are the decision
variables' joints; every other joint is locked.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping, Sequence

import numpy as np
import pinocchio as pin

from coopik.exceptions import FrameNotFound
from coopik.model.variables import PRISMATIC_JOINTS, DecisionVariables

__all__ = ["checked_frames", "moving_joints", "reach_bound"]


def checked_frames(full_model: pin.Model, end_effectors: Sequence[str] | str, origin: str) -> list[str]:
    """The end-effector frame names (a string is one frame), each one the model has, none twice.

    Raises:
        FrameNotFound: no frame given, a frame the model lacks, or a frame given twice.
    """
    names = [end_effectors] if isinstance(end_effectors, str) else [str(e) for e in end_effectors]
    frames = [f.name for f in full_model.frames]
    links = [f.name for f in full_model.frames if f.type == pin.FrameType.BODY]
    if not names:
        raise FrameNotFound(f"{origin}: give at least one end-effector frame", frames=frames)
    for name in names:
        if not full_model.existFrame(name):
            close = difflib.get_close_matches(name, frames, n=3)
            hint = f" (did you mean {', '.join(close)}?)" if close else ""
            raise FrameNotFound(
                f"{origin}: no frame named '{name}'{hint}; the model's link frames are: {', '.join(links)}",
                name=name,
                frames=frames,
            )
    if len(set(names)) != len(names):
        repeated = next(n for n in names if names.count(n) > 1)
        raise FrameNotFound(f"{origin}: end-effector frames repeat: {names}", name=repeated, frames=frames)
    return names


def moving_joints(full_model: pin.Model, frames: Sequence[str], mimic_full: Mapping[str, tuple]) -> set[int]:
    """Ids of the joints on the chains from the root to ``frames``, and of their followers' leaders."""
    on_chain: set[int] = set()
    for name in frames:
        j = full_model.frames[full_model.getFrameId(name)].parentJoint
        while j > 0:
            on_chain.add(j)
            j = full_model.parents[j]
    # a follower on a chain moves its end-effector by its leader: the leader is decided
    return on_chain | {
        full_model.getJointId(lead) for f, (lead, _, _) in mimic_full.items() if full_model.getJointId(f) in on_chain
    }


def reach_bound(
    variables: DecisionVariables, frame_ids: Sequence[int], lower: np.ndarray, upper: np.ndarray
) -> np.ndarray:
    """(n_ee,) an upper bound of each end-effector's distance from the world origin [m].

    The sum of every joint offset, prismatic stroke and frame offset along the chain: no
    configuration within the bounds ``lower``, ``upper`` can place the end-effector farther.
    """
    model = variables.model
    out = np.empty(len(frame_ids))
    for k, fid in enumerate(frame_ids):
        frame = model.frames[fid]
        total = float(np.linalg.norm(frame.placement.translation))
        j = frame.parentJoint
        while j > 0:
            total += float(np.linalg.norm(model.jointPlacements[j].translation))
            joint = model.joints[j]
            if joint.shortname() in PRISMATIC_JOINTS:
                how, _, _, _, _, i, m, o = variables.layout[j - 1]
                if how == "mimic":  # its stroke: m times its leader's range, plus o
                    ends = [o] if m == 0.0 else [m * lower[i] + o, m * upper[i] + o]
                    total += max(abs(e) for e in ends)
                else:
                    total += max(abs(lower[i]), abs(upper[i]))
            elif joint.nv > 1:  # planar, free-flyer, ...: their translation has no simple bound here
                total = np.inf
            j = model.parents[j]
        out[k] = total
    return out
