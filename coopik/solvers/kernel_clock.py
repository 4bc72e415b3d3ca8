"""A cycle counter that compiled code can read: per-point costs measured inside a compiled loop.

numba has no ``time.perf_counter`` in nopython mode (numba issue 4003), and ``numba.objmode``
costs microseconds a call, as much as a warm path point. :func:`cycles` is an ``@intrinsic``
reading the CPU's cycle counter through LLVM's ``llvm.readcyclecounter`` (``rdtsc`` on x86-64,
the virtual counter on arm64): a few nanoseconds a read, finer than the nanosecond clock, and
no call into a library, so a kernel that reads it is cached on disk like any other. Counts are
turned into seconds by a wall time measured around them (see
:func:`coopik.solvers.lm.track_local`), so the counter's rate never needs calibrating.
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

__all__ = ["cycles"]


@intrinsic
def cycles(typingctx):
    """The CPU's cycle counter, as an int64 (compiled code only; 0 where the CPU has none)."""

    def codegen(context, builder, signature, args):
        counter = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(ir.IntType(64), []), "llvm.readcyclecounter"
        )
        return builder.call(counter, [])

    return types.int64(), codegen
