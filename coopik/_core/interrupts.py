"""Ctrl+C deferred while modules are imported, so that no import is cut in half.

A KeyboardInterrupt raised inside an import can be swallowed by the module being imported
(trimesh wraps its optional imports in ``except BaseException``) or leave a half-imported
module behind, so while imports run the signal is only noted, and acted on once they are done.
"""

from __future__ import annotations

import importlib
import signal
import threading
from collections.abc import Iterable

__all__ = ["DeferredInterrupt", "import_deferring_interrupts"]


class DeferredInterrupt:
    """While active, Ctrl+C (SIGINT) only sets :attr:`caught`; :meth:`restore` puts the previous handler back.

    Only the main thread can set signal handlers, and a SIGINT ignored by the parent (a
    background job) stays ignored; otherwise this does nothing.
    """

    def __init__(self):
        """Start deferring Ctrl+C (where this thread may)."""
        self.caught = False
        self._previous = None
        try:
            if (
                threading.current_thread() is threading.main_thread()
                and signal.getsignal(signal.SIGINT) is not signal.SIG_IGN
            ):
                self._previous = signal.signal(signal.SIGINT, self._note)
        except (ValueError, OSError):  # no signals here: nothing to defer
            self._previous = None

    def _note(self, signum, frame) -> None:
        self.caught = True

    def restore(self) -> None:
        """Put the previous handler back (idempotent); from then on Ctrl+C raises KeyboardInterrupt."""
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)
            self._previous = None


def import_deferring_interrupts(names: Iterable[str]) -> None:
    """Import each module of ``names`` with Ctrl+C deferred; a Ctrl+C meanwhile raises KeyboardInterrupt after.

    A module that fails to import is skipped: whatever uses it reports the failure.
    """
    guard = DeferredInterrupt()
    try:
        for name in names:
            try:
                importlib.import_module(name)
            except Exception:  # noqa: BLE001  (reported, with its own message, where it is used)
                pass
    finally:
        guard.restore()
    if guard.caught:
        raise KeyboardInterrupt
