"""Derived data kept for an object without living on it: a robot stays as it was built.

Solvers and goals keep what is costly to rebuild and cheap to look up (kernel arrays, shrunk
boxes, collision models) per robot. Keeping it here, in a weak dictionary keyed by the robot,
rather than in the robot's ``__dict__``, leaves the robot unchanged by a solve and lets the data
go with the robot.
"""

from __future__ import annotations

import weakref
from typing import Any

__all__ = ["cache_for"]

_CACHES: weakref.WeakKeyDictionary[Any, dict[str, dict]] = weakref.WeakKeyDictionary()


def cache_for(owner: Any, name: str) -> dict:
    """The dict called ``name`` kept for ``owner`` while it lives (created empty on first use)."""
    return _CACHES.setdefault(owner, {}).setdefault(name, {})
