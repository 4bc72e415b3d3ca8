"""The cooperative IK problem: its settings and the objectives the population algorithms minimise."""

from coopik.problem.paper_objective import (
    PAPER_TOLERANCE,
    CooperativeIKProblem,
    CooperativeKernel,
    ProblemSettings,
    evaluate_population,
    relative_array,
)

__all__ = [
    "PAPER_TOLERANCE",
    "CooperativeIKProblem",
    "CooperativeKernel",
    "ProblemSettings",
    "evaluate_population",
    "relative_array",
]
