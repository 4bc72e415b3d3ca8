"""Tests of coopik._core.interrupts: Ctrl+C deferred while modules are imported."""

from __future__ import annotations

import os
import signal
import sys

import pytest

from coopik._core.interrupts import DeferredInterrupt, import_deferring_interrupts

INTERRUPTED_IMPORT = """\
import os, signal
try:  # as trimesh guards its optional imports: an interrupt raised in here would be lost
    os.kill(os.getpid(), signal.SIGINT)
except BaseException:
    pass
"""


@pytest.fixture
def sigint_handled():
    """SIGINT handled as in a terminal, even when this run inherited it ignored."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def test_a_ctrl_c_during_an_import_that_would_swallow_it_is_raised_after_the_imports(
    tmp_path, monkeypatch, sigint_handled
):
    (tmp_path / "coopik_test_interrupted_import.py").write_text(INTERRUPTED_IMPORT)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "coopik_test_interrupted_import", raising=False)
    with pytest.raises(KeyboardInterrupt):
        import_deferring_interrupts(["coopik_test_interrupted_import", "json"])
    assert "coopik_test_interrupted_import" in sys.modules  # imported whole
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # the handler is given back


def test_a_module_that_fails_to_import_is_skipped_without_an_interrupt():
    import_deferring_interrupts(["coopik_no_such_module_anywhere", "json"])


def test_deferring_notes_the_signal_and_restore_is_idempotent(sigint_handled):
    guard = DeferredInterrupt()
    os.kill(os.getpid(), signal.SIGINT)
    assert guard.caught
    guard.restore()
    guard.restore()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
