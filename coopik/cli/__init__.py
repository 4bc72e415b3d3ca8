"""The ``coopik`` command: thin commands over the library (:mod:`~coopik.cli.commands`)."""

from coopik.cli.commands import main

__all__ = ["main"]
