"""The ``coopik`` command: thin commands over the library.

Exit status: 0 done; 1 solved, but some points missed the tolerance (they are listed);
2 bad input (a one-line message, no traceback); 130 interrupted (what was solved is kept).
"""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path

from coopik._core.interrupts import DeferredInterrupt
from coopik.exceptions import CoopikError, InputError, SettingsError
from coopik.model.shipped import DEFAULT_MODEL, SHIPPED

__all__ = ["main", "build_parser"]

EXIT_OK, EXIT_MISSED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130


def _pairs(values: Sequence[str], flag: str) -> dict[str, str]:
    out = {}
    for item in values or ():
        if "=" not in item:
            raise SettingsError(f"{flag} takes NAME=VALUE, got '{item}'")
        key, value = item.split("=", 1)
        out[key] = value
    return out


_TRUSTED_MODELS = (
    "Model files are trusted input, like code: xacro evaluates the Python expressions of a .xacro file "
    "(${...}, $(eval ...)) and of the files it includes, with your rights. Load only descriptions you "
    "would run as a program."
)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``coopik`` (every command's help is complete)."""
    parser = argparse.ArgumentParser(
        prog="coopik",
        description="Inverse kinematics of cooperative mobile manipulators: a precise compiled solver "
        "(hybrid, the default) and the paper's self-adaptive differential evolution (sde).",
        epilog="Exit status: 0 done, 1 some points missed the tolerance, 2 bad input, 130 interrupted.",
    )
    parser.add_argument("--version", action="store_true", help="print the version and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser(
        "track",
        help="track a path from a YAML task file",
        description="Track the task's path point by point, writing results as they are solved.",
    )
    p.add_argument("task", help="the YAML task file (see examples/tasks)")
    p.add_argument("--out", help="results folder (default: the task's output.dir)")
    p.add_argument(
        "--algorithm", help="solver, overriding solver.algorithm (see `coopik info --algorithms`; default hybrid)"
    )
    p.add_argument("--seed", type=int, help="random seed, overriding solver.seed")
    p.add_argument("--points", type=int, help="number of path points M, overriding task.path.points")
    p.add_argument("--resume", action="store_true", help="continue an interrupted run saved in the results folder")
    p.add_argument("--overwrite", action="store_true", help="replace a run saved in the results folder")
    p.add_argument(
        "--warm-start", action="store_true", help="seed each point's population with the previous solution (extension)"
    )
    p.add_argument("--no-html", action="store_true", help="do not write animation.html")
    p.add_argument("--no-plots", action="store_true", help="do not write the tracking plots (PNG)")
    p.add_argument(
        "--view", action="store_true", help="open a live meshcat tab (127.0.0.1) and play the motion as it is solved"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")

    p = sub.add_parser(
        "view",
        help="replay a saved run in meshcat, or re-export its HTML animation",
        description="Replay a results folder live in a meshcat tab, or write it as one HTML file.",
    )
    p.add_argument("results", help="a results folder written by `coopik track`")
    p.add_argument("--html", metavar="OUT", help="write a self-contained HTML animation here instead of opening a tab")
    p.add_argument("--fps", type=float, default=20.0, help="animation frames per second (default 20)")

    p = sub.add_parser(
        "info",
        help="print a model's decision variables, bounds and frames",
        description="Load a URDF/xacro file or an example-robot-data robot and describe it.",
        epilog=_TRUSTED_MODELS,
    )
    p.add_argument(
        "model",
        nargs="?",
        default=DEFAULT_MODEL,
        help=f"a .urdf/.xacro path, an example-robot-data name, a model shipped with coopik ({', '.join(SHIPPED)}; "
        f"default {DEFAULT_MODEL}), or a task .yaml (its robot or team)",
    )
    p.add_argument("--end-effectors", nargs="+", metavar="FRAME", help="end-effector frames, master first")
    p.add_argument(
        "--xacro-arg", action="append", default=[], metavar="NAME=VALUE", help="a xacro argument (repeatable)"
    )
    p.add_argument(
        "--package-dir", action="append", default=[], metavar="DIR", help="a folder for package:// URIs (repeatable)"
    )
    p.add_argument("--frames", action="store_true", help="also list every frame of the model")
    p.add_argument("--algorithms", action="store_true", help="list the solvers (coopik.algorithms()) and exit")

    p = sub.add_parser(
        "urdf",
        help="expand a xacro file to URDF",
        description="Expand a xacro file to plain URDF.",
        epilog=_TRUSTED_MODELS,
    )
    p.add_argument("xacro", help="the .xacro file")
    p.add_argument("-o", "--output", required=True, help="the URDF file to write")
    p.add_argument(
        "--xacro-arg", action="append", default=[], metavar="NAME=VALUE", help="a xacro argument (repeatable)"
    )

    p = sub.add_parser(
        "study",
        help="run a study on Dask: the paper's comparison (Table 2, Figs. 6-13) or a study file's grid",
        description="Without STUDY.yaml: run algorithms x paths (part 1) and repeated SDE runs (part 2) of the "
        "paper's study, then write tables and plots. With STUDY.yaml: run its grid of tasks x algorithms x "
        "seeds x settings and write results.csv and summary.md. Jobs run on a Dask LocalCluster (one "
        "process per worker) or on the cluster of --scheduler; complete jobs are skipped, partial ones "
        "resumed.",
    )
    p.add_argument(
        "study", nargs="?", metavar="STUDY.yaml", help="a study file (see examples/studies); default: the paper's study"
    )
    p.add_argument("--paths", nargs="+", help="paths to run (default: the paper's four; not with STUDY.yaml)")
    p.add_argument(
        "--algorithms", nargs="+", help="algorithms of part 1 (default: sde cfpso fpa kabc hybrid; not with STUDY.yaml)"
    )
    p.add_argument(
        "--runs",
        type=int,
        default=None,
        help="SDE runs per path in part 2 (default 25; 0 skips part 2; not with STUDY.yaml)",
    )
    p.add_argument("--points", type=int, default=None, help="points per path M (default 200, or the study file's)")
    p.add_argument("--seed", type=int, default=None, help="base random seed (default 1; not with STUDY.yaml)")
    p.add_argument(
        "--workers", type=int, default=None, help="worker processes of the LocalCluster (default: the CPU count)"
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        default=None,
        help="a running Dask scheduler (e.g. tcp://10.0.0.5:8786) whose workers run the jobs, instead of a LocalCluster",
    )
    p.add_argument("--out", default=None, help="output folder (default results/study, or the study file's output.dir)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")

    from coopik.cli import export

    export.add_parser(sub)
    return parser


def _preload(args) -> None:
    """Import what ``args.command`` will use, so that no import runs while Ctrl+C raises.

    Each is optional here: a missing dependency is reported by the command that needs it.
    """
    import importlib

    names = {
        # no mesh reader for track: only a model with mesh files needs one (coopik.cli.track.build)
        "track": ["coopik.task", "coopik.run.tracking", "coopik.cli.track", "xacro"]
        + ([] if getattr(args, "no_progress", True) else ["tqdm.auto"])
        + ([] if getattr(args, "no_plots", True) else ["coopik.report"])
        + ([] if getattr(args, "no_html", True) and not getattr(args, "view", False) else ["coopik.viz"]),
        "view": ["coopik.run.tracking", "coopik.viz", "xacro", "trimesh"],
        "info": ["coopik.model.robot", "coopik.task", "coopik.solvers", "xacro"],
        "urdf": ["coopik.model.description", "xacro"],
        "study": ["coopik.study", "coopik.run.tracking", "xacro"],
        "export": ["coopik.run.tracking", "coopik.motion.ros2", "coopik.motion.timing", "xacro", "rosbags.rosbag2"],
    }.get(args.command, [])
    for name in names:
        try:
            importlib.import_module(name)
        except Exception:  # noqa: BLE001  (reported, with its own message, where it is used)
            pass


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``coopik`` with ``argv``; returns the exit status."""
    # First of all: a Ctrl+C from here on ends the command with status 130 and one line, never
    # a traceback, however early it comes (during start-up it is acted on after the imports).
    startup = DeferredInterrupt()
    command, started = "", False
    try:
        try:
            parser = build_parser()
            args = parser.parse_args(argv)
            if args.version:
                from coopik import __version__

                print(f"coopik {__version__}")
                return EXIT_OK
            if args.command is None:
                parser.print_help()
                return EXIT_BAD_INPUT
            command = args.command
            _preload(args)
        finally:
            startup.restore()
        if startup.caught:
            raise KeyboardInterrupt
        handlers = {"track": _track, "view": _view, "info": _info, "urdf": _urdf, "study": _study, "export": _export}
        handler = handlers[command]
        started = True
        return handler(args)
    except CoopikError as err:
        print(f"coopik {command}: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as err:  # the file system said no (permissions, a full disk): not a coopik bug
        print(f"coopik {command}: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        if not started:
            print(
                f"\ncoopik {command or '(starting)'}: interrupted before it started; nothing was written",
                file=sys.stderr,
            )
        else:
            again = "run the same command with --resume" if command == "track" else "run the same command again"
            print(f"\ncoopik {command}: interrupted; what was solved is saved ({again} to continue)", file=sys.stderr)
        return EXIT_INTERRUPTED


def _track(args) -> int:
    """``coopik track``: check the task, build the run, run it, report it (see :mod:`coopik.cli.track`)."""
    from coopik.cli import track as step

    job = step.check(args)
    live = step.build(args, job)
    result = step.run(args, job, live)
    found = step.report(args, job, result, live)
    step.time_run(args, job, result)
    return EXIT_OK if found else EXIT_MISSED


def _export(args) -> int:
    """``coopik export``: see :mod:`coopik.cli.export`."""
    from coopik.cli import export

    return export.run(args)


def _view(args) -> int:
    from coopik.exceptions import ResultsWarning
    from coopik.run.result import TrackingResult

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ResultsWarning)  # said below, on one line
        result = TrackingResult.load(args.results)
    if result.dropped:
        print(f"note: {result.dropped_note}", file=sys.stderr)
    if args.html:
        from coopik.viz import export_html

        # `view` has no --no-progress: the export's progress line shows at a terminal only
        page = export_html(result, Path(args.html), fps=args.fps, progress=sys.stderr.isatty())
        print(f"animation: {page}")
        return EXIT_OK
    from coopik.viz import Viewer, play_live

    viewer = Viewer(result.robot())
    print(f"meshcat: {viewer.url}  (Ctrl+C to quit)")
    play_live(viewer, result, fps=args.fps)
    try:
        input("press Enter to quit\n")
    except EOFError:
        pass
    return EXIT_OK


def _info(args) -> int:
    from coopik.model.description import load_model_source
    from coopik.model.robot import CooperativeRobot
    from coopik.model.shipped import shipped_model

    if args.algorithms:
        from coopik.solvers import algorithms, get_solver

        for name in algorithms():
            print(f"{name:<8} {get_solver(name).summary}")
        return EXIT_OK
    if Path(args.model).suffix in (".yaml", ".yml"):  # a task file: its robot (a model or a team)
        from coopik.task import load_task

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            robot = load_task(args.model).build_robot()
        print(robot.describe())
        if args.frames:
            print("frames: " + ", ".join(robot.frame_names()))
        return EXIT_OK
    xacro_args = _pairs(args.xacro_arg, "--xacro-arg")
    end_effectors = args.end_effectors
    if end_effectors is None:
        shipped = shipped_model(args.model)
        if shipped is None:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", UserWarning)
                source = load_model_source(args.model, xacro_args, args.package_dir)
            for warning in caught:  # e.g. joints without limits: one line each, not a Python warning
                print(f"coopik info: note: {warning.message}", file=sys.stderr)
            return _describe_model(source)
        end_effectors = list(shipped.end_effectors)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        robot = CooperativeRobot.load(args.model, end_effectors, xacro_args, args.package_dir)
    print(robot.describe())
    if args.frames:
        print("frames: " + ", ".join(robot.frame_names()))
    return EXIT_OK


def _describe_model(source) -> int:
    from coopik.model.description import build_model

    model = build_model(source)
    print(f"model: {source.origin}")
    print(f"joints ({model.njoints - 1}; give --end-effectors to see the decision variables of their chains):")
    for j in range(1, model.njoints):
        joint = model.joints[j]
        lo, hi = model.lowerPositionLimit[joint.idx_q], model.upperPositionLimit[joint.idx_q]
        print(f"  {model.names[j]:<32} {joint.shortname():<28} [{lo: .4g}, {hi: .4g}]")
    print("frames: " + ", ".join(f.name for f in model.frames))
    return EXIT_OK


def _urdf(args) -> int:
    from coopik.model.description import load_model_source

    path = Path(args.xacro)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", UserWarning)
        source = load_model_source(path, _pairs(args.xacro_arg, "--xacro-arg"))
    for warning in caught:
        print(f"coopik urdf: note: {warning.message}", file=sys.stderr)
    out = Path(args.output)
    try:
        out.write_text(source.xml)
    except OSError as err:
        raise SettingsError(f"cannot write {out}: {err}") from None
    print(f"wrote {out}")
    return EXIT_OK


def _study(args) -> int:
    from coopik.study import plan_study, plan_study_file, run_plan

    if args.study is not None:
        given = [
            flag
            for flag, value in (
                ("--paths", args.paths),
                ("--algorithms", args.algorithms),
                ("--runs", args.runs),
                ("--seed", args.seed),
            )
            if value is not None
        ]
        if given:
            raise InputError(f"{', '.join(given)}: not with a study file ({args.study}); set them in the file")
        plan = plan_study_file(
            args.study,
            out=None if args.out is None else Path(args.out),
            points=args.points,
            workers=args.workers,
            scheduler=args.scheduler,
            progress=not args.no_progress,
        )
        settings = plan.config["settings"]
        header = f"{len(plan.config['tasks'])} task(s)" + (f", settings {', '.join(settings)}" if settings else "")
        missed = "jobs with points"
    else:
        plan = plan_study(
            paths=args.paths,
            algorithms=args.algorithms,
            runs=25 if args.runs is None else args.runs,
            points=200 if args.points is None else args.points,
            seed=1 if args.seed is None else args.seed,
            workers=args.workers,
            out=Path("results/study" if args.out is None else args.out),
            progress=not args.no_progress,
            scheduler=args.scheduler,
        )
        header = "M = {points}, runs = {runs}, seed = {seed}".format(**plan.config)
        missed = "SDE points"
    engine = plan.scheduler or f"a LocalCluster of {plan.workers} worker process(es)"
    print(f"coopik study: {len(plan.jobs)} jobs ({plan.todo} to run) -> {plan.out} on {engine}; {header}")
    return _study_summary(run_plan(plan), missed)


def _study_summary(result, missed: str) -> int:
    """Print a :class:`~coopik.study.StudyResult`: its tables and counts; 1 when points missed (listed on stderr)."""
    if result.table:
        print()
        print(result.table)
    print(
        f"jobs: {result.ran} ran, {result.resumed} resumed, {result.skipped} already complete; "
        f"wall time {result.wall_time:.1f} s ({result.workers} worker(s))"
    )
    print(f"tables and figures in {result.out}: " + ", ".join(p.name for p in result.files))
    result.raise_for_failures()  # after the summary: the jobs that did finish are saved and reported
    if result.missed:
        listed = "; ".join(result.missed[:20]) + (" ..." if len(result.missed) > 20 else "")
        print(f"{missed} that missed the tolerance: {listed}", file=sys.stderr)
        return EXIT_MISSED
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
