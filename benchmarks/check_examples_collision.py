"""Are the shipped example tasks collision-free? Each one, a few points, checked by coal on the true shapes.

For every ``examples/tasks/*.yaml``: the task is run as ``coopik track`` runs it (its own
algorithm, goals, obstacles and object shape), on all its points, or on ``--points`` points along its
path for a quick look. Where the model
has collision geometry, coal's signed distance of every checked pair's true collision shapes
(cylinders and meshes, not the kernels' primitives; the held object at each point's pose) is
computed at every solved point, with the task's own collision model where avoidance is on and
the default one (clearance 0.02 m) where the task turns it off.

A line per task: algorithm, avoidance on/off, points found, coal's least distance, and the
points closer than the clearance (by coal). The check's claim, printed as PASS or MISS per
task with avoidance on: no *found* point is closer than the clearance by coal. The paper's
tasks (``collision: false``) are reported, not judged.

Run:  python benchmarks/check_examples_collision.py [--points N] [--only NAME ...]
"""

from __future__ import annotations

import argparse
import os
import time
import warnings
from pathlib import Path

import numpy as np

from coopik.goals import has_collision_geometry, resolve_goals
from coopik.problem.paper_objective import ProblemSettings
from coopik.run.tracking import track_object, track_path
from coopik.solvers import make_solver_settings
from coopik.task import load_task

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "tasks"


def check(file: Path, points: int | None) -> str:
    task = load_task(file)
    if points is not None:
        task = task.with_overrides(points=points)
    robot = task.build_robot()
    options = task.goal_options(robot)
    poses = task.object_poses()
    algorithm = task.solver.algorithm
    run = {
        "settings": make_solver_settings(algorithm, **task.solver.settings),
        "objective": ProblemSettings.from_dict(task.solver.objective),
        "rng": task.solver.seed,
        "progress": False,
    }
    x0 = task.initial_x(robot)
    start = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if poses is not None:
            grasps = np.array(task.task.object.grasps, dtype=float)
            result = track_object(robot, poses, grasps, x0, algorithm, **run, **options)
        else:
            result = track_path(robot, task.path_points(), task.relative_array(robot), x0, algorithm, **run, **options)
    wall = time.perf_counter() - start
    name = f"{file.stem:<22} {algorithm:<7}"
    if not has_collision_geometry(robot):
        return f"{name} no collision geometry; {int(result.found.sum())}/{len(result.found)} found ({wall:.1f} s)"
    on = result.clearance is not None
    object_poses = None if poses is None else (poses.rotations, poses.positions)
    goals = resolve_goals(
        robot,
        None,
        options["collision"] if on else True,
        len(result.found),
        None if poses is None else poses.rotations,
        obstacles=options.get("obstacles"),
        object_shape=options.get("object_shape"),
        object_positions=None if poses is None else poses.positions,
        algorithm=algorithm,
    )
    model, clearance = goals.collision, goals.clearance
    coal = model.reference_distances(result.x, object_poses).min(axis=1)
    closer = np.flatnonzero(coal < clearance)
    found_closer = [int(k) for k in closer if result.found[k]]
    verdict = ("PASS" if not found_closer else "MISS") if on else "(off: reported)"
    return (
        f"{name} avoidance {'on ' if on else 'off'} found {int(result.found.sum())}/{len(result.found)}  "
        f"coal least {coal.min():+.4f} m  closer than {clearance:g} m: {closer.tolist()}  "
        f"found but closer: {found_closer}  {verdict} ({wall:.1f} s)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=None, help="points per task (default: the task's own)")
    parser.add_argument("--only", nargs="*", help="task names (default: every example)")
    args = parser.parse_args()
    per_task = "each task's own points" if args.points is None else f"{args.points} points per task"
    print(f"check_examples_collision: {per_task}; load average {os.getloadavg()[0]:.1f}")
    for file in sorted(EXAMPLES.glob("*.yaml")):
        if args.only and file.stem not in args.only:
            continue
        print(check(file, args.points), flush=True)


if __name__ == "__main__":
    main()
