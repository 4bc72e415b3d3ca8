"""The robots and markers drawn into one meshcat visualizer, live or recording.

The scene holds the robots (their URDF visuals, placed by Pinocchio's
:class:`~pinocchio.visualize.MeshcatVisualizer`), the desired path of every end-effector
(green line), the path obtained by the solver (blue line), the current targets (green
spheres) and the held object, drawn as a bar from the master end-effector to each other one
(and as its collision shape where the run gave one), and the world obstacles of the run.
A motion becomes one meshcat animation: geometry is sent once, each frame only holds poses.
"""

from __future__ import annotations

import math
import tempfile
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from coopik.exceptions import InputError
from coopik.viz.codec import import_meshcat
from coopik.viz.goal_markers import GoalFrames, GoalMarkers, goal_frames, goal_legend, goal_notes
from coopik.viz.poses import bar_pose, pose_matrix
from coopik.viz.recording import SceneRecorder
from coopik.viz.visuals import display_model, visualizer_class

if TYPE_CHECKING:
    import meshcat

    from coopik.model.robot import CooperativeRobot

__all__ = ["COLORS", "LEGEND", "MAX_FRAMES", "Scene", "as_points", "motion_inputs", "sampled_frames"]

#: Colours of the scene's markers (hex RGB). The robots keep their URDF colours.
COLORS = {
    "desired": 0x1B9E3E,  # desired end-effector paths and the target spheres
    "obtained": 0x1F5FD1,  # paths the end-effectors actually followed
    "object": 0x8E44AD,  # the held object (bars between end-effectors)
    "floor": 0xB4B4B4,  # the floor grid
    "obstacle": 0xC0392B,  # world obstacles (task.obstacles)
}

ROOT = "coopik"
ROBOT_NODE = f"{ROOT}/robot"
PATHS_NODE = f"{ROOT}/paths"
TARGETS_NODE = f"{ROOT}/targets"
OBJECT_NODE = f"{ROOT}/object"
CAMERA_OBJECT_NODE = "/Cameras/default/rotated/<object>"
FLOOR_NODE = f"{ROOT}/floor"
OBSTACLES_NODE = f"{ROOT}/obstacles"
SHAPE_NODE = f"{ROOT}/object_shape"  # the held object's collision shape, placed at its pose per frame

FLOOR_SPACING = 0.25  # [m] between floor grid lines
TARGET_RADIUS = 0.025  # [m] big enough to see at room scale, small next to a gripper
BAR_RADIUS = 0.012  # [m]
CAMERA_FOV = 75.0  # [deg] vertical field of view of meshcat's default camera
CAMERA_ELEVATION = 32.0  # [deg] above the horizon: the floor shows without flattening the arms

MAX_FRAMES = 300  # animation frames at most: 15 s at 20 fps; a longer motion shows evenly spread points

# Per-frame tracks below this change are dropped: the static transform already holds them.
_STATIC_TOLERANCE = 1e-9

#: The page's legend of the markers, in their colours.
LEGEND = "\n".join(
    f'<span style="color:#{COLORS[kind]:06x}">{symbol}</span> {label}'
    for kind, symbol, label in (
        ("desired", "&#9644;", "desired path &nbsp;"),
        ("obtained", "&#9644;", "obtained path &nbsp;"),
        ("desired", "&#9679;", "targets &nbsp;"),
        ("object", "&#9644;", "held object"),
    )
)


def as_points(value: Any, n_ee: int, name: str, m: int | None = None) -> np.ndarray:
    """``value`` as an (M, n_ee, 3) float array, or an :class:`InputError`."""
    a = np.asarray(value, dtype=float)
    if a.ndim == 2 and n_ee == 1 and a.shape[1] == 3:
        a = a[:, None, :]
    if a.ndim != 3 or a.shape[1:] != (n_ee, 3):
        raise InputError(f"{name} must have shape (M, {n_ee}, 3) for {n_ee} end-effector(s), got {a.shape}", name=name)
    if m is not None and a.shape[0] != m:
        raise InputError(f"{name} has {a.shape[0]} points but the joint trajectory has {m}", name=name)
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} has NaN or infinite entries", name=name)
    return a


def _view_azimuth(centroids: np.ndarray, path: np.ndarray) -> float:
    """The camera's azimuth [rad] that spreads the robots and the paths across the picture.

    Scores every azimuth by how much of the robots' separations and of each end-effector's
    path extent (``path`` is (P, n_ee, 3)) lies along the picture's horizontal axis, takes the
    worse of the two (both should show). It prefers a camera in front of the robots (on the
    side their end-effectors reach out to), so that the arms do not hide the paths, and among
    equals one on the -y side (meshcat's usual front view).
    """
    azimuths = np.radians(np.arange(0.0, 360.0, 5.0))
    across = np.stack([-np.sin(azimuths), np.cos(azimuths)], axis=1)  # the picture's horizontal
    scores = []
    gaps = np.array([a[:2] - b[:2] for i, a in enumerate(centroids) for b in centroids[i + 1 :]]).reshape(-1, 2)
    gaps = gaps[np.linalg.norm(gaps, axis=1) > 1e-3]
    if len(gaps):
        scores.append(np.abs(gaps @ across.T).sum(axis=0) / np.linalg.norm(gaps, axis=1).sum())
    extent = np.ptp(path[..., :2] @ across.T, axis=0).mean(axis=0) if len(path) else np.zeros(len(azimuths))
    if extent.max() > 1e-6:
        scores.append(extent / extent.max())
    score = np.min(scores, axis=0) if scores else np.zeros(len(azimuths))
    score -= 0.05 * np.sin(azimuths)
    if len(path) and len(centroids):
        front = path[..., :2].reshape(-1, 2).mean(axis=0) - centroids[:, :2].mean(axis=0)
        if np.linalg.norm(front) > 0.1:  # [m] robots reaching out, not standing around the path
            score += 0.3 * np.cos(azimuths - math.atan2(front[1], front[0]))
    return float(azimuths[np.argmax(score)])


def _mirror_rotation(scale: Sequence[float]) -> np.ndarray:
    """The rotation three.js adds to a placement whose mesh scale mirrors it (a negative scale).

    meshcat splits a transform ``R diag(s)`` into rotation, scale as three.js does, which puts
    any reflection on x: scale ``(-|s0|, |s1|, |s2|)`` (or all positive), rotation ``R D``. An
    animation keyed on ``R`` alone would keep that scale and turn the mesh wrong (tiago's
    right arm, mirrored from the left, flew apart); keyed on ``R D`` it moves as placed.
    """
    d = np.where(np.asarray(scale, dtype=float).reshape(3) < 0, -1.0, 1.0)
    if np.prod(d) < 0:
        d[0] = -d[0]
    return np.diag(d)


class Scene:
    """The robots and markers drawn into one meshcat visualizer (live or recording)."""

    def __init__(self, robot: CooperativeRobot, vis: meshcat.Visualizer, progress: Callable[[str], None] | None = None):
        """Draw ``robot`` into ``vis``; ``progress`` is called with each mesh file's name once read."""
        import pinocchio as pin

        import_meshcat()
        self.robot = robot
        self.vis = vis
        # each mesh file read once, for its display copy (Pinocchio does not load it into coal too)
        self.model, self.geom, meshes = display_model(robot, progress=progress)
        self.data = self.model.createData()
        self.gdata = self.geom.createData()
        self.pin_viz = visualizer_class()(self.model, None, self.geom)
        self.pin_viz.display_meshes = meshes
        self.pin_viz.initViewer(viewer=vis)
        with warnings.catch_warnings():
            # Pinocchio warns per geometry it cannot draw; the rest of the robot still shows.
            warnings.simplefilter("ignore")
            self.pin_viz.loadViewerModel(rootNodeName=ROBOT_NODE)
        self.node_names = [
            self.pin_viz.getViewerNodeName(g, pin.GeometryType.VISUAL) for g in self.geom.geometryObjects
        ]
        self._mirrors = np.array([_mirror_rotation(g.meshScale) for g in self.geom.geometryObjects]).reshape(-1, 3, 3)
        # The visuals of each end-effector's chain, to tell where each robot stands.
        self._chain_geoms = []
        for name in robot.end_effectors:
            j = self.model.frames[self.model.getFrameId(name)].parentJoint
            chain = set()
            while j > 0:
                chain.add(j)
                j = self.model.parents[j]
            idx = [i for i, g in enumerate(self.geom.geometryObjects) if g.parentJoint in chain]
            self._chain_geoms.append(np.array(idx, dtype=int))
        self._markers: set[str] = set()
        self.camera_framed = False
        recorder = getattr(vis.window, "recorder", vis.window)
        self._recorder = recorder if isinstance(recorder, SceneRecorder) else None
        self._set_legend(None, [])
        self.goal_markers = GoalMarkers(vis, ROOT)
        # A light background keeps the robots' dark parts apart from it. meshcat's own 20 m
        # grid and origin axes give way to a floor grid sized to the motion (draw_floor).
        self.pin_viz.setBackgroundColor("gray")
        vis["/Grid"].set_property("visible", False)
        vis["/Axes"].set_property("visible", False)

    def _set_legend(self, goal: GoalFrames | None, notes: list[str]) -> None:
        """The page's legend and per-frame notes (a recording only: a server's page has none)."""
        if self._recorder is not None:
            self._recorder.legend = LEGEND if goal is None else f"{LEGEND}\n<br>{goal_legend(goal)}"
            self._recorder.notes = notes

    # -- robot placements

    def placements(self, X: np.ndarray) -> np.ndarray:
        """World placements (M, n_geom, 4, 4) of every visual, without the mesh scale."""
        import pinocchio as pin

        out = np.empty((len(X), len(self.node_names), 4, 4))
        for i, x in enumerate(X):
            pin.forwardKinematics(self.model, self.data, self.robot.full_q(x))
            pin.updateGeometryPlacements(self.model, self.data, self.geom, self.gdata)
            for k, M in enumerate(self.gdata.oMg):
                out[i, k] = M.homogeneous
        return out

    def show(self, x: np.ndarray) -> None:
        """Put the robots at configuration ``x`` (D,)."""
        self.pin_viz.display(self.robot.full_q(x))

    # -- markers

    def _marker(self, kind: str, name: str) -> Any:
        """The node of a target sphere or object bar, its geometry sent on first use only."""
        g = import_meshcat().geometry

        path = f"{TARGETS_NODE if kind == 'target' else OBJECT_NODE}/{name}"
        if path not in self._markers:
            if kind == "target":
                self.vis[path].set_object(g.Sphere(TARGET_RADIUS), g.MeshLambertMaterial(color=COLORS["desired"]))
            else:
                self.vis[path].set_object(g.Cylinder(1.0, BAR_RADIUS), g.MeshLambertMaterial(color=COLORS["object"]))
            self._markers.add(path)
        return self.vis[path]

    def place_markers(self, target: np.ndarray | None, ee: np.ndarray | None) -> None:
        """Static placement of the target spheres and the object bars (ee: obtained positions)."""
        names = self.robot.end_effectors
        if target is not None:
            for name, p in zip(names, target):
                self._marker("target", name).set_transform(pose_matrix(p, [0, 0, 0, 1], [1, 1, 1]))
        if ee is not None:
            for name, p in zip(names[1:], ee[1:]):
                self._marker("bar", name).set_transform(pose_matrix(*bar_pose(ee[0], p)))

    def remove_targets(self) -> None:
        """Remove the target spheres (a motion without targets)."""
        self.vis[TARGETS_NODE].delete()
        self._markers = {m for m in self._markers if not m.startswith(TARGETS_NODE)}

    def draw_paths(self, kind: str, points: np.ndarray | None) -> None:
        """One line per end-effector through ``points`` (M, n_ee, 3); ``kind`` names the colour."""
        g = import_meshcat().geometry

        if points is None:
            return
        for k, name in enumerate(self.robot.end_effectors):
            node = self.vis[f"{PATHS_NODE}/{kind}/{name}"]
            if len(points) < 2:
                node.delete()
                continue
            pos = np.ascontiguousarray(points[:, k, :].T, dtype=np.float32)
            node.set_object(g.Line(g.PointsGeometry(pos), g.LineBasicMaterial(color=COLORS[kind], linewidth=2)))

    def clear_paths(self) -> None:
        """Remove every drawn path."""
        self.vis[PATHS_NODE].delete()

    # -- floor and camera

    def draw_floor(self, points: np.ndarray) -> None:
        """A floor grid (z = 0) covering the ``points`` (K, 3) seen from above, plus a margin."""
        g = import_meshcat().geometry

        points = np.asarray(points, dtype=float).reshape(-1, 3)
        lo = np.floor((points[:, :2].min(axis=0) - 0.5) / 0.5) * 0.5
        hi = np.ceil((points[:, :2].max(axis=0) + 0.5) / 0.5) * 0.5
        xs = np.arange(lo[0], hi[0] + 1e-9, FLOOR_SPACING)
        ys = np.arange(lo[1], hi[1] + 1e-9, FLOOR_SPACING)
        segments = [[(x, lo[1], 0.0), (x, hi[1], 0.0)] for x in xs] + [[(lo[0], y, 0.0), (hi[0], y, 0.0)] for y in ys]
        pos = np.ascontiguousarray(np.asarray(segments, dtype=np.float32).reshape(-1, 3).T)
        floor = g.LineSegments(g.PointsGeometry(pos), g.LineBasicMaterial(color=COLORS["floor"]))
        self.vis[FLOOR_NODE].set_object(floor)

    def _centroids(self, placements: np.ndarray) -> np.ndarray:
        """Mean position (n_ee, 3) of each end-effector chain's visuals over the frames given."""
        centers = placements[:, :, :3, 3]
        return np.array(
            [centers[:, idx if idx.size else slice(None)].reshape(-1, 3).mean(axis=0) for idx in self._chain_geoms]
        )

    def frame_camera(self, placements: np.ndarray, path: np.ndarray, force: bool = False) -> None:
        """Point the default camera at the robots and the paths, and lay the floor under them.

        Args:
            placements: placements (M, n_geom, 4, 4) of the visuals over the frames shown
                (:meth:`placements`).
            path: the end-effector paths (P, n_ee, 3) [m].
            force: frame again even if the camera was framed before.
        """
        if self.camera_framed and not force:
            return
        path = np.asarray(path, dtype=float)
        points = np.concatenate([placements[:, :, :3, 3].reshape(-1, 3), path.reshape(-1, 3)])
        lo, hi = points.min(axis=0), points.max(axis=0)
        center = 0.5 * (lo + hi)
        radius = max(0.5 * float(np.linalg.norm(hi - lo)), 0.3)
        # The sphere is a loose bound of a scene that is flat and wide: come closer than it asks.
        distance = 0.85 * radius / math.sin(math.radians(CAMERA_FOV) / 2)
        azimuth = _view_azimuth(self._centroids(placements), path)
        elevation = math.radians(CAMERA_ELEVATION)
        offset = distance * np.array(
            [math.cos(azimuth) * math.cos(elevation), math.sin(azimuth) * math.cos(elevation), math.sin(elevation)]
        )
        # meshcat's orbit controls turn around the world origin whatever the camera's parent
        # transform, so the scene moves instead: its centre goes to the origin.
        T = np.eye(4)
        T[:3, 3] = -center
        self.vis[ROOT].set_transform(T)
        # The camera lives in meshcat's y-up frame under "rotated": world (x, y, z) -> (x, z, -y).
        self.vis[CAMERA_OBJECT_NODE].set_property("position", [float(offset[0]), float(offset[2]), float(-offset[1])])
        self.draw_floor(points)
        self.camera_framed = True

    # -- animation

    def animation(
        self,
        X: np.ndarray,
        targets: np.ndarray | None,
        ee: np.ndarray,
        fps: float,
        placements: np.ndarray,
        goal: GoalFrames | None = None,
        shape_poses: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> meshcat.animation.Animation:
        """Per-frame transforms of the robot visuals, target spheres, object bars, goal markers and object shape."""
        import pinocchio as pin

        anim = import_meshcat().animation.Animation(default_framerate=fps)
        moving = np.abs(placements - placements[:1]).max(axis=(0, 2, 3)) > _STATIC_TOLERANCE
        quats = np.empty(placements.shape[:2] + (4,))
        for i in range(placements.shape[0]):
            for k in np.flatnonzero(moving):
                quats[i, k] = pin.Quaternion(placements[i, k, :3, :3] @ self._mirrors[k]).coeffs()
        names = self.robot.end_effectors
        for i in range(len(X)):
            frame = anim.at_frame(self.vis, i)
            for k in np.flatnonzero(moving):
                node = frame[self.node_names[k]]
                node.set_property("position", "vector3", placements[i, k, :3, 3].tolist())
                node.set_property("quaternion", "quaternion", quats[i, k].tolist())
            if targets is not None:
                for name, p in zip(names, targets[i]):
                    frame[f"{TARGETS_NODE}/{name}"].set_property("position", "vector3", p.tolist())
            for name, p in zip(names[1:], ee[i, 1:]):
                pos, quat, scale = bar_pose(ee[i, 0], p)
                bar = frame[f"{OBJECT_NODE}/{name}"]
                bar.set_property("position", "vector3", pos)
                bar.set_property("quaternion", "quaternion", quat)
                bar.set_property("scale", "vector3", scale)
            if goal is not None:
                self.goal_markers.animate(frame, goal, i)
            if shape_poses is not None:
                frame[SHAPE_NODE].set_property("position", "vector3", shape_poses[0][i].tolist())
                frame[SHAPE_NODE].set_property("quaternion", "quaternion", shape_poses[1][i].tolist())
        return anim

    def draw_bodies(self, goals: dict | None, frames: np.ndarray, start_frame: int):
        """Draw the run's obstacles and the held object's shape (a run's goals summary); the shape's poses per frame.

        Returns:
            ``(positions (F, 3), quaternions (F, 4))`` of the object at ``frames``, or None without a shape.
        """
        self.vis[OBSTACLES_NODE].delete()
        self.vis[SHAPE_NODE].delete()
        if not goals:
            return None
        for k, entry in enumerate(goals.get("obstacles") or []):
            _draw_shape(self.vis[f"{OBSTACLES_NODE}/{k}"], entry, COLORS["obstacle"])
        shape, poses = goals.get("object_shape"), goals.get("object_poses")
        if not shape or not poses:
            return None
        _draw_shape(self.vis[f"{SHAPE_NODE}/shape"], shape, COLORS["object"], opacity=0.6)
        positions = np.asarray(poses["positions"], dtype=float)[frames]
        quaternions = np.asarray(poses["quaternions"], dtype=float)[frames]
        start = int(np.abs(frames - start_frame).argmin())
        self.vis[SHAPE_NODE].set_transform(pose_matrix(positions[start], quaternions[start], [1, 1, 1]))
        return positions, quaternions

    def load_motion(
        self,
        X: np.ndarray,
        targets: np.ndarray | None,
        obtained: np.ndarray | None,
        fps: float,
        start_frame: int = 0,
        max_frames: int | None = MAX_FRAMES,
        goals: dict | None = None,
    ) -> meshcat.animation.Animation | None:
        """Draw paths, markers and the robots at ``start_frame``; return the animation (M > 1).

        ``targets`` may run past ``X`` (a run stopped part way): the whole desired path is
        drawn, the target spheres follow the points solved. A motion of more than
        ``max_frames`` points animates the points :func:`sampled_frames` picks, ``start_frame``
        among them (the paths are drawn whole). ``goals`` (a run's :meth:`~coopik.goals.Goals.summary`) adds the
        orientation arrows and the clearance line (:mod:`~coopik.viz.goal_markers`).
        """
        ee = self.robot.positions(X)
        obtained = ee if obtained is None else obtained
        frames = sampled_frames(len(X), max_frames, keep=start_frame)
        if self._recorder is not None:
            self._recorder.points = None if len(frames) == len(X) else frames.tolist()
        placements = self.placements(X[frames])
        self.draw_paths("desired", targets)
        self.draw_paths("obtained", obtained)
        if targets is None:
            self.remove_targets()
        self.show(X[start_frame])
        self.place_markers(None if targets is None else targets[start_frame], ee[start_frame])
        self.frame_camera(placements, ee if targets is None else np.concatenate([ee, targets]), force=True)
        shown = None if targets is None else targets[: len(X)][frames]
        goal = goal_frames(self.robot, goals, X[frames], shown, frames)
        self.goal_markers.draw(goal, int(np.searchsorted(frames, start_frame)))
        self._set_legend(goal, [] if goal is None or len(X) < 2 else goal_notes(goal, frames))
        shape_poses = self.draw_bodies(goals, frames, start_frame)
        if len(X) < 2:
            return None
        return self.animation(X[frames], shown, ee[frames], fps, placements, goal, shape_poses)


def _draw_shape(node: Any, entry: dict, color: int, opacity: float = 1.0) -> None:
    """An obstacle's or object's shape (a task-file entry, :meth:`coopik.Obstacle.to_dict`) at its pose under ``node``."""
    import pinocchio as pin

    g = import_meshcat().geometry
    material = g.MeshLambertMaterial(color=color, opacity=opacity, transparent=opacity < 1.0)
    pose = entry.get("pose", {})
    local = pose_matrix(pose.get("xyz", [0.0, 0.0, 0.0]), pose.get("quaternion", [0, 0, 0, 1]), [1, 1, 1])
    upright = np.eye(4)  # meshcat's cylinders stand along y, the shapes' along z
    upright[:3, :3] = pin.rpy.rpyToMatrix(math.pi / 2, 0.0, 0.0)
    if "box" in entry:
        node.set_object(g.Box(entry["box"]), material)
    elif "sphere" in entry:
        node.set_object(g.Sphere(entry["sphere"]), material)
    elif "cylinder" in entry or "capsule" in entry:
        size = entry.get("cylinder") or entry["capsule"]
        node.set_object(g.Cylinder(size["length"], size["radius"]), material)
        if "capsule" in entry:
            for end in (-0.5, 0.5):
                cap = node[f"cap{end:+}"]
                cap.set_object(g.Sphere(size["radius"]), material)
                cap.set_transform(pose_matrix([0.0, end * size["length"], 0.0], [0, 0, 0, 1], [1, 1, 1]))
        local = local @ upright
    else:
        readers = {".stl": g.StlMeshGeometry, ".obj": g.ObjMeshGeometry, ".dae": g.DaeMeshGeometry}
        reader = readers.get(Path(entry["mesh"]).suffix.lower())
        if reader is None:  # another format trimesh reads: sent as STL
            import trimesh

            with tempfile.TemporaryDirectory() as folder:
                copy = Path(folder) / "mesh.stl"
                trimesh.load(entry["mesh"], force="mesh").export(copy)
                node.set_object(g.StlMeshGeometry.from_file(str(copy)), material)
        else:
            node.set_object(reader.from_file(entry["mesh"]), material)
        local = local @ np.diag([*entry.get("scale", [1.0, 1.0, 1.0]), 1.0])
    node.set_transform(local)


def sampled_frames(m: int, max_frames: int | None = MAX_FRAMES, keep: int | None = None) -> np.ndarray:
    """The indices of the path points an animation of ``m`` points shows, in increasing order.

    All of them, or ``max_frames`` spread evenly from the first to the last: a browser replays a
    few hundred frames smoothly, while tens of thousands make a page of tens of megabytes that
    takes minutes to build. ``keep`` (the point a page opens at) is always one of them: it takes
    the place of the sample nearest it, which lies between the same neighbours.
    """
    if max_frames is None or m <= max_frames:
        return np.arange(m)
    frames = np.unique(np.linspace(0, m - 1, max(int(max_frames), 2)).round().astype(int))
    if keep is not None and 0 <= keep < m:
        frames[np.abs(frames - keep).argmin()] = keep
    return frames


def motion_inputs(
    robot: CooperativeRobot, X: Any, targets: Any, obtained: Any, fps: float
) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """A motion's arrays, checked: ``X`` (M, D), ``targets`` (M' >= M, n_ee, 3), ``obtained`` (M, n_ee, 3).

    Raises:
        InputError: an empty trajectory, arrays of the wrong shape or not finite, or a bad ``fps``.
    """
    X = robot.check_population(X, "X")
    if len(X) == 0:
        raise InputError("the joint trajectory is empty: no configuration to show", name="X")
    if not (np.isfinite(fps) and fps > 0):
        raise InputError(f"fps must be a positive number, got {fps}", name="fps")
    m = len(X)
    if targets is not None:
        targets = as_points(targets, robot.n_ee, "targets")
        if len(targets) < m:
            raise InputError(f"targets has {len(targets)} points but the joint trajectory has {m}", name="targets")
    obtained = None if obtained is None else as_points(obtained, robot.n_ee, "obtained", m)
    return X, targets, obtained
