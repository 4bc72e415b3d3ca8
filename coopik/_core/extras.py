"""Optional dependencies: import a package of an extra, or say which extra installs it."""

from __future__ import annotations

import importlib
from types import ModuleType

from coopik.exceptions import MissingExtraError

__all__ = ["require"]


def require(module: str, extra: str, purpose: str) -> ModuleType:
    """Import ``module`` (dotted), which the extra ``extra`` of coopik installs.

    Args:
        module: the module to import, e.g. ``"matplotlib.figure"``.
        extra: the extra that declares its package, e.g. ``"report"``.
        purpose: what needs it, for the message (``"plots"``).

    Raises:
        MissingExtraError: the module's top-level package is not installed; the message names
            the ``pip install "coopik[<extra>]"`` command. A module that is installed but fails
            to import raises its own error.
    """
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as err:
        top = module.partition(".")[0]
        if err.name != top:
            raise
        raise MissingExtraError(
            f'{purpose} need {top}, which is not installed: pip install "coopik[{extra}]"', package=top, extra=extra
        ) from None
