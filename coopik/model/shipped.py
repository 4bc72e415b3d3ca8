"""The robot models shipped with coopik: name -> xacro file under ``urdf/`` and default end-effectors.

A shipped name is accepted wherever a model is (``CooperativeRobot.load("youbots", ...)``,
``model: youbots`` in a task file, a team member's ``model: youbot``, ``coopik info``) and
wins over a file or an example-robot-data robot of the same name.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, NamedTuple

if TYPE_CHECKING:
    from coopik.model.robot import CooperativeRobot

__all__ = [
    "ShippedModel",
    "SHIPPED",
    "DEFAULT_MODEL",
    "shipped_model",
    "shipped_path",
    "shipped_name",
    "shipped_srdf",
    "YOUBOT_END_EFFECTORS",
    "youbots_xacro_path",
    "youbot_xacro_path",
]


class ShippedModel(NamedTuple):
    """One description shipped in ``urdf/`` (installed as the package ``coopik.urdf``)."""

    file: str  # the xacro file's name under urdf/
    end_effectors: tuple[str, ...]  # the frames used when none are given, master first
    summary: str  # one line for listings
    srdf: str | None = None  # an SRDF file under urdf/ whose <disable_collisions> pairs are never checked


SHIPPED: dict[str, ShippedModel] = {
    "youbots": ShippedModel(
        "coop_youbots.urdf.xacro",
        ("mm1_tool", "mm2_tool"),
        "the paper's two KUKA youBots, mm1_ the master",
        "coop_youbots.srdf",
    ),
    "youbot": ShippedModel("youbot_single.urdf.xacro", ("tool",), "one KUKA youBot, the team member of task files"),
}
DEFAULT_MODEL = "youbots"  # what `coopik info` describes without a model


def shipped_model(name: object) -> ShippedModel | None:
    """The shipped model called ``name``, or None for any other name or path."""
    return SHIPPED.get(name) if isinstance(name, str) else None


def shipped_name(model: str) -> str:
    """``model`` as a shipped model's name when it is one or the path of one's file, else unchanged.

    A run saved with the path of a shipped description and one naming it hold the same robot
    (runs of coopik before the shipped names were recorded saved the path).
    """
    if model in SHIPPED:
        return model
    try:
        path = Path(model).resolve()
    except (OSError, RuntimeError, ValueError):
        return model
    for name in SHIPPED:
        if path == shipped_path(name).resolve():
            return name
    return model


def shipped_path(name: str, file: str | None = None) -> Path:
    """Path of the xacro file of the shipped model ``name`` (a key of :data:`SHIPPED`), or of its ``file``."""
    import importlib.resources  # here: `coopik --help` should not pay for it

    file = SHIPPED[name].file if file is None else file
    try:
        return Path(str(importlib.resources.files("coopik.urdf") / file))
    except ModuleNotFoundError:
        # a source checkout imported without installing: urdf/ sits beside the package
        return Path(__file__).resolve().parents[2] / "urdf" / file


def shipped_srdf(robot: CooperativeRobot) -> Path | None:
    """The SRDF shipped with ``robot``'s model (its disabled collision pairs), or None."""
    model = (getattr(robot, "spec", None) or {}).get("model")
    name = shipped_name(model) if isinstance(model, str) else None
    shipped = shipped_model(name)
    if shipped is None or shipped.srdf is None:
        return None
    return shipped_path(name, shipped.srdf)  # type: ignore[arg-type]  # a shipped model has a name


YOUBOT_END_EFFECTORS = SHIPPED["youbots"].end_effectors


def youbots_xacro_path() -> Path:
    """Path of the paper's two-youBot description shipped with coopik."""
    return shipped_path("youbots")


def youbot_xacro_path() -> Path:
    """The project's single youBot (``urdf/youbot_single.urdf.xacro``)."""
    return shipped_path("youbot")
