"""Reference paths for the master end-effector: a registry of path types, each schema beside its points.

Every function returns an ``(M, 3)`` float array of positions in metres in the world frame:

- the paper's four (reconstruction §5.5, :mod:`coopik.paths.curves`): :func:`sinusoidal`,
  :func:`circular`, :func:`trapezoidal`, :func:`rose`, also by name through :func:`get`
  and :func:`names`;
- user paths from waypoints (:func:`waypoints`, :mod:`coopik.paths.polyline`) or a CSV file
  (:func:`from_csv`, :mod:`coopik.paths.csv_file`).

Each path type is registered (:mod:`coopik.paths.registry`) with the schema of its ``task.path``
section in a task file; :func:`path_types` lists them all, in the order they are imported here.

A path has at most :data:`MAX_POINTS` points (a million: 17 minutes of motion sampled at
1 kHz; the paper's paths have 200). More is refused with an :class:`InputError` naming
``points`` and the cap before anything is allocated, rather than a ``MemoryError``
(a tracked run keeps about a kilobyte per point, see :func:`coopik.task.Task.initial_x`).
"""

from __future__ import annotations

# The order of these imports is the order of path_types(): the paper's four, then user paths.
from coopik.paths.curves import (
    DEFAULT_Z,
    TRAPEZOID_CORNERS,
    CircularPath,
    CurvePath,
    RosePath,
    SinusoidalPath,
    TrapezoidalPath,
    circular,
    rose,
    sinusoidal,
    trapezoidal,
)

# isort: split
from coopik.paths.polyline import WaypointsPath, waypoints

# isort: split
from coopik.paths.csv_file import CsvPath, from_csv, to_csv

# isort: split
from coopik._core.memory import available_memory
from coopik.paths.registry import (
    PathSpec,
    PathType,
    get,
    names,
    paper_paths,
    path_type,
    path_types,
    register,
    spec_union,
)
from coopik.paths.sampling import MAX_POINTS, Mode, polyline_length

__all__ = [
    "PAPER_PATHS",
    "TRAPEZOID_CORNERS",
    "DEFAULT_Z",
    "MAX_POINTS",
    "Mode",
    "sinusoidal",
    "circular",
    "trapezoidal",
    "rose",
    "waypoints",
    "from_csv",
    "to_csv",
    "polyline_length",
    "get",
    "names",
    "available_memory",
    "PathSpec",
    "PathType",
    "register",
    "path_type",
    "path_types",
    "paper_paths",
    "spec_union",
    "CurvePath",
    "SinusoidalPath",
    "CircularPath",
    "TrapezoidalPath",
    "RosePath",
    "WaypointsPath",
    "CsvPath",
]

PAPER_PATHS = paper_paths()  # name -> function, in the paper's order
