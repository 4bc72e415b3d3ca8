"""How a run's per-point times were measured: a timer around each point, or one call's time shared out.

The plots and ``coopik track``'s summary label the same figure; the summary prints on a core
install, so this sits outside :mod:`coopik.report` (which needs matplotlib).
"""

__all__ = ["SHARED_TIME_ALGORITHMS", "time_note"]

#: Algorithms whose per-point ``time`` is each point's share of a compiled call: their loop solves
#: a chunk of points per call and counts each point's CPU cycles, and the call's wall time is
#: shared out over its points by those counts (coopik.solvers.kernel_clock).
SHARED_TIME_ALGORITHMS = ("lm", "hybrid")


def time_note(algorithm: str) -> str:
    """How a run's per-point ``time`` was measured when it is not a timer around each point; ``""`` when it is."""
    if algorithm in SHARED_TIME_ALGORITHMS:
        return "each point's cycles in the compiled loop, scaled to its call's wall time"
    return ""
