"""Tests of coopik._core.memory: the memory the system says is available, and sizes as text."""

from __future__ import annotations

import pytest

from coopik import paths
from coopik._core.memory import bytes_text


def test_available_memory_is_a_count_of_bytes_or_none():
    found = paths.available_memory()
    assert found is None or (isinstance(found, int) and found >= 0)


@pytest.mark.parametrize(
    "nbytes, text", [(512 * 2**20, "512 MiB"), (7.3 * 2**30, "7.3 GiB"), (1.2e6 * 2**40, "1.2e+06 TiB")]
)
def test_bytes_text_picks_the_unit(nbytes, text):
    assert bytes_text(nbytes) == text
