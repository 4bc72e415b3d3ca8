"""PlaCo (Rhoban's whole-body QP IK, PyPI ``placo``) on the request's model, in PlaCo's own venv.

Run by ``bench_peers.py`` as ``PLACO_PYTHON placo_worker.py REQUEST.npz RESPONSE.npz`` (see
``worker_io``). What PlaCo does per point:

* the model: ``placo.RobotWrapper(urdf, placo.Flags.ignore_collisions)`` on the URDF coopik
  expanded. PlaCo always puts a free-flyer joint at the root; ``solver.mask_fbase(True)``
  holds it at the identity, so the solved tree is coopik's fixed-base one (the youBots' bases
  are prismatic x, prismatic y and revolute theta joints in the URDF, D = 16). The joint
  limits are set to coopik's bounds (``set_joint_limits``, double precision);
* one ``KinematicsSolver``, joint limits on (PlaCo's default: hard inequalities of its QP),
  velocity limits off (the default), one ``add_position_task`` per end-effector with PlaCo's
  defaults (soft, weight 1), its internal regularisation of the step (1e-8, the default);
* per point: both targets set, the configuration set to the start, then
  ``robot.update_kinematics()`` and ``solver.solve(True)`` (which applies the step) in turn
  until both position errors are at most the tolerance, or ``max_iterations`` solves. The
  errors are PlaCo's own: each task's ``update()`` then ``error_norm()``, the norm of target -
  position in the world frame (a NumPy norm of ``get_T_world_frame`` costs more than PlaCo's
  solve step itself).

The whole of that is timed per point (``worker_io.run_job``).
"""

from __future__ import annotations

import importlib.metadata

import numpy as np
import placo
import worker_io


class PlacoPair:
    """PlaCo's KinematicsSolver with one position task per end-effector."""

    def __init__(self, request: worker_io.Request) -> None:
        """Load the model and set up the solver and its tasks."""
        self.robot = robot = placo.RobotWrapper(request.urdf_path, placo.Flags.ignore_collisions)
        missing = set(request.joints) - set(robot.joint_names())
        if missing:
            raise RuntimeError(f"PlaCo's model has no joints {sorted(missing)}")
        for name in request.joints:
            if robot.get_joint_v_size(name) != 1:
                raise RuntimeError(f"joint {name} has {robot.get_joint_v_size(name)} velocity components, expected 1")
        if robot.model.nq != len(request.joints) + 7:  # PlaCo's free-flyer root: 7 coordinates
            raise RuntimeError(f"PlaCo's model has nq = {robot.model.nq}, expected {len(request.joints)} + 7")
        for name, lo, hi in zip(request.joints, request.lower, request.upper):
            robot.set_joint_limits(name, float(lo), float(hi))
        self.index = np.array([robot.get_joint_offset(name) for name in request.joints])
        self.q_template = np.array(robot.state.q)  # the free flyer at the identity
        self.frames = request.frames
        self.solver = solver = placo.KinematicsSolver(robot)
        solver.mask_fbase(True)
        solver.enable_joint_limits(True)
        solver.enable_velocity_limits(False)
        self.tasks = [solver.add_position_task(frame, np.zeros(3)) for frame in request.frames]

    def _set(self, x: np.ndarray) -> None:
        q = self.q_template.copy()
        q[self.index] = x
        self.robot.state.q = q

    def _error(self) -> float:
        worst = 0.0
        for task in self.tasks:
            task.update()  # from the kinematics just updated: b = target - position (world frame)
            worst = max(worst, task.error_norm())
        return worst

    def positions(self, x: np.ndarray) -> np.ndarray:
        """The end-effectors' positions at ``x`` by PlaCo's kinematics."""
        self._set(x)
        self.robot.update_kinematics()
        return np.array([self.robot.get_T_world_frame(frame)[:3, 3] for frame in self.frames])

    def solve(
        self, targets: np.ndarray, x_start: np.ndarray, tolerance: float, max_iterations: int
    ) -> tuple[np.ndarray, int]:
        """Iterate PlaCo's QP step from ``x_start`` until both errors are within ``tolerance``."""
        for task, p in zip(self.tasks, targets):
            task.target_world = p
        self._set(x_start)
        iterations = 0
        while True:
            self.robot.update_kinematics()
            if iterations == max_iterations or self._error() <= tolerance:
                break
            self.solver.solve(True)
            iterations += 1
        return np.array(self.robot.state.q)[self.index], iterations


def versions() -> str:
    """The versions of PlaCo and what it runs on."""
    return ", ".join(f"{n} {importlib.metadata.version(n)}" for n in ("placo", "pin", "numpy"))


if __name__ == "__main__":
    raise SystemExit(worker_io.main(PlacoPair, versions))
