"""A registry of named entries: the one pattern behind coopik's registries of algorithms.

Entries are kept in registration order, so ``names()`` lists them as the registering code
chose (e.g. the paper's method first). An unknown name is a :class:`SettingsError` naming
the field and listing the valid names; a name registered twice is a programming error.

>>> from types import SimpleNamespace
>>> colours = Registry("colour", field="colour")
>>> red = colours.register(SimpleNamespace(name="red"))
>>> colours.names(), colours.get("red") is red, "blue" in colours
(['red'], True, False)
"""

from __future__ import annotations

from typing import Generic, TypeVar

from coopik.exceptions import SettingsError

__all__ = ["Registry"]

T = TypeVar("T")


class Registry(Generic[T]):
    """Entries of type ``T`` by name, in registration order.

    Args:
        kind: what an entry is, for the duplicate-name error (e.g. ``"optimizer"``).
        field: the setting that names an entry (e.g. ``"algorithm"``); the unknown-name
            error says ``unknown <field> '<name>'`` and carries it as its ``field``.
    """

    def __init__(self, kind: str, field: str = "algorithm") -> None:
        self.kind = kind
        self.field = field
        self._entries: dict[str, T] = {}

    def register(self, entry: T, name: str | None = None) -> T:
        """Add ``entry`` under ``name`` and return it.

        Args:
            entry: the object to register.
            name: its name; by default ``entry.name``.

        Returns:
            ``entry``, so that ``register`` can wrap a definition.

        Raises:
            ValueError: the name is registered already.
        """
        key = entry.name if name is None else name  # type: ignore[attr-defined]
        if key in self._entries:
            raise ValueError(f"{self.kind} '{key}' is registered already")
        self._entries[key] = entry
        return entry

    def get(self, name: str) -> T:
        """The entry called ``name``.

        Args:
            name: a name from :meth:`names`.

        Raises:
            SettingsError: an unknown name; ``field`` is this registry's field and
                ``choices`` the valid names, which the message lists too.
        """
        try:
            return self._entries[name]
        except (KeyError, TypeError):
            choices = self.names()
            raise SettingsError(
                f"unknown {self.field} '{name}'; choose one of {', '.join(choices)}", field=self.field, choices=choices
            ) from None

    def names(self) -> list[str]:
        """The registered names, in registration order."""
        return list(self._entries)

    def __contains__(self, name: object) -> bool:
        try:
            return name in self._entries
        except TypeError:  # an unhashable "name" is no name
            return False

    def __len__(self) -> int:
        return len(self._entries)
