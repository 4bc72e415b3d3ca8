"""Cooperative mobile manipulators as one Pinocchio model.

:class:`CooperativeRobot` loads a URDF or xacro description (validated with yourdfpy,
parsed by Pinocchio), keeps the joints on the chains from the root to the end-effector
frames as decision variables (every other joint is locked at the neutral configuration),
takes their bounds from the model's limits and evaluates forward kinematics of whole
populations through a compiled kernel built from the model's own tree.
"""

from __future__ import annotations

import difflib
import importlib.metadata
import importlib.resources
import io
import logging
import warnings
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pinocchio as pin

from .exceptions import BoundsError, FrameNotFound, InputError, JointNotFound, ModelError
from .kinematics import make_backend
from .kinematics.compiled import all_finite

__all__ = [
    "CooperativeRobot",
    "ModelSource",
    "load_model_source",
    "example_robot_data_dir",
    "example_robot_data_names",
    "youbots_xacro_path",
]

YOUBOT_END_EFFECTORS = ("mm1_tool", "mm2_tool")
_PRISMATIC_JOINTS = ("JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned")


def youbots_xacro_path() -> Path:
    """Path of the paper's two-youBot description shipped with coopik."""
    try:
        return Path(str(importlib.resources.files("coopik.urdf") / "coop_youbots.urdf.xacro"))
    except ModuleNotFoundError:
        # a source checkout imported without installing: urdf/ sits beside the package
        return Path(__file__).resolve().parent.parent / "urdf" / "coop_youbots.urdf.xacro"


def example_robot_data_dir() -> Path:
    """The ``robots`` folder of the installed example-robot-data wheel (data only, no loader)."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        raise ModelError("example-robot-data is not installed (pip install example-robot-data)") from None
    path = Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))
    if not path.is_dir():
        raise ModelError(f"example-robot-data is installed but its robots folder is missing: {path}")
    return path


def _example_robot_data_files() -> dict[str, Path]:
    root = example_robot_data_dir()
    files: dict[str, Path] = {}
    for pattern in ("*/robots/*.urdf", "*/urdf/*.urdf"):
        for f in sorted(root.glob(pattern)):
            files.setdefault(f.stem, f)
    return files


def example_robot_data_names() -> list[str]:
    """Names accepted by :meth:`CooperativeRobot.from_example_robot_data` (URDF file stems)."""
    return sorted(_example_robot_data_files())


class ModelSource:
    """A robot description expanded to URDF text, with where to find its meshes."""

    def __init__(self, xml: str, origin: str, package_dirs: Sequence[str]):
        self.xml = xml  # the URDF text
        self.origin = origin  # the file (or example-robot-data name) it came from
        self.package_dirs = [str(p) for p in package_dirs]  # folders holding package:// roots


def _expand(path: Path, xacro_args: Mapping[str, str]) -> str:
    if path.suffix != ".xacro":
        if xacro_args:
            raise ModelError(f"{path}: xacro_args given, but the file is not a .xacro file")
        return path.read_text()
    import xacro

    try:
        doc = xacro.process_file(str(path), mappings={str(k): str(v) for k, v in xacro_args.items()})
    except Exception as err:  # xacro raises XacroException, XML and substitution errors alike
        raise ModelError(f"{path}: xacro could not expand the file: {' '.join(str(err).split())}") from None
    return doc.toprettyxml(indent="  ")


def _validate_urdf(xml: str, origin: str) -> None:
    import yourdfpy

    # yourdfpy logs what it skips; its errors come back through validate().
    logging.getLogger("yourdfpy").setLevel(logging.ERROR)
    try:
        # bytes, not text: lxml refuses a str that carries an encoding declaration
        urdf = yourdfpy.URDF.load(io.BytesIO(xml.encode("utf-8")), build_scene_graph=False, load_meshes=False)
    except Exception as err:
        raise ModelError(f"{origin}: not a valid URDF: {err}") from None
    errors: list = []
    urdf.validate(validation_fn=lambda errs: errors.extend(errs) or not errs)
    if errors:
        listed = "; ".join(str(e) for e in errors[:5])
        raise ModelError(f"{origin}: the URDF has {len(errors)} problem(s): {listed}")
    links = {link.name for link in urdf.robot.links}
    for joint in urdf.robot.joints:
        for role, link in (("parent", joint.parent), ("child", joint.child)):
            if link not in links:
                raise ModelError(f"{origin}: joint '{joint.name}' names {role} link '{link}', which does not exist")


def load_model_source(
    model: str | Path,
    xacro_args: Mapping[str, str] | None = None,
    package_dirs: Sequence[str | Path] = (),
) -> ModelSource:
    """Expand and validate a robot description.

    Args:
        model: a ``.urdf``/``.xacro`` path, the name of an example-robot-data robot, or
            ``"youbots"`` for the paper's pair shipped with coopik.
        xacro_args: xacro arguments (``name: value``).
        package_dirs: folders in which ``package://`` URIs are looked up.

    Raises:
        ModelError: the file is missing, xacro fails, or the URDF is invalid.
    """
    path = youbots_xacro_path() if str(model) == "youbots" else Path(model)
    dirs = [str(p) for p in package_dirs]
    if path.is_file():
        xml = _expand(path, xacro_args or {})
        origin = str(path)
        dirs = dirs + [str(path.resolve().parent)]
    elif path.suffix in (".urdf", ".xacro") or len(path.parts) > 1:
        raise ModelError(f"robot description not found: {path} (no such file)")
    else:
        files = _example_robot_data_files()
        if str(model) not in files:
            raise ModelError(
                f"'{model}' is neither a file nor an example-robot-data robot; known robots: {', '.join(sorted(files))}"
            )
        xml = files[str(model)].read_text()
        origin = f"example-robot-data:{model}"
        # its URDFs use both package://<robot>_description/... and package://example-robot-data/...
        robots = example_robot_data_dir()
        dirs = dirs + [str(robots), str(robots.parent.parent)]
    _validate_urdf(xml, origin)
    return ModelSource(xml, origin, dirs)


def _build_model(source: ModelSource) -> pin.Model:
    try:
        return pin.buildModelFromXML(source.xml)
    except Exception as err:
        raise ModelError(f"{source.origin}: Pinocchio could not build a model: {err}") from None


def _is_finite_limit(value: float) -> bool:
    # Pinocchio stores "no limit" as +-inf or +-max double.
    return bool(np.isfinite(value)) and abs(value) < 1e10


class CooperativeRobot:
    """Several manipulators (mobile or not) in one Pinocchio model, one end-effector each.

    The decision vector ``x`` has one real per velocity DOF of the joints on the chains from
    the root to the end-effector frames, in the model's joint order. ``to_q`` maps it to a
    Pinocchio configuration (a continuous joint's angle becomes cos/sin).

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
    ):
        """Build from a Pinocchio model (see the class methods for files).

        Args:
            full_model: the whole model; joints off the end-effector chains are locked.
            end_effectors: frame names, master first (at least one).
            bounds: ``joint name -> (lower, upper)`` overriding or completing the model's limits.
            source: where the model came from (kept for visuals and messages).
            backend: forward kinematics backend, ``auto``, ``compiled`` or ``pinocchio``.

        Raises:
            FrameNotFound: an end-effector frame the model does not have.
            BoundsError: a decision variable without finite bounds.
        """
        origin = source.origin if source is not None else full_model.name
        self.source = source
        if isinstance(end_effectors, str):
            end_effectors = [end_effectors]
        self.end_effectors = [str(e) for e in end_effectors]
        if not self.end_effectors:
            raise FrameNotFound(f"{origin}: give at least one end-effector frame")
        links = [f.name for f in full_model.frames if f.type == pin.FrameType.BODY]
        for name in self.end_effectors:
            if not full_model.existFrame(name):
                close = difflib.get_close_matches(name, [f.name for f in full_model.frames], n=3)
                hint = f" (did you mean {', '.join(close)}?)" if close else ""
                raise FrameNotFound(
                    f"{origin}: no frame named '{name}'{hint}; the model's link frames are: {', '.join(links)}"
                )
        if len(set(self.end_effectors)) != len(self.end_effectors):
            raise FrameNotFound(f"{origin}: end-effector frames repeat: {self.end_effectors}")

        on_chain: set[int] = set()
        for name in self.end_effectors:
            j = full_model.frames[full_model.getFrameId(name)].parentJoint
            while j > 0:
                on_chain.add(j)
                j = full_model.parents[j]
        self.locked_joints = [full_model.names[j] for j in range(1, full_model.njoints) if j not in on_chain]
        locked_ids = [j for j in range(1, full_model.njoints) if j not in on_chain]
        self.full_model = full_model
        self._q_lock = pin.neutral(full_model)
        if locked_ids:
            self.model = pin.buildReducedModel(full_model, locked_ids, self._q_lock)
        else:
            self.model = full_model
        self.frame_ids = [self.model.getFrameId(name) for name in self.end_effectors]
        self._neutral_q = pin.neutral(self.model)
        self.joint_names = self._variable_names()
        self.lower, self.upper = self._bounds(bounds or {}, origin)
        self._fk = make_backend(self.model, self.frame_ids, self.to_q, backend)
        self._reach: np.ndarray | None = None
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
    ) -> "CooperativeRobot":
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
    ) -> "CooperativeRobot":
        """Load a robot shipped by example-robot-data, e.g. ``tiago_dual``."""
        files = _example_robot_data_files()
        if name not in files:
            raise ModelError(f"no example-robot-data robot '{name}'; known robots: {', '.join(sorted(files))}")
        return cls.load(name, end_effectors, bounds=bounds, backend=backend)

    @classmethod
    def youbots(cls, *, backend: str = "auto", xacro_args: Mapping[str, str] | None = None) -> "CooperativeRobot":
        """The paper's two KUKA youBots (``urdf/coop_youbots.urdf.xacro``), ``mm1_`` the master."""
        return cls.load("youbots", YOUBOT_END_EFFECTORS, xacro_args, backend=backend)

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
    ) -> "CooperativeRobot":
        """A file path or an example-robot-data name, whichever ``model`` is."""
        source = load_model_source(model, xacro_args, package_dirs)
        robot = cls(_build_model(source), end_effectors, bounds=bounds, source=source, backend=backend)
        robot.spec = {
            "model": str(Path(model).resolve()) if str(model) != "youbots" and Path(model).is_file() else str(model),
            "end_effectors": list(robot.end_effectors),
            "xacro_args": dict(xacro_args or {}),
            "package_dirs": [str(Path(p).resolve()) for p in package_dirs],
            "bounds": {k: [float(v) for v in b] for k, b in (bounds or {}).items()},
        }
        return robot

    @classmethod
    def from_spec(cls, spec: Mapping) -> "CooperativeRobot":
        """Rebuild a robot from its :attr:`spec` (as saved with a tracking result)."""
        return cls.load(
            spec["model"], spec["end_effectors"], spec.get("xacro_args"), spec.get("package_dirs", ()),
            bounds=spec.get("bounds") or None,
        )  # fmt: skip

    # ---- decision variables -------------------------------------------------------------

    def _variable_names(self) -> list[str]:
        names = []
        for j in range(1, self.model.njoints):
            nv = self.model.joints[j].nv
            base = self.model.names[j]
            names += [base] if nv == 1 else [f"{base}:{k}" for k in range(nv)]
        return names

    def _bounds(self, overrides: Mapping[str, Sequence[float]], origin: str) -> tuple[np.ndarray, np.ndarray]:
        lower = np.full(self.dof, -np.inf)
        upper = np.full(self.dof, np.inf)
        for j in range(1, self.model.njoints):
            joint = self.model.joints[j]
            if joint.nq == 1 and joint.nv == 1:
                lower[joint.idx_v] = self.model.lowerPositionLimit[joint.idx_q]
                upper[joint.idx_v] = self.model.upperPositionLimit[joint.idx_q]
        for name, value in overrides.items():
            if name not in self.joint_names:
                raise JointNotFound(
                    f"{origin}: bounds given for '{name}', which is not a decision variable; "
                    f"the decision variables are: {', '.join(self.joint_names)}"
                )
            try:
                lo, hi = (float(v) for v in value)
            except (TypeError, ValueError):
                raise BoundsError(f"{origin}: bounds of '{name}' must be two numbers [lower, upper], got {value!r}") from None
            if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
                raise BoundsError(f"{origin}: bounds of '{name}' must be finite with lower < upper, got [{lo}, {hi}]")
            i = self.joint_names.index(name)
            lower[i], upper[i] = lo, hi
        unbounded = [n for n, lo, hi in zip(self.joint_names, lower, upper) if not (_is_finite_limit(lo) and _is_finite_limit(hi))]
        if unbounded:
            raise BoundsError(
                f"{origin}: joint(s) {', '.join(unbounded)} have no finite limits; "
                "give explicit bounds, e.g. bounds={'" + unbounded[0] + "': (-3.14, 3.14)}"
            )
        bad = [n for n, lo, hi in zip(self.joint_names, lower, upper) if not lo < hi]
        if bad:
            raise BoundsError(f"{origin}: joint(s) {', '.join(bad)} have lower >= upper limits")
        return lower, upper

    @property
    def dof(self) -> int:
        """D, the number of decision variables."""
        return self.model.nv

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
    def tree(self):
        """The :class:`~coopik.kinematics.KinematicTree` (None with the Pinocchio backend)."""
        return getattr(self._fk, "tree", None)

    @property
    def tree_arrays(self):
        """The tree packed for compiled kernels, :class:`~coopik.kinematics.TreeArrays` (None with
        the Pinocchio backend); built once, so per-call code can pass it without repacking."""
        return getattr(self._fk, "arrays", None)

    @property
    def neutral(self) -> np.ndarray:
        """The model's neutral configuration as a decision vector, clipped into the bounds."""
        return np.clip(self.from_q(self._neutral_q), self.lower, self.upper)

    @property
    def middle(self) -> np.ndarray:
        """The middle of the bounds (D,)."""
        return 0.5 * (self.lower + self.upper)

    def to_q(self, x: np.ndarray) -> np.ndarray:
        """Decision vector (D,) -> Pinocchio configuration (nq,) of the reduced model.

        One real per velocity DOF, mapped by Pinocchio's ``integrate`` from the neutral
        configuration: the joint value for revolute and prismatic joints, the angle for a
        continuous joint (q holds its cos and sin), tangent (exponential-map) coordinates for
        multi-DOF joints such as planar or free-flyer ones.
        """
        x = np.asarray(x, dtype=float)
        if x.shape != (self.dof,):
            raise InputError(f"x must have shape ({self.dof},), got {x.shape}")
        return pin.integrate(self.model, self._neutral_q, x)

    def from_q(self, q: np.ndarray) -> np.ndarray:
        """Pinocchio configuration (nq,) of the reduced model -> decision vector (D,)."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.model.nq,):
            raise InputError(f"q must have shape ({self.model.nq},), got {q.shape}")
        return pin.difference(self.model, self._neutral_q, q)

    def full_q(self, x: np.ndarray) -> np.ndarray:
        """Decision vector -> configuration of the full model (locked joints at neutral)."""
        q = self._q_lock.copy()
        qr = self.to_q(x)
        for j in range(1, self.model.njoints):
            jf = self.full_model.getJointId(self.model.names[j])
            jr = self.model.joints[j]
            q[self.full_model.joints[jf].idx_q : self.full_model.joints[jf].idx_q + jr.nq] = qr[jr.idx_q : jr.idx_q + jr.nq]
        return q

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
        """``x`` as a finite (D,) float array within the bounds, or an :class:`InputError`
        naming ``name`` and every joint outside its bounds."""
        try:
            x = np.asarray(x, dtype=np.float64)
        except (TypeError, ValueError):
            raise InputError(f"{name} must be {self.dof} numbers, got {x!r}") from None
        if x.shape != (self.dof,):
            raise InputError(f"{name} must have shape ({self.dof},), got {x.shape}")
        if not all_finite(x[None]):
            raise InputError(f"{name} has NaN or infinite entries: {x.tolist()}")
        if not ((x >= self.lower) & (x <= self.upper)).all():
            outside = [f"{n} = {v:.6g} not in [{lo:.6g}, {hi:.6g}]"
                       for n, v, lo, hi in zip(self.joint_names, x, self.lower, self.upper) if not lo <= v <= hi]  # fmt: skip
            raise InputError(f"{name} lies outside the bounds: " + "; ".join(outside))
        return np.ascontiguousarray(x)

    def in_bounds(self, X: np.ndarray) -> np.ndarray:
        """(N,) bool: rows of X within the bounds (inclusive)."""
        X = np.atleast_2d(X)
        return np.all((X >= self.lower) & (X <= self.upper), axis=1)

    def sample(self, n: int, rng: np.random.Generator | int | None = None) -> np.ndarray:
        """``n`` configurations uniform within the bounds (n, D)."""
        from .optimizers.base import as_generator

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
        """End-effector positions (N, n_ee, 3) [m], rotations (N, n_ee, 3, 3) and Jacobians
        (N, n_ee, 6, D) of a population, in Pinocchio's ``LOCAL_WORLD_ALIGNED`` convention:
        rows 0-2 the frame origin's linear velocity, rows 3-5 its angular velocity, both in
        world axes, per unit change of each decision variable."""
        return self._fk.jacobians(self.check_population(X))

    def reach(self) -> np.ndarray:
        """(n_ee,) an upper bound of each end-effector's distance from the world origin [m].

        The sum of every joint offset, prismatic stroke and frame offset along the chain: no
        configuration within the bounds can place the end-effector farther.
        """
        if self._reach is not None:
            return self._reach.copy()
        model = self.model
        out = np.empty(self.n_ee)
        for k, fid in enumerate(self.frame_ids):
            frame = model.frames[fid]
            total = float(np.linalg.norm(frame.placement.translation))
            j = frame.parentJoint
            while j > 0:
                total += float(np.linalg.norm(model.jointPlacements[j].translation))
                joint = model.joints[j]
                name = joint.shortname()
                if name in _PRISMATIC_JOINTS:
                    i = joint.idx_v
                    total += max(abs(self.lower[i]), abs(self.upper[i]))
                elif joint.nv > 1:  # planar, free-flyer, ...: their translation has no simple bound here
                    total = np.inf
                j = model.parents[j]
            out[k] = total
        self._reach = out  # every solve checks its targets against it
        return out.copy()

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
        lines.append("end-effectors (master first): " + ", ".join(self.end_effectors))
        if self.locked_joints:
            lines.append(f"locked at neutral ({len(self.locked_joints)}): " + ", ".join(self.locked_joints))
        return "\n".join(lines)

    def __repr__(self) -> str:
        return f"CooperativeRobot(dof={self.dof}, end_effectors={self.end_effectors}, backend='{self.backend}')"
