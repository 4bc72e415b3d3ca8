"""What a task asks beyond positions: orientation targets and collision avoidance, resolved for a run.

The user-facing pieces are two settings classes:

- :class:`Orientation`, one per end-effector (None leaves it free): a tool axis aligned with a
  direction (``axis`` and ``direction``, what a 5-DOF youBot arm can do), or a full rotation
  (``rotation``), given in the world or in the held object's frame.
- :class:`CollisionSettings`: the least distance [m] every checked pair of collision objects
  must keep, and which pairs are not checked; on by default where the model has collision
  geometry (:func:`collision_default`), against world obstacles and the carried object's shape
  too (:class:`coopik.Obstacle`).

:func:`resolve_goals` turns them into :class:`Goals`, what the solvers read: the axis goals
(a full rotation is two of them, the tool's x and z axes), the world direction of each goal at
each path point, and the robot's :class:`~coopik.model.collision.CollisionModel`. The local solver
adds a residual row triple ``w (d - R a)`` per axis goal and one row ``max(0, c - d_min)`` for
the clearance; the population objective adds the same terms to f'. Whatever solved a point,
:meth:`Goals.measure` measures its orientation errors [rad] and clearance [m] with the robot's
kinematics, and a point closer than the clearance or off an orientation target is not found.

The modules: :mod:`~coopik.goals.settings` (:class:`Orientation`, :class:`CollisionSettings`
and their checks), :mod:`~coopik.goals.angles` (the orientation errors' angles) and
:mod:`~coopik.goals.resolved` (:class:`Goals`, :func:`resolve_goals`).
"""

from coopik.goals.angles import axis_angles, rotation_angles
from coopik.goals.resolved import Goals, collision_asked, collision_default, has_collision_geometry, resolve_goals
from coopik.goals.settings import (
    AXES,
    DEFAULT_CLEARANCE,
    ORIENTATION_FRAMES,
    CollisionSettings,
    Orientation,
    as_collision,
    as_orientations,
)

__all__ = [
    "AXES",
    "ORIENTATION_FRAMES",
    "DEFAULT_CLEARANCE",
    "Orientation",
    "CollisionSettings",
    "Goals",
    "resolve_goals",
    "collision_default",
    "collision_asked",
    "has_collision_geometry",
    "as_orientations",
    "as_collision",
    "axis_angles",
    "rotation_angles",
]
