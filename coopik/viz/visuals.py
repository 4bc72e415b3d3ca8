"""The robots' visual geometry as drawn: URDF colours flat-shaded, display meshes, grey boxes.

A mesh file that cannot be found or read is drawn as a small grey box, with a warning naming
it, and the rest of the robot as usual.
"""

from __future__ import annotations

import os
import re
import warnings
from collections.abc import Callable, Sequence
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from coopik.exceptions import ModelError
from coopik.viz.codec import import_meshcat
from coopik.viz.meshes import DisplayMesh, display_mesh, display_meshes, mesh_geometry_class

if TYPE_CHECKING:
    from coopik.model.robot import CooperativeRobot

__all__ = [
    "PLACEHOLDER_RGBA",
    "PLACEHOLDER_SIZE",
    "display_model",
    "mesh_files",
    "visual_model",
    "visualizer_class",
]

PLACEHOLDER_SIZE = 0.05  # [m] edge of the grey box drawn for a mesh file that cannot be read
PLACEHOLDER_RGBA = (0.55, 0.55, 0.55, 1.0)
# [m] edge of the box Pinocchio builds in place of a mesh drawn from its display copy (never drawn)
_STAND_IN_SIZE = 0.001


def _material(geometry_object: Any, color: Sequence[float] | None = None, vertex_colors: bool = False) -> Any:
    """The Phong material Pinocchio's visualizer gives a geometry (URDF colour), flat-shaded.

    With ``vertex_colors`` the mesh's own colours (a COLLADA file's) stand instead of the
    URDF's, as when three.js loads the file itself; its transparency still applies.
    """
    import pinocchio as pin

    mg = import_meshcat().geometry

    def hex_color(rgba: Sequence[float]) -> int:
        return int(rgba[0] * 255) * 256**2 + int(rgba[1] * 255) * 256 + int(rgba[2] * 255)

    rgba = geometry_object.meshColor if color is None else color
    material = mg.MeshPhongMaterial(flatShading=True, vertexColors=vertex_colors)
    material.color = 0xFFFFFF if vertex_colors else hex_color(rgba)
    if float(rgba[3]) != 1.0:
        material.transparent = True
        material.opacity = float(rgba[3])
    phong = geometry_object.meshMaterial
    if geometry_object.overrideMaterial and isinstance(phong, pin.GeometryPhongMaterial):
        material.properties.update(
            emissive=hex_color(phong.meshEmissionColor),
            specular=hex_color(phong.meshSpecularColor),
            shininess=phong.meshShininess * 100.0,
        )
    return material


def _meshcat_visualizer() -> type:
    """Pinocchio's MeshcatVisualizer, imported without trimesh when viser is not installed.

    ``pinocchio.visualize`` imports its viser viewer, which imports trimesh (about a second)
    and then viser; without viser that viewer is unavailable either way, so trimesh is kept out
    of the import (coopik needs it only for mesh files; :mod:`coopik.viz.meshes` imports it then).
    """
    import sys
    from importlib.util import find_spec

    blocked = "trimesh" not in sys.modules and find_spec("viser") is None
    if blocked:
        sys.modules["trimesh"] = None  # `import trimesh` raises ImportError, which viser's import expects
    try:
        from pinocchio.visualize import MeshcatVisualizer
    finally:
        if blocked and sys.modules.get("trimesh", 0) is None:
            del sys.modules["trimesh"]
    return MeshcatVisualizer


@lru_cache(maxsize=1)
def visualizer_class() -> type:
    """Pinocchio's MeshcatVisualizer, drawing mesh files from their display copy.

    Its ``display_meshes`` attribute, ``{(path, scale): DisplayMesh}``
    (:func:`~coopik.viz.meshes.display_meshes`), holds the copies made for the whole scene at
    once, within its triangle budget; a mesh not in it is simplified on its own.
    """
    import pinocchio as pin

    MeshcatVisualizer = _meshcat_visualizer()  # noqa: N806 (a class)

    class DisplayMeshVisualizer(MeshcatVisualizer):
        display_meshes: dict[tuple[str, tuple[float, ...]], DisplayMesh | None] = {}

        def loadViewerGeometryObject(self, geometry_object, geometry_type, color=None):  # noqa: N802
            mesh = None
            path = getattr(geometry_object, "meshPath", "")
            if geometry_type == pin.GeometryType.VISUAL and path:
                key = (path, tuple(float(s) for s in geometry_object.meshScale))
                mesh = self.display_meshes[key] if key in self.display_meshes else display_mesh(*key)
            if mesh is None:
                return super().loadViewerGeometryObject(geometry_object, geometry_type, color)
            mg = import_meshcat().geometry
            node = self.viewer[self.getViewerNodeName(geometry_object, geometry_type)]
            material = _material(geometry_object, color, vertex_colors=mesh.colors is not None)
            node.set_object(mg.Mesh(mesh_geometry_class()(mesh), material))

    return DisplayMeshVisualizer


def mesh_files(geom: Any) -> list[tuple[str, tuple[float, ...]]]:
    """``(path, URDF scale)`` of every visual of a Pinocchio geometry model drawn from a mesh file."""
    return [
        (g.meshPath, tuple(float(s) for s in g.meshScale))
        for g in geom.geometryObjects
        if g.meshPath and Path(g.meshPath).is_file()
    ]


def _ros_dirs() -> list[str]:
    """The folders Pinocchio also looks for ``package://`` roots in (ROS 1 and ROS 2)."""
    dirs = [d for d in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if d]
    dirs += [str(Path(d) / "share") for d in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if d]
    return dirs


def _mesh_file(filename: str, package_dirs: Sequence[str]) -> str | None:
    """The file a URDF mesh ``filename`` names, as Pinocchio resolves it, if it exists."""
    scheme, sep, rest = filename.partition("://")
    if sep and scheme in ("package", "model"):
        candidates = [Path(d) / rest for d in package_dirs]
    elif sep and scheme == "file":
        candidates = [Path(rest)]
    elif sep:
        return None
    elif Path(filename).is_absolute():
        candidates = [Path(filename)]
    else:
        candidates = [Path(d) / filename for d in package_dirs]
    return next((str(c) for c in candidates if c.is_file()), None)


def visual_model(robot: CooperativeRobot) -> tuple[Any, Any]:
    """The robot's model and visual geometry; a mesh file that cannot be read becomes a grey box.

    The robot's own :meth:`~coopik.model.robot.CooperativeRobot.visual_model` fails on the first
    mesh file it cannot find or load. Here each such ``<mesh>`` gives way to a
    :data:`PLACEHOLDER_SIZE` box at the visual's origin, with one warning naming the file, and
    the rest of the robot is drawn as usual.
    """
    try:
        return robot.visual_model()
    except ModelError as err:
        source = getattr(robot, "source", None)
        if source is None:
            raise
        first_error = err
    import xml.etree.ElementTree as ET

    try:
        root = ET.fromstring(source.xml)
    except ET.ParseError:
        raise first_error from None
    return robot.full_model, _tolerant_geometry(robot, root, first_error)


def _build_geometry(robot: CooperativeRobot, root: Any) -> Any:
    """Pinocchio's visual geometry of the URDF ``root`` (an ElementTree element), its warnings silenced."""
    import xml.etree.ElementTree as ET

    import pinocchio as pin

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return pin.buildGeomFromUrdfString(
            robot.full_model,
            ET.tostring(root, encoding="unicode"),
            pin.GeometryType.VISUAL,
            package_dirs=robot.source.package_dirs,
        )


def _tolerant_geometry(robot: CooperativeRobot, root: Any, first_error: Exception, stacklevel: int = 5) -> Any:
    """The visual geometry of the URDF ``root``, each mesh file Pinocchio cannot find or load a grey box.

    ``root`` is changed in place (the boxes replace the failing ``<mesh>`` elements); one
    warning per such file. Raises ``first_error`` when the failure is not a mesh file's.
    """
    import xml.etree.ElementTree as ET

    source = robot.source
    dirs = list(source.package_dirs) + _ros_dirs()
    meshes: dict[str, list[tuple[str, ET.Element, ET.Element]]] = {}
    for link in root.iter("link"):
        for visual in link.findall("visual"):
            geometry = visual.find("geometry")
            mesh = None if geometry is None else geometry.find("mesh")
            if mesh is not None:
                meshes.setdefault(mesh.get("filename", ""), []).append((link.get("name", "?"), visual, geometry))
    replaced: dict[str, str] = {}  # filename -> why

    def replace(filename: str, why: str) -> None:
        replaced[filename] = why
        for _, visual, geometry in meshes[filename]:
            for child in list(geometry):
                geometry.remove(child)
            ET.SubElement(geometry, "box", size=" ".join([repr(PLACEHOLDER_SIZE)] * 3))
            for material in visual.findall("material"):
                visual.remove(material)
            material = ET.SubElement(visual, "material", name="coopik_missing_mesh")
            ET.SubElement(material, "color", rgba=" ".join(map(repr, PLACEHOLDER_RGBA)))

    for filename in meshes:
        if _mesh_file(filename, dirs) is None:
            replace(filename, "not found")
    geom = None
    for _ in range(len(meshes) + 1):
        try:
            geom = _build_geometry(robot, root)
            break
        except Exception as err:  # noqa: BLE001 - Pinocchio raises ValueError or RuntimeError
            culprit = _failing_mesh(str(err), meshes, replaced, dirs)
            if culprit is None:
                raise first_error from None
            replace(*culprit)
    if geom is None:
        raise first_error
    for filename, why in replaced.items():
        links = sorted({link for link, _, _ in meshes[filename]})
        warnings.warn(
            f"{source.origin}: mesh file {filename} {why} (link {', '.join(links)}): drawn as a grey box",
            UserWarning,
            stacklevel=stacklevel,
        )
    return geom


def _mesh_scale(mesh: Any) -> tuple[float, float, float] | None:
    """A URDF ``<mesh>``'s ``scale`` (1 1 1 if it has none), or None if it is not three numbers."""
    try:
        scale = tuple(float(s) for s in (mesh.get("scale") or "1 1 1").split())
    except ValueError:
        return None
    return (scale[0], scale[1], scale[2]) if len(scale) == 3 else None


def display_model(
    robot: CooperativeRobot, progress: Callable[[str], None] | None = None
) -> tuple[Any, Any, dict[tuple[str, tuple[float, ...]], DisplayMesh | None]]:
    """The robot's model, its visual geometry as :func:`visual_model` gives it, and its display meshes.

    Each mesh file is read once, for its display copy (:func:`~coopik.viz.meshes.display_meshes`,
    ``progress`` called with each file's name). Pinocchio places every visual as usual (parent
    joint and frame, placement, colour and material, from the URDF), but builds a visual drawn
    from a display copy from a small box in its ``<mesh>``'s place, whose geometry object then
    gets the file's ``meshPath`` and ``meshScale``: loading the file into coal as well (assimp
    and a bounding volume tree, the viewer's slowest step for baxter's COLLADA files) drew
    nothing. A file with no display copy (trimesh cannot read it) is left to Pinocchio: drawn
    from what coal loads, or as a grey box if that fails too.

    Returns:
        ``(model, geometry, {(path, scale): DisplayMesh or None})``.
    """
    import xml.etree.ElementTree as ET

    source = getattr(robot, "source", None)
    try:
        root = None if source is None else ET.fromstring(source.xml)
    except ET.ParseError:
        root = None
    if root is None:
        return _pinocchio_display(robot, progress)
    dirs = list(source.package_dirs) + _ros_dirs()
    files: dict[tuple[str, int], tuple[Any, Any, tuple[str, tuple[float, ...]]]] = {}  # (link, k) ->
    for link in root.findall("link"):  # the robot's own links (urdfdom reads no nested <link>)
        for k, visual in enumerate(link.findall("visual")):
            geometry = visual.find("geometry")
            # urdfdom draws the first element of <geometry>: a mesh anywhere else is not drawn
            mesh = None if geometry is None else next(iter(geometry), None)
            if mesh is None or mesh.tag != "mesh":
                continue
            path, scale = _mesh_file(mesh.get("filename", ""), dirs), _mesh_scale(mesh)
            if path is not None and scale is not None:
                files[link.get("name", ""), k] = (geometry, mesh, (path, scale))
    meshes = display_meshes([key for _, _, key in files.values()], progress=progress)
    drawn = {slot: key for slot, (_, _, key) in files.items() if meshes[key] is not None}
    for slot in drawn:
        geometry, mesh, _ = files[slot]
        geometry.remove(mesh)
        geometry.insert(0, ET.Element("box", size=" ".join([repr(_STAND_IN_SIZE)] * 3)))  # first, as the mesh was
    try:
        geom = _build_geometry(robot, root)
    except Exception as err:  # noqa: BLE001 - Pinocchio raises ValueError or RuntimeError
        error = ModelError(f"{source.origin}: could not load the visual geometry: {err}")
        geom = _tolerant_geometry(robot, root, error)
    # Pinocchio's geometry objects: each link's visuals in the URDF's order (checked: one object
    # per <visual> of every link with a stand-in, each stand-in Pinocchio's box).
    visuals = {link.get("name", ""): len(link.findall("visual")) for link in root.findall("link")}
    links = [robot.full_model.frames[g.parentFrame].name for g in geom.geometryObjects]
    slots, seen = [], {}
    for link in links:
        seen[link] = seen.get(link, -1) + 1
        slots.append((link, seen[link]))
    stand_ins = [(g, drawn[slot]) for g, slot in zip(geom.geometryObjects, slots) if slot in drawn]
    matched = all(_is_stand_in(g.geometry) for g, _ in stand_ins)
    if not matched or len(stand_ins) != len(drawn) or any(seen.get(link) != visuals[link] - 1 for link, _ in drawn):
        return _pinocchio_display(robot, progress)  # not the URDF's visuals one for one: Pinocchio's own way
    for g, (path, scale) in stand_ins:
        g.meshPath = path
        g.meshScale = np.asarray(scale, dtype=float)
    return robot.full_model, geom, meshes


def _pinocchio_display(
    robot: CooperativeRobot, progress: Callable[[str], None] | None
) -> tuple[Any, Any, dict[tuple[str, tuple[float, ...]], DisplayMesh | None]]:
    """:func:`display_model`'s answer the plain way: Pinocchio loads every mesh, then the display copies are read."""
    model, geom = visual_model(robot)
    return model, geom, display_meshes(mesh_files(geom), progress=progress)


def _is_stand_in(shape: Any) -> bool:
    """Whether the coal ``shape`` is the box put in a drawn mesh's place (:data:`_STAND_IN_SIZE` a side)."""
    import coal

    return isinstance(shape, coal.Box) and np.allclose(2.0 * np.asarray(shape.halfSide), _STAND_IN_SIZE)


def _failing_mesh(
    message: str, meshes: dict[str, list], replaced: dict[str, str], dirs: Sequence[str]
) -> tuple[str, str] | None:
    """The URDF mesh filename a Pinocchio error is about, and why, if it is one not yet replaced."""
    match = re.search(r"Mesh (.+?) could not be found", message)
    if match and match.group(1) in meshes and match.group(1) not in replaced:
        return match.group(1), "not found"
    match = re.search(r"Could not load resource (.+)", message)
    if match:
        resource = match.group(1).strip()
        for filename in meshes:
            names = (filename, _mesh_file(filename, dirs), filename.split("://")[-1])
            if filename not in replaced and resource in names:
                return filename, "cannot be loaded"
    return None
