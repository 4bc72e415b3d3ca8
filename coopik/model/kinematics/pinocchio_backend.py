"""Reference forward kinematics: Pinocchio's ``framesForwardKinematics``, one row at a time."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin

__all__ = ["PinocchioFK"]


class PinocchioFK:
    """Batched FK by calling Pinocchio per configuration (the reference, and the fallback)."""

    name = "pinocchio"

    def __init__(
        self,
        model: pin.Model,
        frame_ids: list[int],
        to_q: Callable[[np.ndarray], np.ndarray],
        tangent_map: Callable[[np.ndarray], np.ndarray] | None = None,
    ):
        self._model = model
        self._data = model.createData()
        self._frame_ids = list(frame_ids)
        self._to_q = to_q
        self._tangent_map = tangent_map  # x -> dv/dx: Jacobians in the decision variables, not in v

    def placements(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions (N, n_ee, 3) [m] and rotations (N, n_ee, 3, 3) for X (N, D)."""
        N, n_ee = X.shape[0], len(self._frame_ids)
        pos = np.empty((N, n_ee, 3))
        rot = np.empty((N, n_ee, 3, 3))
        for n in range(N):
            pin.framesForwardKinematics(self._model, self._data, self._to_q(X[n]))
            for k, fid in enumerate(self._frame_ids):
                oMf = self._data.oMf[fid]
                pos[n, k] = oMf.translation
                rot[n, k] = oMf.rotation
        return pos, rot

    def jacobians(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Positions, rotations and LOCAL_WORLD_ALIGNED Jacobians for X (N, D), by Pinocchio.

        Shapes: positions (N, n_ee, 3) [m], rotations (N, n_ee, 3, 3), Jacobians (N, n_ee, 6, D)
        (``pin.computeFrameJacobian``).
        """
        N, n_ee = X.shape[0], len(self._frame_ids)
        pos = np.empty((N, n_ee, 3))
        rot = np.empty((N, n_ee, 3, 3))
        # (6, nv) @ tangent_map (nv, D): D < nv when mimic followers are computed, not decided
        jac = np.empty((N, n_ee, 6, X.shape[1] if self._tangent_map is not None else self._model.nv))
        for n in range(N):
            q = self._to_q(X[n])
            pin.computeJointJacobians(self._model, self._data, q)
            pin.updateFramePlacements(self._model, self._data)
            T = self._tangent_map(X[n]) if self._tangent_map is not None else None
            for k, fid in enumerate(self._frame_ids):
                oMf = self._data.oMf[fid]
                pos[n, k] = oMf.translation
                rot[n, k] = oMf.rotation
                J = pin.getFrameJacobian(self._model, self._data, fid, pin.LOCAL_WORLD_ALIGNED)
                jac[n, k] = J if T is None else J @ T
        return pos, rot, jac

    def positions(self, X: np.ndarray) -> np.ndarray:
        """Positions (N, n_ee, 3) [m] for X (N, D)."""
        return self.placements(X)[0]
