"""CooperativeRobot: several manipulators (mobile or not) in one Pinocchio model, one end-effector each.

:class:`CooperativeRobot` loads a URDF or xacro description (see :mod:`coopik.model.description`),
keeps the joints on the chains from the root to the end-effector frames as decision variables
(every other joint is locked at the neutral configuration; see :mod:`coopik.model.variables` for
x <-> q and the bounds, :mod:`coopik.model.mimic` for mimic joints) and evaluates forward kinematics
of whole populations through a compiled kernel built from the model's own tree.

The loaders' names (:func:`load_model_source`, :class:`ModelSource`, ...) are importable from
here as well, as before the split.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from coopik.exceptions import BoundsError, InputError, ModelError
from coopik.model.description import (
    ModelSource,
    build_model,
    example_robot_data_dir,
    example_robot_data_files,
    example_robot_data_names,
    load_model_source,
)
from coopik.model.kinematics import make_backend
from coopik.model.kinematics.compiled import all_finite, finite_in_box
from coopik.model.mimic import apply_mimic, mimic_relations, resolve_mimic
from coopik.model.reach import checked_frames, moving_joints, reach_bound
from coopik.model.shipped import SHIPPED, YOUBOT_END_EFFECTORS, shipped_model, youbots_xacro_path
from coopik.model.variables import DecisionVariables, decision_bounds

if TYPE_CHECKING:
    from coopik.model.kinematics.tree import KinematicTree, TreeArrays

__all__ = [
    "CooperativeRobot",
    "ModelSource",
    "load_model_source",
    "example_robot_data_dir",
    "example_robot_data_names",
    "youbots_xacro_path",
    "YOUBOT_END_EFFECTORS",
]


class CooperativeRobot:
    """Several manipulators (mobile or not) in one Pinocchio model, one end-effector each.

    The decision vector ``x`` has one real per velocity DOF of the joints on the chains from
    the root to the end-effector frames, in the model's joint order. ``to_q`` maps it to a
    Pinocchio configuration (a continuous joint's angle becomes cos/sin).

    Mimic joints (URDF ``<mimic joint="L" multiplier="m" offset="o"/>``: ``q_f = m q_L + o``) are
    honoured: a follower is computed from its leader, never decided, so it is no decision
    variable; ``to_q``/``full_q`` set it, the kinematics and Jacobians follow the relation, and a
    leader off the chains is kept as a decision variable when one of its followers is on them.
    A follower of a follower mimics the first leader (the relations composed).

    Use :meth:`youbots`, :meth:`from_file` or :meth:`from_example_robot_data` to build one.
    """

    def __init__(
        self,
        full_model: pin.Model,
        end_effectors: Sequence[str],
        *,
        bounds: Mapping[str, Sequence[float]] | None = None,
        source: ModelSource | None = None,
        backend: str = "auto",
        mimic: Mapping[str, Sequence] | None = None,
    ):
        """Build from a Pinocchio model (see the class methods for files).

        Args:
            full_model: the whole model; joints off the end-effector chains are locked.
            end_effectors: frame names, master first (at least one).
            bounds: ``joint name -> (lower, upper)`` overriding or completing the model's limits
                (a mimic follower's name overrides the follower's limits, see
                :func:`~coopik.model.variables.decision_bounds`).
            source: where the model came from (kept for visuals and messages).
            backend: forward kinematics backend, ``auto``, ``compiled`` or ``pinocchio``.
            mimic: ``follower joint -> (leader joint, multiplier, offset)``; None reads the
                ``<mimic>`` tags of ``source``'s URDF (none for a bare model).

        Raises:
            FrameNotFound: an end-effector frame the model does not have.
            BoundsError: a decision variable without finite bounds.
            ModelError: a mimic relation naming a joint the model lacks, a joint that is not a
                1-DOF joint, or a cycle of followers.
        """
        origin = source.origin if source is not None else full_model.name
        self.source = source
        self.end_effectors = checked_frames(full_model, end_effectors, origin)
        relations = mimic_relations(source.xml if source is not None else None) if mimic is None else mimic
        # every follower of the full model -> (its first leader, multiplier, offset)
        self._mimic_full = resolve_mimic(full_model, {str(f): tuple(r) for f, r in relations.items()}, origin)
        on_chain = moving_joints(full_model, self.end_effectors, self._mimic_full)
        self.locked_joints = [full_model.names[j] for j in range(1, full_model.njoints) if j not in on_chain]
        locked_ids = [j for j in range(1, full_model.njoints) if j not in on_chain]
        self.full_model = full_model
        # locked followers at their leaders' neutral values (the viewer shows the relation)
        self._q_lock = apply_mimic(full_model, pin.neutral(full_model), self._mimic_full)
        self.model = pin.buildReducedModel(full_model, locked_ids, self._q_lock) if locked_ids else full_model
        self.frame_ids = [self.model.getFrameId(name) for name in self.end_effectors]
        # the followers of the reduced model (their leaders are in it too): computed, not decided
        self.mimic: dict[str, tuple[str, float, float]] = {
            f: r for f, r in self._mimic_full.items() if self.model.existJointName(f)
        }
        self.variables = DecisionVariables(self.model, self.mimic)
        self.joint_names = self.variables.names
        self.angular = self.variables.angular  # (D,) bool: angles [rad]; the others are lengths [m]
        self.lower, self.upper = decision_bounds(self.variables, full_model, self._mimic_full, bounds or {}, origin)
        self._fk = make_backend(self.model, self.frame_ids, self.to_q, backend, self.tangent_map, self.mimic)
        # every solve checks its targets against it: computed once, with the robot
        self._reach = reach_bound(self.variables, self.frame_ids, self.lower, self.upper)
        # how to rebuild this robot (set by the file loaders; None for a bare Pinocchio model)
        self.spec: dict | None = None

    # ---- construction -------------------------------------------------------------------

    @classmethod
    def from_file(
        cls,
        path: str | Path,
        end_effectors: Sequence[str],
        xacro_args: Mapping[str, str] | None = None,
        package_dirs: Sequence[str | Path] = (),
        *,
        bounds: Mapping[str, Sequence[float]] | None = None,
        backend: str = "auto",
    ) -> CooperativeRobot:
        """Load a ``.urdf`` or ``.xacro`` file (xacro's Python API, no ROS needed).

        Args:
            path: the description file.
            end_effectors: frame names, master first.
            xacro_args: xacro arguments.
            package_dirs: folders in which ``package://`` URIs are looked up.
            bounds: ``joint name -> (lower, upper)`` overrides.
            backend: forward kinematics backend.
        """
        if not Path(path).is_file():
            raise ModelError(f"robot description not found: {path} (no such file)")
        return cls.load(path, end_effectors, xacro_args, package_dirs, bounds=bounds, backend=backend)

    @classmethod
    def from_example_robot_data(
        cls,
        name: str,
        end_effectors: Sequence[str],
        *,
        bounds: Mapping[str, Sequence[float]] | None = None,
        backend: str = "auto",
    ) -> CooperativeRobot:
        """Load a robot shipped by example-robot-data, e.g. ``tiago_dual``."""
        files = example_robot_data_files()
        if name not in files:
            raise ModelError(f"no example-robot-data robot '{name}'; known robots: {', '.join(sorted(files))}")
        return cls.load(name, end_effectors, bounds=bounds, backend=backend)

    @classmethod
    def youbots(cls, *, backend: str = "auto", xacro_args: Mapping[str, str] | None = None) -> CooperativeRobot:
        """The paper's two KUKA youBots (``urdf/coop_youbots.urdf.xacro``), ``mm1_`` the master."""
        return cls.load("youbots", SHIPPED["youbots"].end_effectors, xacro_args, backend=backend)

    @classmethod
    def load(
        cls,
        model: str | Path,
        end_effectors: Sequence[str],
        xacro_args: Mapping[str, str] | None = None,
        package_dirs: Sequence[str | Path] = (),
        *,
        bounds: Mapping[str, Sequence[float]] | None = None,
        backend: str = "auto",
    ) -> CooperativeRobot:
        """A file path, a shipped model or an example-robot-data name, whichever ``model`` is.

        The shipped models (e.g. ``"youbots"``) are listed in :mod:`coopik.model.shipped`.
        """
        source = load_model_source(model, xacro_args, package_dirs, end_effectors=end_effectors, bounds=bounds or {})
        robot = cls(build_model(source), end_effectors, bounds=bounds, source=source, backend=backend)
        by_name = shipped_model(str(model)) is not None or not Path(model).is_file()
        robot.spec = {
            "model": str(model) if by_name else str(Path(model).resolve()),
            "end_effectors": list(robot.end_effectors),
            "xacro_args": dict(xacro_args or {}),
            "package_dirs": [str(Path(p).resolve()) for p in package_dirs],
            "bounds": {k: [float(v) for v in b] for k, b in (bounds or {}).items()},
        }
        return robot

    @classmethod
    def team(
        cls,
        members: Sequence,
        end_effectors: Sequence[str],
        *,
        bounds: Mapping[str, Sequence[float]] | None = None,
        backend: str = "auto",
    ) -> CooperativeRobot:
        """Several robots, each from its own model, in one world (see :mod:`coopik.model.team`).

        Args:
            members: :class:`~coopik.model.team.TeamMember` objects or mappings of their fields, e.g.
                ``{"model": "youbot", "prefix": "mm1_", "pose": [0, 0, 0]}`` or
                ``{"model": "tiago_dual", "prefix": "tg_", "base": "planar", "pose": [0, -1.2, 0]}``.
            end_effectors: frame names (with their prefixes), master first.
            bounds: ``variable name -> (lower, upper)`` overrides.
            backend: forward kinematics backend.
        """
        from coopik.model.team import TeamMember, compose_team

        members = [m if isinstance(m, TeamMember) else TeamMember(**dict(m)) for m in members]
        source = compose_team(members)
        robot = cls(build_model(source), end_effectors, bounds=bounds, source=source, backend=backend)
        robot.spec = {
            "team": [m.to_dict() for m in members],
            "end_effectors": list(robot.end_effectors),
            "bounds": {k: [float(v) for v in b] for k, b in (bounds or {}).items()},
        }
        return robot

    @classmethod
    def from_spec(cls, spec: Mapping) -> CooperativeRobot:
        """Rebuild a robot from its :attr:`spec` (as saved with a tracking result)."""
        if "team" in spec:
            return cls.team(spec["team"], spec["end_effectors"], bounds=spec.get("bounds") or None)
        return cls.load(
            spec["model"],
            spec["end_effectors"],
            spec.get("xacro_args"),
            spec.get("package_dirs", ()),
            bounds=spec.get("bounds") or None,
        )

    def unbounded(self) -> list[str]:
        """The decision variables without finite bounds on both sides.

        A continuous joint, a planar or floating base's coordinates: the local solvers need no
        bounds, a population does.
        """
        return [
            n
            for n, lo, hi in zip(self.joint_names, self.lower, self.upper)
            if not (np.isfinite(lo) and np.isfinite(hi))
        ]

    @property
    def dof(self) -> int:
        """D, the number of decision variables (the reduced model's nv less its mimic followers)."""
        return self.variables.dof

    @property
    def n_ee(self) -> int:
        """The number of end-effectors (the first is the master)."""
        return len(self.end_effectors)

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """``(lower (D,), upper (D,))`` [m or rad] from the model's limits and the overrides."""
        return self.lower.copy(), self.upper.copy()

    @property
    def backend(self) -> str:
        """Name of the forward kinematics backend in use."""
        return self._fk.name

    @property
    def tree(self) -> KinematicTree | None:
        """The :class:`~coopik.model.kinematics.KinematicTree` (None with the Pinocchio backend)."""
        return getattr(self._fk, "tree", None)

    @property
    def tree_arrays(self) -> TreeArrays | None:
        """The tree packed for compiled kernels, :class:`~coopik.model.kinematics.TreeArrays`.

        None with the Pinocchio backend; built once, so per-call code can pass it without repacking.
        """
        return getattr(self._fk, "arrays", None)

    @property
    def neutral(self) -> np.ndarray:
        """The model's neutral configuration as a decision vector, clipped into the bounds."""
        return np.clip(self.from_q(self.variables.neutral_q), self.lower, self.upper)

    @property
    def middle(self) -> np.ndarray:
        """The middle of the bounds (D,); the neutral value where a variable is unbounded."""
        finite = np.isfinite(self.lower) & np.isfinite(self.upper)
        return np.where(
            finite, 0.5 * (np.where(finite, self.lower, 0.0) + np.where(finite, self.upper, 0.0)), self.neutral
        )

    def to_q(self, x: np.ndarray) -> np.ndarray:
        """Decision vector (D,) -> Pinocchio configuration (nq,) of the reduced model.

        Per joint: the value of a revolute or prismatic joint; the angle of a continuous joint
        (q holds its cos and sin); a planar joint's child frame x, y [m] and theta [rad] in the
        parent frame (q = x, y, cos, sin); a floating joint's x, y, z [m] and roll, pitch, yaw
        [rad] with R = Rz(yaw) Ry(pitch) Rx(roll) (q = position, quaternion); Pinocchio's
        tangent coordinates for any other multi-DOF joint. A mimic follower gets
        ``multiplier * leader + offset`` (its leader's value in x).
        """
        x = np.asarray(x, dtype=float)
        if x.shape != (self.dof,):
            raise InputError(f"x must have shape ({self.dof},), got {x.shape}", name="x")
        return self.variables.to_q(x)

    def from_q(self, q: np.ndarray) -> np.ndarray:
        """Pinocchio configuration (nq,) of the reduced model -> decision vector (D,).

        See :meth:`to_q`; mimic followers' values are dropped (their leaders decide them).
        """
        q = np.asarray(q, dtype=float)
        if q.shape != (self.model.nq,):
            raise InputError(f"q must have shape ({self.model.nq},), got {q.shape}", name="q")
        return self.variables.from_q(q)

    def tangent_map(self, x: np.ndarray) -> np.ndarray:
        """(nv, D): Pinocchio's velocity ``v`` per unit change of the decision variables at ``x``.

        See :meth:`~coopik.model.variables.DecisionVariables.tangent_map`.
        """
        return self.variables.tangent_map(x)

    def full_q(self, x: np.ndarray) -> np.ndarray:
        """Decision vector -> configuration of the full model.

        Locked joints at neutral, every mimic follower, locked or not, at
        ``multiplier * leader + offset``.
        """
        q = self._q_lock.copy()
        qr = self.to_q(x)
        for j in range(1, self.model.njoints):
            jf = self.full_model.getJointId(self.model.names[j])
            jr = self.model.joints[j]
            q[self.full_model.joints[jf].idx_q : self.full_model.joints[jf].idx_q + jr.nq] = qr[
                jr.idx_q : jr.idx_q + jr.nq
            ]
        return apply_mimic(self.full_model, q, self._mimic_full) if self._mimic_full else q

    def check_population(self, X: np.ndarray, name: str = "X") -> np.ndarray:
        """``X`` as a C-contiguous float array of shape (N, D), or an :class:`InputError`."""
        X = np.asarray(X, dtype=np.float64)
        if X.ndim == 1:
            X = X[None, :]
        if X.ndim != 2 or X.shape[1] != self.dof:
            raise InputError(f"{name} must have shape (N, {self.dof}) or ({self.dof},), got {X.shape}")
        # compiled: this check sits in front of every batched FK call, and numpy's take longer
        # than the kinematics of a small population
        if not all_finite(X):
            raise InputError(f"{name} has NaN or infinite entries")
        return X if X.flags.c_contiguous else np.ascontiguousarray(X)

    def check_configuration(self, x: np.ndarray, name: str = "x") -> np.ndarray:
        """``x`` as a finite (D,) float array within the bounds.

        Raises:
            InputError: naming ``name`` and every joint outside its bounds.
        """
        try:
            x = np.asarray(x, dtype=np.float64)
        except (TypeError, ValueError):
            raise InputError(f"{name} must be {self.dof} numbers, got {x!r}") from None
        if x.shape != (self.dof,):
            raise InputError(f"{name} must have shape ({self.dof},), got {x.shape}")
        if not x.flags.c_contiguous:
            x = np.ascontiguousarray(x)
        # one compiled pass: this check sits in front of every solve, and numpy's take longer than it
        status = finite_in_box(x, self.lower, self.upper)
        if status == 1:
            raise InputError(f"{name} has NaN or infinite entries: {x.tolist()}")
        if status == 2:
            outside = [
                f"{n} = {v:.6g} not in [{lo:.6g}, {hi:.6g}]"
                for n, v, lo, hi in zip(self.joint_names, x, self.lower, self.upper)
                if not lo <= v <= hi
            ]
            raise InputError(f"{name} lies outside the bounds: " + "; ".join(outside))
        return x

    def in_bounds(self, X: np.ndarray) -> np.ndarray:
        """(N,) bool: rows of X within the bounds (inclusive)."""
        X = np.atleast_2d(X)
        return np.all((X >= self.lower) & (X <= self.upper), axis=1)

    def sample(self, n: int, rng: np.random.Generator | int | None = None) -> np.ndarray:
        """``n`` configurations uniform within the bounds (n, D).

        Raises:
            BoundsError: a decision variable is unbounded (give it bounds).
        """
        from coopik._core.seeds import as_generator

        unbounded = self.unbounded()
        if unbounded:
            raise BoundsError(f"cannot sample uniformly: no finite bounds for {', '.join(unbounded)}")
        rng = as_generator(rng)
        return self.lower + rng.random((n, self.dof)) * (self.upper - self.lower)

    # ---- kinematics ---------------------------------------------------------------------

    def positions(self, X: np.ndarray) -> np.ndarray:
        """End-effector positions [m] of a population: (N, D) -> (N, n_ee, 3)."""
        return self._fk.positions(self.check_population(X))

    def placements(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """End-effector positions (N, n_ee, 3) [m] and rotations (N, n_ee, 3, 3)."""
        return self._fk.placements(self.check_population(X))

    def jacobians(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """End-effector positions, rotations and Jacobians of a population.

        Positions (N, n_ee, 3) [m], rotations (N, n_ee, 3, 3) and Jacobians (N, n_ee, 6, D), in
        Pinocchio's ``LOCAL_WORLD_ALIGNED`` convention: rows 0-2 the frame origin's linear
        velocity, rows 3-5 its angular velocity, both in world axes, per unit change of each
        decision variable.
        """
        return self._fk.jacobians(self.check_population(X))

    def reach(self) -> np.ndarray:
        """(n_ee,) an upper bound of each end-effector's distance from the world origin [m].

        The sum of every joint offset, prismatic stroke and frame offset along the chain: no
        configuration within the bounds can place the end-effector farther.
        """
        return self._reach.copy()

    def frame_names(self) -> list[str]:
        """Every frame of the full model."""
        return [f.name for f in self.full_model.frames]

    def visual_model(self) -> tuple[pin.Model, pin.GeometryModel]:
        """The full model and its visual geometry (``package://`` resolved), for viewers."""
        if self.source is None:
            raise ModelError("this robot was built from a bare Pinocchio model and has no visual geometry")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                geom = pin.buildGeomFromUrdfString(
                    self.full_model, self.source.xml, pin.GeometryType.VISUAL, package_dirs=self.source.package_dirs
                )
            except Exception as err:
                raise ModelError(f"{self.source.origin}: could not load the visual geometry: {err}") from None
        return self.full_model, geom

    def describe(self) -> str:
        """A table of the decision variables, their bounds and the end-effector frames."""
        origin = self.source.origin if self.source is not None else self.model.name
        lines = [f"model: {origin}", f"backend: {self.backend}", f"decision variables (D = {self.dof}):"]
        width = max(len(n) for n in self.joint_names)
        for i, name in enumerate(self.joint_names):
            lines.append(f"  {i:3d}  {name:<{width}}  [{self.lower[i]: .6f}, {self.upper[i]: .6f}]")
        if self.mimic:
            lines.append(f"mimic followers (computed from their leaders, not decided) ({len(self.mimic)}):")
            wf = max(len(f) for f in self.mimic)
            for follower, (leader, m, o) in self.mimic.items():
                lines.append(f"  {follower:<{wf}}  mimics {leader} x {m:g} {'-' if o < 0 else '+'} {abs(o):g}")
        lines.append("end-effectors (master first): " + ", ".join(self.end_effectors))
        if self.locked_joints:
            lines.append(f"locked at neutral ({len(self.locked_joints)}): " + ", ".join(self.locked_joints))
        return "\n".join(lines)

    def __repr__(self) -> str:
        return f"CooperativeRobot(dof={self.dof}, end_effectors={self.end_effectors}, backend='{self.backend}')"
