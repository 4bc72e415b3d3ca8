"""User paths through waypoints: a polyline, kept as given or resampled, and its ``task.path`` spec."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import Field

from coopik.paths import sampling
from coopik.paths.registry import PathSpec, register
from coopik.paths.sampling import Mode
from coopik.paths.schema import Count, Vec3

__all__ = ["waypoints", "WaypointsPath"]


def waypoints(
    points_xyz: Sequence[Sequence[float]] | np.ndarray, samples: int | None = None, *, mode: Mode = "linear"
) -> np.ndarray:
    """A path through the given waypoints.

    Args:
        points_xyz: (W, 3) waypoints [m], W >= 2.
        samples: None returns the waypoints themselves; otherwise the number of points M (>= 2)
            to resample the polyline into, first and last waypoint included.
        mode: ``linear`` spreads the samples uniformly in the polyline parameter, i.e. the same
            number per segment whatever its length; ``arclength`` spaces them at equal arc length
            along the whole polyline (the waypoints themselves are then generally not samples).

    Returns:
        (M, 3) positions [m] (a copy).

    Raises:
        InputError: wrong shape, fewer than 2 waypoints, non-finite values, bad ``samples`` or
            ``mode``, or coinciding waypoints with ``arclength``.
    """
    vertices = sampling.as_points(points_xyz, "waypoints")
    mode = sampling.mode(mode)
    if samples is None:
        return vertices.copy()
    m = sampling.count(samples, "samples")
    if mode == "arclength":
        return sampling.arclength_resample(vertices, m)
    return sampling.linear_resample(vertices, m)


class WaypointsPath(PathSpec):
    """``task.path`` of type ``waypoints``: a polyline, optionally resampled."""

    error_field = "waypoints"

    type: Literal["waypoints"]
    waypoints: Annotated[list[Vec3], Field(min_length=2)]  # [m] (x, y, z) each
    points: Count | None = None  # M after resampling; None keeps the waypoints
    mode: Mode = "linear"

    def generate(self, folder: Path) -> np.ndarray:
        """The waypoints, resampled to ``points`` if given (``folder`` is not used)."""
        return waypoints(self.waypoints, self.points, mode=self.mode)

    def point_count(self) -> int:
        """``points``, or the number of waypoints when they are kept as given."""
        return self.points if self.points is not None else len(self.waypoints)


register(WaypointsPath)
