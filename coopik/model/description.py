"""Robot descriptions: finding one (file, shipped model, example-robot-data), expanding xacro, building the Pinocchio model.

:func:`load_model_source` turns a model name or path into a checked URDF text
(:class:`ModelSource`, see :mod:`coopik.model.urdf_check`); :func:`build_model` parses it with
Pinocchio, turning urdfdom's complaints on stderr into one :class:`~coopik.exceptions.ModelError`.
"""

from __future__ import annotations

import importlib.metadata
import os
import sys
import tempfile
import threading
from collections.abc import Mapping, Sequence
from pathlib import Path

import pinocchio as pin

from coopik.exceptions import ModelError
from coopik.model.shipped import shipped_model, shipped_path
from coopik.model.urdf_check import check_urdf

__all__ = [
    "ModelSource",
    "load_model_source",
    "build_model",
    "expand_xacro",
    "example_robot_data_dir",
    "example_robot_data_files",
    "example_robot_data_names",
]


def example_robot_data_dir() -> Path:
    """The ``robots`` folder of the installed example-robot-data wheel (data only, no loader)."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        raise ModelError("example-robot-data is not installed (pip install example-robot-data)") from None
    path = Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))
    if not path.is_dir():
        raise ModelError(f"example-robot-data is installed but its robots folder is missing: {path}")
    return path


def example_robot_data_files() -> dict[str, Path]:
    """``name -> URDF file`` of every example-robot-data robot."""
    root = example_robot_data_dir()
    files: dict[str, Path] = {}
    for pattern in ("*/robots/*.urdf", "*/urdf/*.urdf"):
        for f in sorted(root.glob(pattern)):
            files.setdefault(f.stem, f)
    return files


def example_robot_data_names() -> list[str]:
    """Names accepted by :meth:`CooperativeRobot.from_example_robot_data` (URDF file stems)."""
    return sorted(example_robot_data_files())


class ModelSource:
    """A robot description expanded to URDF text, with where to find its meshes."""

    def __init__(self, xml: str, origin: str, package_dirs: Sequence[str]):
        self.xml = xml  # the URDF text
        self.origin = origin  # the file (or example-robot-data name) it came from
        self.package_dirs = [str(p) for p in package_dirs]  # folders holding package:// roots


class _Arguments(dict):
    """xacro's argument table, remembering the names the file declares or reads.

    xacro asks ``name not in args`` at every ``<xacro:arg>`` it processes (included files too)
    and looks ``args[name]`` up for ``$(arg name)`` and ``xacro.arg(name)``.
    """

    def __init__(self, given: Mapping[str, str]):
        super().__init__(given)
        self.known: set[str] = set()

    def __contains__(self, name):
        self.known.add(name)
        return super().__contains__(name)

    def __getitem__(self, name):
        self.known.add(name)
        return super().__getitem__(name)


_XACRO = threading.Lock()  # threads building robots at once (a Dask worker's) share xacro's globals


def _interrupted(err: BaseException) -> bool:
    """Whether a KeyboardInterrupt is among the exceptions ``err`` was raised from or while handling."""
    seen: set[int] = set()
    while err is not None and id(err) not in seen:
        if isinstance(err, KeyboardInterrupt):
            return True
        seen.add(id(err))
        err = err.__cause__ or err.__context__  # type: ignore[assignment]
    return False


def expand_xacro(path: Path, xacro_args: Mapping[str, str]) -> str:
    """The URDF text of ``path``: a ``.xacro`` file expanded (xacro's Python API), any other read.

    Raises:
        ModelError: xacro fails, or is given an argument the file does not declare, or
            arguments are given for a file that is no ``.xacro``.
    """
    if path.suffix != ".xacro":
        if xacro_args:
            raise ModelError(f"{path}: xacro_args given, but the file is not a .xacro file")
        return path.read_text()
    import xacro

    given = _Arguments({str(k): str(v) for k, v in xacro_args.items()})
    try:
        with _XACRO:  # xacro keeps a file's arguments in module globals: one expansion at a time
            doc = xacro.process_file(str(path), mappings=given)
    except Exception as err:  # xacro raises XacroException, XML and substitution errors alike
        if _interrupted(err):
            # Ctrl+C inside xacro's lazy import of its substitution module turns, in its own
            # handler, into an UnboundLocalError: it is still the user's Ctrl+C, not a bad file
            raise KeyboardInterrupt from None
        raise ModelError(f"{path}: xacro could not expand the file: {' '.join(str(err).split())}") from None
    unknown = [name for name in xacro_args if str(name) not in given.known]
    if unknown:
        what = "argument" if len(unknown) == 1 else "arguments"
        declared = f"declares: {', '.join(sorted(given.known))}" if given.known else "declares none"
        raise ModelError(
            f"{path}: unknown xacro {what} {', '.join(repr(str(n)) for n in unknown)}; the file {declared}"
        )
    return doc.toprettyxml(indent="  ")


def load_model_source(
    model: str | Path,
    xacro_args: Mapping[str, str] | None = None,
    package_dirs: Sequence[str | Path] = (),
    *,
    end_effectors: Sequence[str] | None = None,
    bounds: Mapping[str, Sequence[float]] | Sequence[str] = (),
) -> ModelSource:
    """Expand and validate a robot description.

    The URDF spec makes ``lower``/``upper`` of a ``<limit>`` optional: a joint without them loads
    (a warning names it) as long as it is off the chains to ``end_effectors`` (it will be locked);
    on a chain it is a :class:`BoundsError` naming it, unless ``bounds`` gives its range.

    Args:
        model: a ``.urdf``/``.xacro`` path, the name of an example-robot-data robot, or a model
            shipped with coopik (:data:`coopik.model.shipped.SHIPPED`, e.g. ``"youbots"``).
        xacro_args: xacro arguments (``name: value``); each must be one the file declares.
        package_dirs: folders in which ``package://`` URIs are looked up.
        end_effectors: the end-effector frames, if known, to check the joints of their chains.
        bounds: the joints (names, or a ``name -> (lower, upper)`` mapping) given bounds.

    Raises:
        ModelError: the file is missing, not well-formed XML, xacro fails or is given an
            argument the file does not declare, or the URDF is invalid.
        BoundsError: a joint on an end-effector chain without position limits.
    """
    path = shipped_path(str(model)) if shipped_model(str(model)) else Path(model)
    dirs = [str(p) for p in package_dirs]
    if path.is_file():
        xml = expand_xacro(path, xacro_args or {})
        origin = str(path)
        dirs = dirs + [str(path.resolve().parent)]
    elif path.suffix in (".urdf", ".xacro") or len(path.parts) > 1:
        raise ModelError(f"robot description not found: {path} (no such file)")
    else:
        files = example_robot_data_files()
        if str(model) not in files:
            raise ModelError(
                f"'{model}' is neither a file nor an example-robot-data robot; known robots: {', '.join(sorted(files))}"
            )
        xml = files[str(model)].read_text()
        origin = f"example-robot-data:{model}"
        # its URDFs use both package://<robot>_description/... and package://example-robot-data/...
        robots = example_robot_data_dir()
        dirs = dirs + [str(robots), str(robots.parent.parent)]
    if isinstance(end_effectors, str):
        end_effectors = [end_effectors]
    check_urdf(xml, origin, end_effectors, [str(name) for name in bounds])
    return ModelSource(xml, origin, dirs)


def build_model(source: ModelSource) -> pin.Model:
    """Pinocchio's model of ``source``.

    Raises:
        ModelError: Pinocchio refuses the URDF (urdfdom's first reason in the message).
    """
    # urdfdom, Pinocchio's parser, prints its reasons on file descriptor 2: keep them for the
    # message (and pass them on if the model builds after all)
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as chatter:
        os.dup2(chatter.fileno(), 2)
        try:
            model = pin.buildModelFromXML(source.xml)
            err = None
        except Exception as caught:
            model, err = None, caught
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        chatter.seek(0)
        said = chatter.read().decode("utf-8", "replace")
    if model is not None:
        if said:
            sys.stderr.write(said)
        return model
    reasons = [line.split(":", 1)[1].strip() for line in said.splitlines() if line.strip().startswith("Error:")]
    why = f"{reasons[0]} ({err})" if reasons else str(err)
    raise ModelError(f"{source.origin}: Pinocchio could not build a model: {' '.join(why.split())}") from None
