"""The phases of a solve: which part of a solver produced a point's answer."""

__all__ = ["PHASES"]

# the local solver from x_prev, one of its restarts, or a global population search (the
# population algorithms' only phase)
PHASES: tuple[str, ...] = ("local", "restart", "global")
