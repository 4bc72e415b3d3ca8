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
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from .exceptions import BoundsError, FrameNotFound, InputError, JointNotFound, ModelError
from .kinematics import make_backend
from .kinematics.compiled import all_finite, finite_in_box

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
# names of the decision variables of multi-DOF joints, after the joint's name and a colon
_VARIABLES = {"JointModelPlanar": ("x", "y", "theta"), "JointModelFreeFlyer": ("x", "y", "z", "roll", "pitch", "yaw")}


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

    class Arguments(dict):
        """xacro's argument table, remembering the names the file declares or reads: xacro asks
        ``name not in args`` at every ``<xacro:arg>`` it processes (included files too) and looks
        ``args[name]`` up for ``$(arg name)`` and ``xacro.arg(name)``.
        """

        def __init__(self, given: Mapping[str, str]):
            super().__init__(given)
            self.known: set[str] = set()

        def __contains__(self, name):
            self.known.add(name)
            return super().__contains__(name)

        def __getitem__(self, name):
            self.known.add(name)
            return super().__getitem__(name)

    given = Arguments({str(k): str(v) for k, v in xacro_args.items()})
    try:
        doc = xacro.process_file(str(path), mappings=given)
    except Exception as err:  # xacro raises XacroException, XML and substitution errors alike
        raise ModelError(f"{path}: xacro could not expand the file: {' '.join(str(err).split())}") from None
    unknown = [name for name in xacro_args if str(name) not in given.known]
    if unknown:
        what = "argument" if len(unknown) == 1 else "arguments"
        declared = f"declares: {', '.join(sorted(given.known))}" if given.known else "declares none"
        raise ModelError(
            f"{path}: unknown xacro {what} {', '.join(repr(str(n)) for n in unknown)}; the file {declared}"
        )
    return doc.toprettyxml(indent="  ")


# yourdfpy's complaints about what the URDF spec leaves optional: a <limit> without lower/upper
# (read as 0 by urdfdom and Pinocchio). Everything else it reports is an error.
_OPTIONAL_LIMIT_PROBLEMS = {
    "Tag <limit> of joint is missing attribute 'lower'.": "lower",
    "Tag <limit> of joint is missing attribute 'upper'.": "upper",
}


def _urdf_problems(urdf) -> list[tuple[str, str, str]]:
    """Yourdfpy's validation problems as ``(kind, element name, message)``; kind is ``joint``,
    ``link`` or ``""`` for the robot as a whole.
    """
    errors: list = []
    urdf.validate(validation_fn=lambda errs: errors.extend(errs) or not errs)
    if not errors:
        return []
    problems: list[tuple[str, str, str]] = []
    checks = (
        ("link", urdf.robot.links, getattr(urdf, "_validate_link", None)),
        ("joint", urdf.robot.joints, getattr(urdf, "_validate_joint", None)),
    )
    if all(check is not None for _, _, check in checks):
        # the same checks element by element, to know which joint or link each problem concerns
        for kind, elements, check in checks:
            for element in elements:
                urdf._errors = []
                check(element)
                problems += [(kind, str(element.name), getattr(e, "msg", str(e))) for e in urdf._errors]
        urdf._errors = []
    if len(problems) != len(errors):  # another yourdfpy: report them as it does
        problems = [("", "", getattr(e, "msg", str(e))) for e in errors]
    return problems


def _chains(urdf, frames: Sequence[str]) -> dict[str, str]:
    """``joint name -> end-effector frame`` for the joints from the root to each frame (a frame is
    a link or a joint of the URDF, as in Pinocchio); frames the file lacks are skipped.
    """
    by_child = {j.child: j for j in urdf.robot.joints}
    joints = {j.name: j for j in urdf.robot.joints}
    chains: dict[str, str] = {}
    for frame in frames:
        link = joints[frame].child if frame in joints else frame
        seen: set[str] = set()
        while link in by_child and link not in seen:
            seen.add(link)
            chains.setdefault(by_child[link].name, frame)
            link = by_child[link].parent
    return chains


def _validate_urdf(
    xml: str, origin: str, end_effectors: Sequence[str] | None = None, bounded: Sequence[str] = ()
) -> None:
    from xml.etree import ElementTree

    import yourdfpy

    # a strict parse first: yourdfpy falls back to a recovering parser that accepts a truncated
    # file, and Pinocchio's prints its complaints on stderr
    try:
        root = ElementTree.fromstring(xml.encode("utf-8"))
    except ElementTree.ParseError as err:
        raise ModelError(f"{origin}: not well-formed XML: {err}") from None
    if root.tag != "robot":
        raise ModelError(f"{origin}: not a URDF: the root element is <{root.tag}>, not <robot>")
    # yourdfpy logs what it skips; its errors come back through validate().
    logging.getLogger("yourdfpy").setLevel(logging.ERROR)
    try:
        # bytes, not text: lxml refuses a str that carries an encoding declaration
        urdf = yourdfpy.URDF.load(io.BytesIO(xml.encode("utf-8")), build_scene_graph=False, load_meshes=False)
    except Exception as err:
        raise ModelError(f"{origin}: not a valid URDF: {err}") from None
    errors, unlimited = [], {}  # unlimited: joint -> the optional limits it lacks
    for kind, name, message in _urdf_problems(urdf):
        if kind == "joint" and message in _OPTIONAL_LIMIT_PROBLEMS:
            unlimited.setdefault(name, []).append(_OPTIONAL_LIMIT_PROBLEMS[message])
        else:
            errors.append(f"{kind} '{name}': {message.rstrip('.')}" if kind else message.rstrip("."))
    if errors:
        listed = "; ".join(errors[:5]) + ("; ..." if len(errors) > 5 else "")
        raise ModelError(f"{origin}: the URDF has {len(errors)} problem(s): {listed}")
    links = {link.name for link in urdf.robot.links}
    for joint in urdf.robot.joints:
        for role, link in (("parent", joint.parent), ("child", joint.child)):
            if link not in links:
                raise ModelError(f"{origin}: joint '{joint.name}' names {role} link '{link}', which does not exist")
    if not unlimited:
        return
    chains = _chains(urdf, end_effectors or ())
    strict = {name: lacks for name, lacks in unlimited.items() if name in chains and name not in bounded}
    if strict:
        listed = "; ".join(
            f"'{n}' (to '{chains[n]}') lacks {' and '.join(repr(m) for m in lacks)}" for n, lacks in strict.items()
        )
        first = next(iter(strict))
        raise BoundsError(
            f"{origin}: joint(s) on the end-effector chains without position limits: {listed}; "
            f"add them to its <limit>, or give bounds, e.g. bounds={{'{first}': (lower, upper)}}"
        )
    off = [name for name in unlimited if name not in chains]
    if off:
        where = "off the end-effector chains, locked" if end_effectors else "fine off the end-effector chains (locked)"
        warnings.warn(
            f"{origin}: joint(s) {', '.join(off)} have no 'lower'/'upper' position limit "
            f"(optional in URDF, read as 0): {where}",
            UserWarning,
            stacklevel=3,
        )


def load_model_source(
    model: str | Path,
    xacro_args: Mapping[str, str] | None = None,
    package_dirs: Sequence[str | Path] = (),
    *,
    end_effectors: Sequence[str] | None = None,
    bounds: Mapping[str, Sequence[float]] | Sequence[str] = (),
) -> ModelSource:
    """Expand and validate a robot description.

    The URDF spec makes ``lower``/``upper`` of a ``<limit>`` optional: a joint without them loads
    (a warning names it) as long as it is off the chains to ``end_effectors`` (it will be locked);
    on a chain it is a :class:`BoundsError` naming it, unless ``bounds`` gives its range.

    Args:
        model: a ``.urdf``/``.xacro`` path, the name of an example-robot-data robot, or
            ``"youbots"`` for the paper's pair shipped with coopik.
        xacro_args: xacro arguments (``name: value``); each must be one the file declares.
        package_dirs: folders in which ``package://`` URIs are looked up.
        end_effectors: the end-effector frames, if known, to check the joints of their chains.
        bounds: the joints (names, or a ``name -> (lower, upper)`` mapping) given bounds.

    Raises:
        ModelError: the file is missing, not well-formed XML, xacro fails or is given an
            argument the file does not declare, or the URDF is invalid.
        BoundsError: a joint on an end-effector chain without position limits.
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
    if isinstance(end_effectors, str):
        end_effectors = [end_effectors]
    _validate_urdf(xml, origin, end_effectors, [str(name) for name in bounds])
    return ModelSource(xml, origin, dirs)


def _build_model(source: ModelSource) -> pin.Model:
    import os
    import sys
    import tempfile

    # urdfdom, Pinocchio's parser, prints its reasons on file descriptor 2: keep them for the
    # message (and pass them on if the model builds after all)
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as chatter:
        os.dup2(chatter.fileno(), 2)
        try:
            model = pin.buildModelFromXML(source.xml)
            err = None
        except Exception as caught:
            model, err = None, caught
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        chatter.seek(0)
        said = chatter.read().decode("utf-8", "replace")
    if model is not None:
        if said:
            sys.stderr.write(said)
        return model
    reasons = [line.split(":", 1)[1].strip() for line in said.splitlines() if line.strip().startswith("Error:")]
    why = f"{reasons[0]} ({err})" if reasons else str(err)
    raise ModelError(f"{source.origin}: Pinocchio could not build a model: {' '.join(why.split())}") from None


def _is_finite_limit(value: float) -> bool:
    # Pinocchio stores "no limit" as +-inf or +-max double.
    return bool(np.isfinite(value)) and abs(value) < 1e10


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
                (a mimic follower's name overrides the follower's limits, see :meth:`_bounds`).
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

        relations = self._mimic_relations(source) if mimic is None else {str(f): tuple(r) for f, r in mimic.items()}
        # every follower of the full model -> (its first leader, multiplier, offset)
        self._mimic_full = self._resolve_mimic(full_model, relations, origin)
        on_chain: set[int] = set()
        for name in self.end_effectors:
            j = full_model.frames[full_model.getFrameId(name)].parentJoint
            while j > 0:
                on_chain.add(j)
                j = full_model.parents[j]
        # a follower on a chain moves its end-effector by its leader: the leader is decided
        on_chain |= {
            full_model.getJointId(lead)
            for f, (lead, _, _) in self._mimic_full.items()
            if full_model.getJointId(f) in on_chain
        }
        self.locked_joints = [full_model.names[j] for j in range(1, full_model.njoints) if j not in on_chain]
        locked_ids = [j for j in range(1, full_model.njoints) if j not in on_chain]
        self.full_model = full_model
        # locked followers at their leaders' neutral values (the viewer shows the relation)
        self._q_lock = self._apply_mimic(full_model, pin.neutral(full_model), self._mimic_full)
        if locked_ids:
            self.model = pin.buildReducedModel(full_model, locked_ids, self._q_lock)
        else:
            self.model = full_model
        self.frame_ids = [self.model.getFrameId(name) for name in self.end_effectors]
        # the followers of the reduced model (their leaders are in it too): computed, not decided
        self.mimic: dict[str, tuple[str, float, float]] = {
            f: r for f, r in self._mimic_full.items() if self.model.existJointName(f)
        }
        self._dof = self.model.nv - len(self.mimic)  # followers are 1-DOF joints
        self._neutral_q = pin.neutral(self.model)
        self._layout = self._joint_layout()
        self.joint_names = self._variable_names()
        # the v index of each decision variable (followers have none)
        self._v_of_x = np.array(
            [iv + k for how, _, _, iv, nv, _, _, _ in self._layout if not how.startswith("mimic") for k in range(nv)],
            dtype=np.int64,
        )
        self.angular = self._angular()  # (D,) bool: angles [rad]; the others are lengths [m]
        self.lower, self.upper = self._bounds(bounds or {}, origin)
        self._fk = make_backend(self.model, self.frame_ids, self.to_q, backend, self.tangent_map, self.mimic)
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
        files = _example_robot_data_files()
        if name not in files:
            raise ModelError(f"no example-robot-data robot '{name}'; known robots: {', '.join(sorted(files))}")
        return cls.load(name, end_effectors, bounds=bounds, backend=backend)

    @classmethod
    def youbots(cls, *, backend: str = "auto", xacro_args: Mapping[str, str] | None = None) -> CooperativeRobot:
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
    ) -> CooperativeRobot:
        """A file path or an example-robot-data name, whichever ``model`` is."""
        source = load_model_source(model, xacro_args, package_dirs, end_effectors=end_effectors, bounds=bounds or {})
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
    def team(
        cls,
        members: Sequence,
        end_effectors: Sequence[str],
        *,
        bounds: Mapping[str, Sequence[float]] | None = None,
        backend: str = "auto",
    ) -> CooperativeRobot:
        """Several robots, each from its own model, in one world (see :mod:`coopik.team`).

        Args:
            members: :class:`~coopik.team.TeamMember` objects or mappings of their fields, e.g.
                ``{"model": "youbot", "prefix": "mm1_", "pose": [0, 0, 0]}`` or
                ``{"model": "tiago_dual", "prefix": "tg_", "base": "planar", "pose": [0, -1.2, 0]}``.
            end_effectors: frame names (with their prefixes), master first.
            bounds: ``variable name -> (lower, upper)`` overrides.
            backend: forward kinematics backend.
        """
        from .team import TeamMember, compose_team

        members = [m if isinstance(m, TeamMember) else TeamMember(**dict(m)) for m in members]
        source = compose_team(members)
        robot = cls(_build_model(source), end_effectors, bounds=bounds, source=source, backend=backend)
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

    # ---- decision variables -------------------------------------------------------------

    @staticmethod
    def _mimic_relations(source: ModelSource | None) -> dict[str, tuple[str, float, float]]:
        """``follower -> (leader, multiplier, offset)`` from the ``<mimic>`` tags of the source's
        URDF (URDF defaults: multiplier 1, offset 0); none without a source.
        """
        if source is None:
            return {}
        from xml.etree import ElementTree

        relations = {}
        for joint in ElementTree.fromstring(source.xml.encode("utf-8")).findall("joint"):
            tag = joint.find("mimic")
            if tag is not None:
                relations[str(joint.get("name"))] = (
                    str(tag.get("joint")),
                    float(tag.get("multiplier", 1.0)),
                    float(tag.get("offset", 0.0)),
                )
        return relations

    @staticmethod
    def _resolve_mimic(
        model: pin.Model, relations: Mapping[str, Sequence], origin: str
    ) -> dict[str, tuple[str, float, float]]:
        """The relations checked against ``model`` and composed through chains: a follower of a
        follower mimics the first leader, ``q = m2 (m1 q_L + o1) + o2``.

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
                raise ModelError(
                    f"{origin}: mimic joint '{follower}' (mimicking '{leader}') is not a joint of the model"
                )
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
                    raise ModelError(
                        f"{origin}: mimic joints form a cycle: {' -> '.join(cycle)} (each mimics the next)"
                    )
                path.append(leader)
            resolved[follower] = (leader, m, o)
        return resolved

    @staticmethod
    def _apply_mimic(model: pin.Model, q: np.ndarray, relations: Mapping[str, tuple[str, float, float]]) -> np.ndarray:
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

    def _variable_names(self) -> list[str]:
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

    def _joint_layout(self) -> list[tuple[str, int, int, int, int, int, float, float]]:
        """Per joint of the reduced model: (how x maps to q, idx_q, nq, idx_v, nv, ix, m, o).

        ``ix`` is the joint's first column in x: the model's v index less the followers before
        it. A mimic follower (how ``mimic``, or ``mimic_angle`` when continuous) has the column
        of its leader and ``q = m x[ix] + o``; the others have ``m, o = 1, 0``.
        """
        skipped = sorted(self.model.joints[self.model.getJointId(f)].idx_v for f in self.mimic)
        layout = []
        for j in range(1, self.model.njoints):
            joint = self.model.joints[j]
            name = joint.shortname()
            ix = joint.idx_v - int(np.searchsorted(skipped, joint.idx_v))
            if self.model.names[j] in self.mimic:
                leader, m, o = self.mimic[self.model.names[j]]
                lead = self.model.joints[self.model.getJointId(leader)]
                ix = lead.idx_v - int(np.searchsorted(skipped, lead.idx_v))
                layout.append(
                    ("mimic" if joint.nq == 1 else "mimic_angle", joint.idx_q, joint.nq, joint.idx_v, 1, ix, m, o)
                )
                continue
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
            layout.append((how, joint.idx_q, joint.nq, joint.idx_v, joint.nv, ix, 1.0, 0.0))
        return layout

    def _angular(self) -> np.ndarray:
        """(D,) bool: which decision variables are angles (the others are lengths)."""
        angular = np.ones(self.dof, dtype=bool)
        for (how, _, _, _, nv, ix, _, _), j in zip(self._layout, range(1, self.model.njoints)):
            name = self.model.joints[j].shortname()
            if how.startswith("mimic"):
                continue  # the leader's column, set by the leader
            if how == "planar":
                angular[ix : ix + 2] = False
            elif how == "floating":
                angular[ix : ix + 3] = False
            elif name in _PRISMATIC_JOINTS:
                angular[ix] = False
        return angular

    def _bounds(self, overrides: Mapping[str, Sequence[float]], origin: str) -> tuple[np.ndarray, np.ndarray]:
        """``(lower, upper)`` (D,): the model's limits, then the overrides, then each mimic
        follower's limits mapped onto its leader.

        A follower ``q_f = m q_L + o`` within ``[lo, hi]`` holds its leader within
        ``[(lo - o) / m, (hi - o) / m]`` (the ends swapped for ``m < 0``; no constraint for
        ``m = 0`` if ``o`` lies within them): the leader's bounds are the intersection of its own
        (the model's or an override) with those of every follower, on the end-effector chains
        or locked off them (the viewer shows those too). An override naming a follower replaces
        the follower's limits, not the leader's.
        """
        lower = np.full(self.dof, -np.inf)
        upper = np.full(self.dof, np.inf)
        for j, (how, iq, _, _, _, ix, _, _) in zip(range(1, self.model.njoints), self._layout):
            joint = self.model.joints[j]
            if joint.nq == 1 and joint.nv == 1 and how != "mimic":
                lo, hi = self.model.lowerPositionLimit[joint.idx_q], self.model.upperPositionLimit[joint.idx_q]
                # Pinocchio stores "no limit" as +-inf or +-max double
                lower[ix] = lo if _is_finite_limit(lo) else -np.inf
                upper[ix] = hi if _is_finite_limit(hi) else np.inf
        followed: dict[str, tuple[float, float]] = {}  # follower of a decision variable -> its limits
        for follower, (leader, _, _) in self._mimic_full.items():
            joint = self.full_model.joints[self.full_model.getJointId(follower)]
            if leader in self.joint_names:
                lo, hi = -np.inf, np.inf  # a continuous follower has no limits
                if joint.nq == 1:
                    lo, hi = (
                        self.full_model.lowerPositionLimit[joint.idx_q],
                        self.full_model.upperPositionLimit[joint.idx_q],
                    )
                followed[follower] = (lo if _is_finite_limit(lo) else -np.inf, hi if _is_finite_limit(hi) else np.inf)
        for name, value in overrides.items():
            if name not in self.joint_names and name not in followed:
                followers = f" (or the mimic followers: {', '.join(followed)})" if followed else ""
                raise JointNotFound(
                    f"{origin}: bounds given for '{name}', which is not a decision variable; "
                    f"the decision variables are: {', '.join(self.joint_names)}{followers}"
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
            i = self.joint_names.index(name)
            lower[i], upper[i] = lo, hi
        bad = [n for n, lo, hi in zip(self.joint_names, lower, upper) if not lo <= hi]
        if bad:
            raise BoundsError(f"{origin}: joint(s) {', '.join(bad)} have lower > upper limits")
        for follower, (lo, hi) in followed.items():
            leader, m, o = self._mimic_full[follower]
            i = self.joint_names.index(leader)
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
            self.joint_names.index(self.model.names[j])
            for j in range(1, self.model.njoints)
            if self.model.joints[j].nq == 1 and self.model.joints[j].nv == 1 and self.model.names[j] not in self.mimic
        }
        missing = [self.joint_names[i] for i in sorted(ranged) if not (np.isfinite(lower[i]) and np.isfinite(upper[i]))]
        if missing:
            raise BoundsError(
                f"{origin}: revolute/prismatic joint(s) {', '.join(missing)} have no finite limits in the model; "
                "give explicit bounds, e.g. bounds={'" + missing[0] + "': (-3.14, 3.14)}"
            )
        return lower, upper

    def unbounded(self) -> list[str]:
        """The decision variables without finite bounds on both sides (a continuous joint, a planar
        or floating base's coordinates): the local solvers need none, a population does.
        """
        return [
            n
            for n, lo, hi in zip(self.joint_names, self.lower, self.upper)
            if not (np.isfinite(lo) and np.isfinite(hi))
        ]

    @property
    def dof(self) -> int:
        """D, the number of decision variables (the reduced model's nv less its mimic followers)."""
        return self._dof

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
        the Pinocchio backend); built once, so per-call code can pass it without repacking.
        """
        return getattr(self._fk, "arrays", None)

    @property
    def neutral(self) -> np.ndarray:
        """The model's neutral configuration as a decision vector, clipped into the bounds."""
        return np.clip(self.from_q(self._neutral_q), self.lower, self.upper)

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
            raise InputError(f"x must have shape ({self.dof},), got {x.shape}")
        q = self._neutral_q.copy()
        tangent = None
        for how, iq, nq, iv, nv, ix, m, o in self._layout:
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
                    v[self._v_of_x] = x
                    tangent = pin.integrate(self.model, self._neutral_q, v)
                q[iq : iq + nq] = tangent[iq : iq + nq]
        return q

    def from_q(self, q: np.ndarray) -> np.ndarray:
        """Pinocchio configuration (nq,) of the reduced model -> decision vector (D,) (see
        :meth:`to_q`); mimic followers' values are dropped (their leaders decide them).
        """
        q = np.asarray(q, dtype=float)
        if q.shape != (self.model.nq,):
            raise InputError(f"q must have shape ({self.model.nq},), got {q.shape}")
        x = np.empty(self.dof)
        tangent = None
        for how, iq, nq, iv, nv, ix, _, _ in self._layout:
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
                tangent = pin.difference(self.model, self._neutral_q, q) if tangent is None else tangent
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
        for how, iq, nq, iv, nv, ix, m, o in self._layout:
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

    def full_q(self, x: np.ndarray) -> np.ndarray:
        """Decision vector -> configuration of the full model (locked joints at neutral, every
        mimic follower, locked or not, at ``multiplier * leader + offset``).
        """
        q = self._q_lock.copy()
        qr = self.to_q(x)
        for j in range(1, self.model.njoints):
            jf = self.full_model.getJointId(self.model.names[j])
            jr = self.model.joints[j]
            q[self.full_model.joints[jf].idx_q : self.full_model.joints[jf].idx_q + jr.nq] = qr[
                jr.idx_q : jr.idx_q + jr.nq
            ]
        return self._apply_mimic(self.full_model, q, self._mimic_full) if self._mimic_full else q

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
        naming ``name`` and every joint outside its bounds.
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
        from .optimizers.base import as_generator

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
        """End-effector positions (N, n_ee, 3) [m], rotations (N, n_ee, 3, 3) and Jacobians
        (N, n_ee, 6, D) of a population, in Pinocchio's ``LOCAL_WORLD_ALIGNED`` convention:
        rows 0-2 the frame origin's linear velocity, rows 3-5 its angular velocity, both in
        world axes, per unit change of each decision variable.
        """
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
                    how, _, _, _, _, i, m, o = self._layout[j - 1]
                    if how == "mimic":  # its stroke: m times its leader's range, plus o
                        ends = [o] if m == 0.0 else [m * self.lower[i] + o, m * self.upper[i] + o]
                        total += max(abs(e) for e in ends)
                    else:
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
