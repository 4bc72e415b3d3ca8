"""The memory still available to allocate, and byte counts as text, for size checks before allocating.

Paths, populations and tracked runs compare their estimated size with :func:`available_memory`
so that an absurd size is refused with a message instead of ending in a ``MemoryError``.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["available_memory", "bytes_text"]


def available_memory() -> int | None:
    """Bytes of memory the system says are still available to allocate, or None if it does not say.

    Linux: ``MemAvailable`` of ``/proc/meminfo``, and no more than the room left under the
    cgroup's ``memory.max`` (a container's limit). Elsewhere ``SC_AVPHYS_PAGES`` where it exists.
    Size checks (paths, populations, runs) compare their estimates with it; None skips them.
    """
    found = None
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    found = int(line.split()[1]) * 1024
                    break
    except (OSError, ValueError, IndexError):
        pass
    if found is None:
        try:
            found = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
        except (AttributeError, ValueError, OSError):
            pass
    try:
        limit = Path("/sys/fs/cgroup/memory.max").read_text().strip()
        if limit != "max":
            room = int(limit) - int(Path("/sys/fs/cgroup/memory.current").read_text())
            found = room if found is None else min(found, room)
    except (OSError, ValueError):
        pass
    return None if found is None else max(int(found), 0)


def bytes_text(nbytes: float) -> str:
    """A byte count for messages: ``512 MiB``, ``7.3 GiB``, ``1.2e+06 TiB``."""
    for unit, size in (("TiB", 2**40), ("GiB", 2**30)):
        if nbytes >= size:
            return f"{nbytes / size:.3g} {unit}"
    return f"{nbytes / 2**20:.3g} MiB"
