"""The worker side of a study: one job tracked inside a Dask worker process, its files sent back.

A worker needs no access to the client's files: it gets the path, the robot's URDF text (see
:func:`robot_payload`), the settings and, for a partial job, the saved prefix; it tracks into a
scratch folder of its own and returns the three result files' bytes.
"""

from __future__ import annotations

import hashlib
import json
import os
import socket
import tempfile
import time
import warnings
from pathlib import Path

from coopik.exceptions import CoopikError, InputError, ResultsError

__all__ = ["robot_payload", "run_work"]

_ROBOTS: dict = {}  # per process: the robots built so far, by payload key (None: the paper's youBots)


def _robot(payload: dict | None = None):
    """The robot of a job, built once per process and kept for all its jobs."""
    key = None if payload is None else payload["key"]
    robot = _ROBOTS.get(key)
    if robot is None:
        from coopik.model.robot import CooperativeRobot

        if payload is None:
            robot = CooperativeRobot.youbots()
        else:
            import pinocchio as pin

            from coopik.model.robot import ModelSource
            from coopik.run.checkpoint import model_hash

            # from the URDF text, not the file: a worker need not see the client's files
            source = ModelSource(payload["xml"], payload["origin"], [])
            robot = CooperativeRobot(
                pin.buildModelFromXML(payload["xml"]),
                payload["end_effectors"],
                bounds=payload["bounds"] or None,
                source=source,
            )
            robot.spec = payload["spec"]
            if model_hash(robot) != payload["model_hash"]:
                raise ResultsError(
                    f"the robot built on {socket.gethostname()} from {payload['origin']} differs from "
                    "the client's (its joint bounds or end-effectors); check the coopik and Pinocchio "
                    "versions of the workers"
                )
        _ROBOTS[key] = robot
    return robot


def robot_payload(robot) -> dict:
    """What a worker needs to rebuild ``robot``: its URDF text, end-effectors, bounds and spec.

    Raises:
        InputError: the robot was not built from a model file or name (there is no URDF to send).
    """
    from coopik.run.checkpoint import model_hash

    if robot.source is None or robot.spec is None:
        raise InputError(
            "a study file's robot must come from a model file or name (it is rebuilt on the workers)", name="robot"
        )
    payload = {
        "xml": robot.source.xml,
        "origin": robot.source.origin,
        "end_effectors": list(robot.end_effectors),
        "bounds": {k: list(v) for k, v in (robot.spec.get("bounds") or {}).items()},
        "spec": robot.spec,
        "model_hash": model_hash(robot),
    }
    payload["key"] = hashlib.sha256(json.dumps(payload, sort_keys=True, default=str).encode()).hexdigest()
    return payload


def _scratch() -> str | None:
    """The Dask worker's local directory (None outside a worker: the system's temporary folder)."""
    try:
        from distributed import get_worker

        return get_worker().local_directory
    except (ImportError, ValueError):
        return None


def run_work(work: dict) -> dict:
    """Run one job in this process (a Dask worker) into a scratch folder; returns its result files.

    ``work`` holds everything :func:`~coopik.run.tracking.track_path` needs (see ``Job.inputs``),
    ``algorithm``, ``seed`` and ``prefix``: the run files of a partial job (or None), which is
    continued. A :class:`CoopikError` is returned, not raised: it would only raise again.

    Returns:
        Where it ran (``host``, ``pid``, ``worker``), then ``files`` (name -> bytes) and
        ``wall_time`` [s], or ``error`` (the CoopikError as text).
    """
    from coopik.run.result_files import RUN_FILES
    from coopik.run.tracking import track_path

    start = time.perf_counter()
    where = {"host": socket.gethostname(), "pid": os.getpid()}
    try:
        from distributed import get_worker

        where["worker"] = get_worker().address
    except (ImportError, ValueError):
        where["worker"] = None
    try:
        robot = _robot(work["robot"])
        with tempfile.TemporaryDirectory(prefix="coopik-job-", dir=_scratch()) as tmp:
            folder = Path(tmp) / "run"
            prefix = work["prefix"]
            if prefix:
                folder.mkdir()
                for name, data in prefix.items():
                    (folder / name).write_bytes(data)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # a torn saved row is solved again; the client said so
                track_path(
                    robot,
                    work["path"],
                    work["relative"],
                    work["x0"],
                    work["algorithm"],
                    work["settings"],
                    work["seed"],
                    progress=False,
                    objective=work["objective"],
                    max_step=work.get("max_step"),
                    out=folder,
                    resume=bool(prefix),
                    collision=False,  # a study compares the algorithms on the paper's problem: no collision rows
                )
            files = {name: (folder / name).read_bytes() for name in RUN_FILES}
    except CoopikError as err:
        return where | {"error": f"{type(err).__name__}: {err}"}
    return where | {"files": files, "wall_time": time.perf_counter() - start}
