"""mink (differential IK on MuJoCo, PyPI ``mink``) on the request's model, in mink's own venv.

Run by ``bench_peers.py`` as ``MINK_PYTHON mink_worker.py REQUEST.npz RESPONSE.npz`` (see
``worker_io``). mink needs MuJoCo, which the project's venv does not carry. What mink does:

* the model: MuJoCo compiles the URDF coopik expanded, with ``<compiler fusestatic="false"
  discardvisual="true"/>`` added so that the tool links (fixed joints) stay bodies; the URDF's
  root link ``world`` is MuJoCo's world body, so the tree is coopik's fixed-base one (D = 16
  hinge and slide joints). The joint ranges are set to coopik's bounds;
* one ``mink.FrameTask`` per end-effector body, position cost 1, orientation cost 0, and
  ``mink.ConfigurationLimit`` (its defaults: gain 0.95, no margin), QP solver ``daqp``;
* per point: both targets set, the configuration set to the start, then
  ``mink.solve_ik(configuration, tasks, dt, "daqp", limits=...)`` and
  ``configuration.integrate_inplace(v, dt)`` with dt = 1 s in turn until both position errors
  (MuJoCo's body positions, ``data.xpos``) are at most the tolerance, or ``max_iterations``
  steps.

The whole of that is timed per point (``worker_io.run_job``).
"""

from __future__ import annotations

import importlib.metadata
import re

import mink
import mujoco
import numpy as np
import worker_io

DT = 1.0  # [s] static IK: the step is the velocity times dt


def mujoco_model(urdf_path: str) -> mujoco.MjModel:
    """MuJoCo's model of the URDF, fixed links kept as bodies."""
    with open(urdf_path) as f:
        xml = re.sub(r"<\?xml[^>]*\?>", "", f.read())
    compiler = '<mujoco><compiler fusestatic="false" discardvisual="true"/></mujoco>'
    xml, n = re.subn(r"(<robot\b[^>]*>)", r"\1" + compiler, xml, count=1)
    if n != 1:
        raise RuntimeError(f"{urdf_path}: no <robot> element")
    return mujoco.MjModel.from_xml_string(xml)


class MinkPair:
    """mink's differential IK with one position-only frame task per end-effector."""

    def __init__(self, request: worker_io.Request) -> None:
        """Compile the model and set up the tasks and limits."""
        self.model = model = mujoco_model(request.urdf_path)
        if model.nq != len(request.joints):
            raise RuntimeError(f"MuJoCo's model has nq = {model.nq}, expected {len(request.joints)}")
        joints = [model.joint(name) for name in request.joints]
        self.index = np.array([int(j.qposadr[0]) for j in joints])
        for j, lo, hi in zip(joints, request.lower, request.upper):
            model.jnt_range[j.id] = (lo, hi)
            model.jnt_limited[j.id] = 1
        self.frames = request.frames
        self.bodies = np.array([model.body(frame).id for frame in request.frames])
        self.configuration = mink.Configuration(model)
        self.tasks = [mink.FrameTask(f, "body", position_cost=1.0, orientation_cost=0.0) for f in self.frames]
        self.limits = [mink.ConfigurationLimit(model)]

    def _set(self, x: np.ndarray) -> None:
        q = np.zeros(self.model.nq)
        q[self.index] = x
        self.configuration.update(q)

    def _positions(self) -> np.ndarray:
        T = self.configuration.get_transform_frame_to_world
        return np.array([T(frame, "body").translation() for frame in self.frames])

    def positions(self, x: np.ndarray) -> np.ndarray:
        """The end-effectors' positions at ``x`` by MuJoCo's kinematics."""
        self._set(x)
        return self._positions()

    def solve(
        self, targets: np.ndarray, x_start: np.ndarray, tolerance: float, max_iterations: int
    ) -> tuple[np.ndarray, int]:
        """Iterate mink's QP step from ``x_start`` until both errors are within ``tolerance``."""
        for task, p in zip(self.tasks, targets):
            task.set_target(mink.SE3.from_translation(p))
        self._set(x_start)
        iterations = 0
        data = self.configuration.data  # its kinematics are up to date after update / integrate_inplace
        while iterations < max_iterations:
            d = data.xpos[self.bodies] - targets
            if np.sqrt((d * d).sum(axis=1).max()) <= tolerance:
                break
            try:
                v = mink.solve_ik(self.configuration, self.tasks, DT, "daqp", limits=self.limits)
            except mink.NoSolutionFound:
                break
            self.configuration.integrate_inplace(v, DT)
            iterations += 1
        return self.configuration.q[self.index].copy(), iterations


def versions() -> str:
    """The versions of mink and what it runs on."""
    return ", ".join(f"{n} {importlib.metadata.version(n)}" for n in ("mink", "mujoco", "daqp", "numpy"))


if __name__ == "__main__":
    raise SystemExit(worker_io.main(MinkPair, versions))
