"""Collision bodies that are not links: world obstacles and the carried object's shape.

An :class:`Obstacle` is a box, sphere, cylinder, capsule or mesh with a placement: in the world
for an obstacle, in the held object's frame for the object's shape. Each becomes one more
object of the robot's collision GeometryModel (:class:`~coopik.model.collision.model.CollisionModel`
adds it on the universe joint, with a constant placement), so the compiled kernels, the fitted
primitives and coal's reference distances treat it as they treat a link's geometry.

Sizes follow URDF: a box's three full side lengths, a cylinder's and a capsule's radius and
length along their z axis (a capsule's length is that of its segment, the caps come on top).
A mesh (STL, OBJ, ... read by trimesh) is scaled, then kept as coal's mesh for the reference;
the kernels get the smaller of the capsule and the box that hold its vertices
(:func:`~coopik.model.collision.fitting.fit_points`), so their clearance is never larger than
the true one.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from coopik.exceptions import InputError, SettingsError

__all__ = ["SHAPES", "OBJECT_SHAPES", "Obstacle", "as_obstacles", "as_object_shape"]

SHAPES = ("box", "sphere", "cylinder", "capsule", "mesh")
OBJECT_SHAPES = ("box", "cylinder", "mesh")  # what task.object.shape takes
_POSE_KEYS = ("xyz", "rpy", "quaternion")


def _positive(value, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value) or value <= 0:
        raise SettingsError(f"'{name}' must be a finite number > 0 [m], got {value!r}", field=name)
    return float(value)


def _numbers(value, count: int, name: str) -> tuple[float, ...]:
    if (
        not isinstance(value, Sequence)
        or isinstance(value, str)
        or len(value) != count
        or not all(isinstance(v, numbers.Real) and not isinstance(v, bool) and math.isfinite(v) for v in value)
    ):
        raise SettingsError(f"'{name}' must be {count} finite numbers, got {value!r}", field=name)
    return tuple(float(v) for v in value)


def _rotation(rpy, quaternion) -> np.ndarray:
    if rpy is not None and quaternion is not None:
        raise SettingsError("a pose takes 'rpy' or 'quaternion', not both", field="pose.quaternion")
    if quaternion is not None:
        x, y, z, w = _numbers(quaternion, 4, "pose.quaternion")
        norm = math.sqrt(x * x + y * y + z * z + w * w)
        if norm < 1e-9:
            raise SettingsError(f"'pose.quaternion' must not be zero, got {quaternion!r}", field="pose.quaternion")
        return pin.Quaternion(w / norm, x / norm, y / norm, z / norm).matrix()
    roll, pitch, yaw = _numbers((0.0, 0.0, 0.0) if rpy is None else rpy, 3, "pose.rpy")
    return pin.rpy.rpyToMatrix(roll, pitch, yaw)


@dataclass(frozen=True)
class Obstacle:
    """A box, sphere, cylinder, capsule or mesh, placed in its parent frame (the world, or the held object's).

    Example:
        >>> Obstacle.box((0.2, 0.2, 0.3), xyz=(-0.25, 0.15, 0.15))
        >>> Obstacle.cylinder(0.05, 0.8, xyz=(0.0, 1.0, 0.4), quaternion=(0, 0, 0, 1))
        >>> Obstacle.mesh("table.stl", scale=1.0, xyz=(2.0, 0.0, 0.0))
    """

    kind: str  # one of SHAPES
    size: tuple[
        float, ...
    ]  # box: 3 side lengths [m]; sphere: (radius,) [m]; cylinder, capsule: (radius, length) [m]; mesh: 3 scale factors
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)  # [m] the shape's origin in its parent frame
    rotation: tuple = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))  # (3, 3) its axes in the parent frame
    path: str | None = None  # the mesh file (absolute, or relative to the working folder); meshes only
    name: str = ""  # its name in the collision model (default: obstacle_<k>, object)
    _mesh: tuple = field(default=(), repr=False, compare=False)  # cache: (vertices, faces) once read

    def __post_init__(self):
        if self.kind not in SHAPES:
            raise SettingsError(
                f"an obstacle is one of {', '.join(SHAPES)}, got {self.kind!r}", field="kind", choices=list(SHAPES)
            )
        counts = {"box": 3, "sphere": 1, "cylinder": 2, "capsule": 2, "mesh": 3}
        size = _numbers(self.size, counts[self.kind], self.kind)
        if self.kind == "mesh":
            if self.path is None or not Path(self.path).is_file():
                raise SettingsError(f"'mesh': no such file {str(self.path)!r}", field="mesh")
        for v in size:
            _positive(v, self.kind if self.kind != "mesh" else "scale")
        R = np.asarray(self.rotation, dtype=float)
        if R.shape != (3, 3) or np.abs(R.T @ R - np.eye(3)).max() > 1e-6 or np.linalg.det(R) < 0:
            raise SettingsError(f"'rotation' must be a 3x3 rotation matrix, got {self.rotation!r}", field="pose")
        object.__setattr__(self, "size", size)
        object.__setattr__(self, "xyz", _numbers(self.xyz, 3, "pose.xyz"))
        object.__setattr__(self, "rotation", tuple(map(tuple, R.tolist())))

    @classmethod
    def _placed(cls, kind, size, xyz, rpy, quaternion, **more) -> Obstacle:
        return cls(kind, size, tuple(xyz), tuple(map(tuple, _rotation(rpy, quaternion).tolist())), **more)

    @classmethod
    def box(
        cls,
        sides: Sequence[float],
        xyz: Sequence[float] = (0.0, 0.0, 0.0),
        rpy: Sequence[float] | None = None,
        quaternion: Sequence[float] | None = None,
        name: str = "",
    ) -> Obstacle:
        """A box of full side lengths ``sides`` (3) [m], centred at ``xyz`` [m], turned by ``rpy`` [rad] or ``quaternion`` (x, y, z, w)."""
        return cls._placed("box", tuple(sides), xyz, rpy, quaternion, name=name)

    @classmethod
    def sphere(cls, radius: float, xyz: Sequence[float] = (0.0, 0.0, 0.0), name: str = "") -> Obstacle:
        """A sphere of ``radius`` [m] about ``xyz`` [m]."""
        return cls._placed("sphere", (radius,), xyz, None, None, name=name)

    @classmethod
    def cylinder(
        cls,
        radius: float,
        length: float,
        xyz: Sequence[float] = (0.0, 0.0, 0.0),
        rpy: Sequence[float] | None = None,
        quaternion: Sequence[float] | None = None,
        name: str = "",
    ) -> Obstacle:
        """A cylinder of ``radius`` and ``length`` [m] along its z axis, centred at ``xyz`` [m]."""
        return cls._placed("cylinder", (radius, length), xyz, rpy, quaternion, name=name)

    @classmethod
    def capsule(
        cls,
        radius: float,
        length: float,
        xyz: Sequence[float] = (0.0, 0.0, 0.0),
        rpy: Sequence[float] | None = None,
        quaternion: Sequence[float] | None = None,
        name: str = "",
    ) -> Obstacle:
        """A capsule: a segment of ``length`` [m] along z, centred at ``xyz``, swept by a ball of ``radius`` [m]."""
        return cls._placed("capsule", (radius, length), xyz, rpy, quaternion, name=name)

    @classmethod
    def mesh(
        cls,
        path: str | Path,
        scale: float | Sequence[float] = 1.0,
        xyz: Sequence[float] = (0.0, 0.0, 0.0),
        rpy: Sequence[float] | None = None,
        quaternion: Sequence[float] | None = None,
        name: str = "",
    ) -> Obstacle:
        """The mesh file ``path`` (STL, OBJ, ...), scaled by ``scale`` (one factor or 3), placed at ``xyz`` [m]."""
        factors = (  # mypy does not narrow by numbers.Real: past the check, scale is a sequence
            (scale,) * 3 if isinstance(scale, numbers.Real) and not isinstance(scale, bool) else tuple(scale)  # type: ignore[arg-type]
        )
        return cls._placed("mesh", factors, xyz, rpy, quaternion, path=str(path), name=name)

    @classmethod
    def from_dict(cls, entry: Mapping, folder: str | Path = ".", kinds: Sequence[str] = SHAPES) -> Obstacle:
        """An obstacle from a task file's entry, e.g. ``{box: [0.2, 0.2, 0.3], pose: {xyz: [...], rpy: [...]}}``.

        Args:
            entry: one shape key (``box``, ``sphere``, ``cylinder``, ``capsule``, ``mesh``), with
                ``scale`` for a mesh, and an optional ``pose`` (``xyz``, and ``rpy`` or ``quaternion``).
            folder: the folder a mesh path is relative to (the task file's).
            kinds: the shape keys allowed.

        Raises:
            SettingsError: a missing or unknown key, or a wrong value; ``field`` names it
                (``"box"``, ``"pose.xyz"``, ...).
        """
        if not isinstance(entry, Mapping):
            raise SettingsError(f"expected a mapping with one of {', '.join(kinds)} and a pose, got {entry!r}")
        shapes = [k for k in entry if k in kinds]
        known = (*kinds, "pose", "scale", "name")
        unknown = [k for k in entry if k not in known]
        if unknown:
            raise SettingsError(
                f"unknown key {unknown[0]!r}; valid: {', '.join(known)}", field=str(unknown[0]), choices=list(known)
            )
        if len(shapes) != 1:
            raise SettingsError(f"give exactly one of {', '.join(kinds)}, got {shapes or 'none'}", choices=list(kinds))
        kind = shapes[0]
        pose = entry.get("pose", {})
        if not isinstance(pose, Mapping):
            raise SettingsError(f"'pose' must be a mapping of {', '.join(_POSE_KEYS)}, got {pose!r}", field="pose")
        bad = [k for k in pose if k not in _POSE_KEYS]
        if bad:
            raise SettingsError(f"unknown pose key {bad[0]!r}; valid: {', '.join(_POSE_KEYS)}", field=f"pose.{bad[0]}")
        place = {"xyz": pose.get("xyz", (0.0, 0.0, 0.0)), "rpy": pose.get("rpy"), "quaternion": pose.get("quaternion")}
        if "scale" in entry and kind != "mesh":
            raise SettingsError("'scale' is for a mesh only", field="scale")
        name = str(entry.get("name", ""))
        value = entry[kind]
        if kind == "mesh":
            if not isinstance(value, str):
                raise SettingsError(f"'mesh' must be a file path, got {value!r}", field="mesh")
            return cls.mesh(Path(folder) / Path(value).expanduser(), entry.get("scale", 1.0), name=name, **place)
        if kind == "sphere":
            return cls._placed("sphere", (value,), place["xyz"], place["rpy"], place["quaternion"], name=name)
        if kind in ("cylinder", "capsule"):
            if not isinstance(value, Mapping) or set(value) != {"radius", "length"}:
                raise SettingsError(f"'{kind}' must be {{radius: r, length: l}} [m], got {value!r}", field=kind)
            value = (value["radius"], value["length"])
        if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
            raise SettingsError(f"'{kind}' must be 3 side lengths [m], got {value!r}", field=kind)
        return cls._placed(kind, tuple(value), place["xyz"], place["rpy"], place["quaternion"], name=name)

    @property
    def placement(self) -> pin.SE3:
        """The shape's placement in its parent frame."""
        return pin.SE3(np.array(self.rotation, dtype=float), np.array(self.xyz, dtype=float))

    def mesh_data(self) -> tuple[np.ndarray, np.ndarray]:
        """A mesh's scaled vertices (V, 3) [m] in its own frame and triangles (T, 3), read once.

        Raises:
            InputError: a file trimesh cannot read as a triangle mesh.
        """
        if not self._mesh:
            import trimesh

            try:
                mesh = trimesh.load(self.path, force="mesh")
            except Exception as err:  # trimesh raises many kinds for a bad file
                raise InputError(f"{self.path}: cannot read the mesh: {err}", name=str(self.path)) from None
            vertices = np.asarray(mesh.vertices, dtype=np.float64) * np.asarray(self.size)  # type: ignore[attr-defined]  # force="mesh" gives a Trimesh
            faces = np.asarray(mesh.faces, dtype=np.int64)  # type: ignore[attr-defined]  # as vertices
            if not len(vertices) or not len(faces):
                raise InputError(f"{self.path}: the mesh has no triangles", name=str(self.path))
            object.__setattr__(self, "_mesh", (vertices, faces))
        return self._mesh

    def geometry(self) -> coal.CollisionGeometry:
        """The coal shape (a mesh as coal's triangle mesh), in the shape's own frame."""
        if self.kind == "box":
            return coal.Box(*self.size)
        if self.kind == "sphere":
            return coal.Sphere(self.size[0])
        if self.kind == "cylinder":
            return coal.Cylinder(*self.size)
        if self.kind == "capsule":
            return coal.Capsule(*self.size)
        vertices, faces = self.mesh_data()
        mesh = coal.BVHModelOBBRSS()
        mesh.beginModel(len(faces), len(vertices))
        mesh.addVertices(vertices)
        mesh.addTriangles(faces)
        mesh.endModel()
        return mesh

    def geometry_object(self, name: str) -> pin.GeometryObject:
        """The shape as a GeometryObject on the universe joint (joint 0, frame 0) at its placement."""
        geom = pin.GeometryObject(self.name or name, 0, 0, self.placement, self.geometry())
        if self.kind == "mesh":
            geom.meshPath = str(self.path)
            geom.meshScale = np.asarray(self.size, dtype=float)
        return geom

    def to_dict(self) -> dict:
        """The shape as a task file's entry (the rotation as a quaternion x, y, z, w)."""
        q = pin.Quaternion(np.array(self.rotation, dtype=float)).coeffs()
        size: float | dict[str, float] | str | list[float]
        if self.kind == "sphere":
            size = self.size[0]
        elif self.kind in ("cylinder", "capsule"):
            size = {"radius": self.size[0], "length": self.size[1]}
        elif self.kind == "mesh":
            size = str(self.path)
        else:
            size = list(self.size)
        out = {self.kind: size, "pose": {"xyz": list(self.xyz), "quaternion": [float(v) for v in q]}}
        if self.kind == "mesh":
            out["scale"] = list(self.size)
        if self.name:
            out["name"] = self.name
        return out


def as_obstacles(obstacles: Sequence[Obstacle | Mapping] | None, folder: str | Path = ".") -> tuple[Obstacle, ...]:
    """``obstacles`` (None, or a list of :class:`Obstacle` or task-file mappings) as a tuple of obstacles.

    Raises:
        SettingsError: not a list, or a wrong entry (``field`` is ``"obstacles[i]..."``).
    """
    if obstacles is None:
        return ()
    if isinstance(obstacles, (Obstacle, Mapping, str)) or not isinstance(obstacles, Sequence):
        raise SettingsError(
            f"obstacles must be a list of coopik.Obstacle (or mappings), got {obstacles!r}", field="obstacles"
        )
    out = []
    for i, entry in enumerate(obstacles):
        if isinstance(entry, Obstacle):
            out.append(entry)
            continue
        try:
            out.append(Obstacle.from_dict(entry, folder))
        except SettingsError as err:
            where = f"obstacles[{i}]" + (f".{err.field}" if err.field else "")
            raise SettingsError(f"{where}: {err}", field=where, choices=err.choices) from None
    return tuple(out)


def as_object_shape(shape: Obstacle | Mapping | None, folder: str | Path = ".") -> Obstacle | None:
    """The held object's shape (None, an :class:`Obstacle` or a mapping), placed in the object's frame.

    Raises:
        SettingsError: a shape other than a box, cylinder or mesh, or a wrong value.
    """
    if shape is None or isinstance(shape, Obstacle):
        if shape is not None and shape.kind not in OBJECT_SHAPES:
            raise SettingsError(
                f"the object's shape is one of {', '.join(OBJECT_SHAPES)}, got {shape.kind!r}",
                field="shape",
                choices=list(OBJECT_SHAPES),
            )
        return shape
    return Obstacle.from_dict(shape, folder, OBJECT_SHAPES)
