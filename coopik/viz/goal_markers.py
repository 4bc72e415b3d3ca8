"""A run's goals drawn over its motion: orientation targets and tool axes as arrows, the clearance as a line.

For every axis goal of a run (:meth:`coopik.goals.Goals.summary`), two arrows start at its
end-effector: the direction asked (green, from the target position) and the tool axis reached
(blue, the end-effector's rotation times the goal's tool axis). With collision avoidance on, a
red line joins the closest pair's witness points: thin and pale while the clearance is kept,
thick and bright where it falls below the one asked. Each frame of an animation places them anew.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from coopik.viz.codec import import_meshcat
from coopik.viz.poses import bar_pose, pose_matrix, y_to

if TYPE_CHECKING:
    import meshcat

    from coopik.model.robot import CooperativeRobot

__all__ = [
    "ARROWS",
    "CLEARANCE_RADII",
    "GOAL_COLORS",
    "ArrowStyle",
    "GoalFrames",
    "GoalMarkers",
    "goal_frames",
    "goal_legend",
    "goal_notes",
]

#: Colours of the goal markers (hex RGB).
GOAL_COLORS = {
    "direction": 0x1B9E3E,  # the direction asked (the targets' green)
    "tool": 0x1F5FD1,  # the tool axis reached (the obtained path's blue)
    "below": 0xE3120B,  # the closest pair, nearer than the clearance asked
    "kept": 0xF08A84,  # the closest pair, keeping the clearance
}


@dataclass(frozen=True)
class ArrowStyle:
    """The look of an arrow along a node's y axis, from its origin."""

    length: float  # [m] from foot to tip
    shaft: float  # [m] radius of the shaft
    tip: float  # [m] length of the cone
    tip_radius: float  # [m]
    opacity: float  # 1: opaque


#: The direction asked is a longer, wider, see-through arrow around the tool axis reached: where
#: they agree the blue arrow shows inside the green one, where they do not they part.
ARROWS = {
    "direction": ArrowStyle(length=0.17, shaft=0.008, tip=0.04, tip_radius=0.018, opacity=0.45),
    "tool": ArrowStyle(length=0.13, shaft=0.004, tip=0.032, tip_radius=0.012, opacity=1.0),
}
#: The clearance line's radius and its end dots' [m], while kept and where it is not. They are
#: drawn over everything (no depth test): the closest pair is often between two bodies.
CLEARANCE_RADII = {"kept": (0.003, 0.008), "below": (0.007, 0.014)}
_HIDDEN = [1e-6, 1e-6, 1e-6]  # the scale of a marker not shown this frame

AXIS_NAMES = {(1.0, 0.0, 0.0): "x", (0.0, 1.0, 0.0): "y", (0.0, 0.0, 1.0): "z"}


@dataclass
class GoalFrames:
    """What the goal markers show at each animation frame (F frames, G axis goals)."""

    names: list[str]  # (G,) node name of each axis goal: end-effector and tool axis
    origins: np.ndarray  # (F, G, 3) [m] foot of the asked direction: the end-effector's target position
    directions: np.ndarray  # (F, G, 3) unit direction asked, in the world
    tool_origins: np.ndarray  # (F, G, 3) [m] foot of the tool axis: the end-effector's reached position
    tool_axes: np.ndarray  # (F, G, 3) unit tool axis reached, in the world
    clearance: np.ndarray | None  # (F,) [m] least distance of the checked pairs; None: collision off
    points: np.ndarray | None  # (F, 2, 3) [m] the closest pair's witness points
    pairs: list[str] | None  # (F,) the closest pair's name
    asked: float | None  # [m] the clearance asked

    @property
    def angles(self) -> np.ndarray:
        """(F, G) [rad] between each tool axis reached and the direction asked."""
        cos = np.einsum("fgi,fgi->fg", self.tool_axes, self.directions)
        return np.arccos(np.clip(cos, -1.0, 1.0))

    @property
    def below(self) -> np.ndarray:
        """(F,) where the clearance is below the one asked (all False with collision off)."""
        if self.clearance is None:
            return np.zeros(len(self.origins), dtype=bool)
        return self.clearance < self.asked


def _axis_name(axis: np.ndarray) -> str:
    key = tuple(float(round(c, 12)) for c in axis)
    return AXIS_NAMES.get(key, "axis")


def goal_frames(
    robot: CooperativeRobot, goals: dict | None, X: np.ndarray, targets: np.ndarray | None, points: np.ndarray
) -> GoalFrames | None:
    """The goal markers' placements for the configurations ``X`` (F, D), or None for a run without goals.

    Args:
        robot: the robot of the run.
        goals: the run's :meth:`coopik.goals.Goals.summary` (``TrackingResult.goals``), or None.
        X: the configurations the animation shows.
        targets: the target positions (F, n_ee, 3) [m] at those frames; None: the reached ones.
        points: the path point index (F,) of each frame (picks the directions asked).
    """
    if not goals:
        return None
    frames = np.asarray(goals.get("frames", []), dtype=np.int64).reshape(-1)
    G = len(frames)
    axes = np.asarray(goals.get("axes", []), dtype=float).reshape(G, 3)
    collision = goals.get("collision")
    if G == 0 and not collision:
        return None
    positions, rotations = robot.placements(X)
    directions = np.asarray(goals.get("directions", []), dtype=float) if G else np.zeros((len(X), 0, 3))
    origins = positions if targets is None else np.asarray(targets, dtype=float)
    names = [f"{robot.end_effectors[e]}_{_axis_name(a)}{g}" for g, (e, a) in enumerate(zip(frames, axes))]
    clearance = witness = pair_names = asked = None
    if collision:
        from coopik.goals import resolve_goals

        # the obstacles of the run count for the closest pair; the held object's shape does not here
        resolved = resolve_goals(robot, None, collision, obstacles=goals.get("obstacles"))
        model = resolved.collision
        clearance, pair, witness = model.closest_points(X)
        pair_names = [model.pairs[p].name if p >= 0 else "" for p in pair]
        asked = float(resolved.clearance)
    return GoalFrames(
        names=names,
        origins=origins[:, frames],
        directions=directions[np.asarray(points, dtype=np.int64)] if G else directions,
        tool_origins=positions[:, frames],
        tool_axes=np.einsum("fgij,gj->fgi", rotations[:, frames], axes),
        clearance=clearance,
        points=witness,
        pairs=pair_names,
        asked=asked,
    )


def goal_legend(goal: GoalFrames) -> str:
    """The legend's lines (HTML) for the goal markers shown, with the run's least clearance."""
    lines = []
    if goal.names:
        lines.append(f'<span style="color:#{GOAL_COLORS["direction"]:06x}">&#10140;</span> direction asked &nbsp;')
        lines.append(f'<span style="color:#{GOAL_COLORS["tool"]:06x}">&#10140;</span> tool axis')
    if goal.clearance is not None:
        k = int(np.argmin(goal.clearance))
        colour = GOAL_COLORS["below" if goal.below[k] else "kept"]
        lines.append(
            f'<br><span style="color:#{colour:06x}">&#9644;</span> closest pair: '
            f"least clearance {1000 * goal.clearance[k]:.1f} mm (asked {1000 * goal.asked:.0f} mm)"
        )
    return "\n".join(lines)


def goal_notes(goal: GoalFrames, points: np.ndarray) -> list[str]:
    """One line per animation frame: the path point, its clearance and largest axis error."""
    notes = []
    angles = np.degrees(goal.angles)
    for i, k in enumerate(points):
        parts = [f"point {int(k)}"]
        if goal.clearance is not None:
            flag = " (below the " + f"{1000 * goal.asked:.0f} mm asked)" if goal.below[i] else ""
            parts.append(f"clearance {1000 * goal.clearance[i]:.1f} mm{flag}: {goal.pairs[i]}")
        if angles.shape[1]:
            parts.append(f"tool axis off by {angles[i].max():.1f}&deg;")
        notes.append(" &middot; ".join(parts))
    return notes


class GoalMarkers:
    """The arrows and the clearance line of a run's goals, drawn under ``root/goals``."""

    def __init__(self, vis: meshcat.Visualizer, root: str):
        self.vis = vis
        self.node = f"{root}/goals"

    def _arrow(self, path: str, colour: int, style: ArrowStyle) -> None:
        """An arrow along the y axis of node ``path``, from its origin."""
        g = import_meshcat().geometry

        material = g.MeshLambertMaterial(color=colour, opacity=style.opacity)
        shaft = style.length - style.tip
        self.vis[f"{path}/shaft"].set_object(g.Cylinder(shaft, style.shaft), material)
        self.vis[f"{path}/shaft"].set_transform(pose_matrix([0.0, 0.5 * shaft, 0.0], [0, 0, 0, 1], [1, 1, 1]))
        self.vis[f"{path}/tip"].set_object(
            g.Cylinder(style.tip, radiusTop=0.0, radiusBottom=style.tip_radius), material
        )
        self.vis[f"{path}/tip"].set_transform(pose_matrix([0.0, shaft + 0.5 * style.tip, 0.0], [0, 0, 0, 1], [1, 1, 1]))

    def draw(self, goal: GoalFrames | None, k: int = 0) -> None:
        """Send the markers' geometry (or remove them for None) and place them at frame ``k``."""
        g = import_meshcat().geometry

        self.vis[self.node].delete()
        if goal is None:
            return
        for name in goal.names:
            for kind, style in ARROWS.items():
                self._arrow(f"{self.node}/{kind}/{name}", GOAL_COLORS[kind], style)
        if goal.clearance is not None:
            for kind, (line, dot) in CLEARANCE_RADII.items():
                # drawn last (a transparent pass) and over everything
                material = g.MeshLambertMaterial(color=GOAL_COLORS[kind], transparent=True, depthTest=False)
                self.vis[f"{self.node}/clearance/{kind}/line"].set_object(g.Cylinder(1.0, line), material)
                for end in ("0", "1"):
                    self.vis[f"{self.node}/clearance/{kind}/{end}"].set_object(g.Sphere(dot), material)
        for path, (position, quat, scale) in self.poses(goal, k):
            self.vis[path].set_transform(pose_matrix(position, quat, scale))

    def poses(self, goal: GoalFrames, k: int) -> list[tuple[str, tuple[list[float], list[float], list[float]]]]:
        """Each marker node's position, quaternion (x, y, z, w) and scale at frame ``k``."""
        out = []
        one = [1.0, 1.0, 1.0]
        for g, name in enumerate(goal.names):
            asked = (goal.origins[k, g].tolist(), y_to(goal.directions[k, g]), one)
            reached = (goal.tool_origins[k, g].tolist(), y_to(goal.tool_axes[k, g]), one)
            out += [(f"{self.node}/direction/{name}", asked), (f"{self.node}/tool/{name}", reached)]
        if goal.clearance is not None:
            position, quat, scale = bar_pose(goal.points[k, 0], goal.points[k, 1])
            state = "below" if goal.below[k] else "kept"
            for kind in CLEARANCE_RADII:
                shown = kind == state
                out.append((f"{self.node}/clearance/{kind}/line", (position, quat, scale if shown else _HIDDEN)))
                for end in (0, 1):
                    dot = (goal.points[k, end].tolist(), [0.0, 0.0, 0.0, 1.0], one if shown else _HIDDEN)
                    out.append((f"{self.node}/clearance/{kind}/{end}", dot))
        return out

    def animate(self, frame: Any, goal: GoalFrames, k: int) -> None:
        """Key frame ``k`` of the markers into an animation frame (``Animation.at_frame``)."""
        for path, (position, quat, scale) in self.poses(goal, k):
            node = frame[path]
            node.set_property("position", "vector3", position)
            node.set_property("quaternion", "quaternion", quat)
            node.set_property("scale", "vector3", scale)
