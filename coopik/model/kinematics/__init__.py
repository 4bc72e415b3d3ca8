"""Batched forward kinematics backends, all held against Pinocchio in the tests.

``make_backend`` picks the compiled kernel when the model's joints allow it and falls back
to Pinocchio, with a warning, otherwise.
"""

from __future__ import annotations

from coopik._core.numba_cache import configure as _configure_numba_cache

_configure_numba_cache()  # before any kernel of the package is defined

import warnings
from collections.abc import Callable, Mapping

import numpy as np
import pinocchio as pin

from coopik.exceptions import ModelError, SettingsError
from coopik.model.kinematics.compiled import fk_positions
from coopik.model.kinematics.jacobian import fk_jacobians, fk_placements
from coopik.model.kinematics.pinocchio_backend import PinocchioFK
from coopik.model.kinematics.tree import KinematicTree, TreeArrays, UnsupportedJoint

__all__ = ["CompiledFK", "PinocchioFK", "KinematicTree", "TreeArrays", "make_backend", "BACKENDS"]

BACKENDS = ("auto", "compiled", "pinocchio")


class CompiledFK:
    """Batched FK by the numba kernel compiled from the model's kinematic tree."""

    name = "compiled"

    def __init__(self, tree: KinematicTree):
        self.tree = tree
        self.arrays = tree.arrays()

    def positions(self, X: np.ndarray) -> np.ndarray:
        """Positions (N, n_ee, 3) [m] for X (N, D)."""
        return fk_positions(X if X.flags.c_contiguous else np.ascontiguousarray(X), *self.arrays)

    def placements(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions (N, n_ee, 3) [m] and rotations (N, n_ee, 3, 3) for X (N, D)."""
        return fk_placements(X if X.flags.c_contiguous else np.ascontiguousarray(X), *self.arrays)

    def jacobians(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Positions, rotations and LOCAL_WORLD_ALIGNED Jacobians for X (N, D).

        Shapes: positions (N, n_ee, 3) [m], rotations (N, n_ee, 3, 3), Jacobians (N, n_ee, 6, D).
        """
        return fk_jacobians(X if X.flags.c_contiguous else np.ascontiguousarray(X), *self.arrays)


def make_backend(
    model: pin.Model,
    frame_ids: list[int],
    to_q: Callable[[np.ndarray], np.ndarray],
    backend: str = "auto",
    tangent_map: Callable[[np.ndarray], np.ndarray] | None = None,
    mimic: Mapping[str, tuple[str, float, float]] | None = None,
) -> CompiledFK | PinocchioFK:
    """The FK backend for ``model``'s frames: ``auto`` (compiled if possible), ``compiled`` or ``pinocchio``.

    ``mimic``: ``follower -> (leader, multiplier, offset)`` (see :meth:`KinematicTree.from_model`);
    the Pinocchio backend gets the relation through ``to_q`` and ``tangent_map``.
    """
    if backend not in BACKENDS:
        raise SettingsError(f"unknown kinematics backend '{backend}'; choose one of {', '.join(BACKENDS)}")
    if backend == "pinocchio":
        return PinocchioFK(model, frame_ids, to_q, tangent_map)
    try:
        return CompiledFK(KinematicTree.from_model(model, frame_ids, mimic))
    except UnsupportedJoint as err:
        if backend == "compiled":
            raise ModelError(f"the compiled kinematics does not cover this model: {err}") from None
        warnings.warn(f"{err}, which the compiled kinematics does not cover; using Pinocchio (slower)", stacklevel=3)
        return PinocchioFK(model, frame_ids, to_q, tangent_map)
