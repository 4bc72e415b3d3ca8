"""The pydantic building blocks of task-file specs: strict numbers, pairs, point counts, closed sections.

Path types declare their ``task.path`` schema with these, and :mod:`coopik.task` builds the rest
of a task file's sections from them, so that every section reads numbers the same way.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field, Strict, StrictInt

from coopik.paths.sampling import MAX_POINTS

__all__ = ["Spec", "Real", "PositiveReal", "Vec3", "Pair", "Count"]

# Strict: a quoted "0.35" or a `true` is a typo in a task file, not a number.
Real = Annotated[float, Strict()]
PositiveReal = Annotated[float, Strict(), Field(gt=0.0)]
Vec3 = Annotated[list[Real], Field(min_length=3, max_length=3)]
Pair = Annotated[list[Real], Field(min_length=2, max_length=2)]
Count = Annotated[StrictInt, Field(ge=2, le=MAX_POINTS)]  # the cap: before numpy is asked for memory


class Spec(BaseModel):
    """A section of a task file: unknown keys and non-finite numbers are refused."""

    # Forbidding unknown keys makes a misspelt key fail loudly instead of being ignored.
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False)
