"""Where numba caches coopik's compiled kernels.

numba invalidates a cached function only when the function's own file changes, but coopik's
compiled drivers call kernels from other files (the objective, the FK). So the cache lives in
a folder named after a hash of every source file that holds kernels: any edit to them starts a
new cache, and a stale kernel can never be loaded. ``NUMBA_CACHE_DIR``, if set, is respected.

Importing this module configures numba (:func:`configure`), so a kernel package imports it
before it defines any kernel.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

__all__ = ["configure"]


# the files that hold compiled kernels, and registry.py, through which the compiled loop finds
# an algorithm's functions while it compiles (an edit anywhere else keeps the cache)
_KERNEL_SOURCES = (
    "model/kinematics/*.py",
    "problem/*.py",
    "optimizers/*.py",
    "solvers/*.py",
    "_core/registry.py",
    "model/collision/*.py",
)


def _fingerprint(package: Path) -> str:
    digest = hashlib.sha256()
    for path in sorted(p for pattern in _KERNEL_SOURCES for p in package.glob(pattern)):
        digest.update(str(path.relative_to(package)).encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


_configured = False


def configure() -> None:
    """Point numba's cache at a folder keyed by coopik's sources (before any kernel is defined; once)."""
    global _configured
    if _configured or os.environ.get("NUMBA_CACHE_DIR"):
        return
    _configured = True
    package = Path(__file__).resolve().parents[1]
    base = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "coopik" / "numba"
    folder = base / _fingerprint(package)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        folder = Path(tempfile.gettempdir()) / "coopik-numba" / folder.name
        folder.mkdir(parents=True, exist_ok=True)
    import numba

    numba.config.CACHE_DIR = str(folder)  # type: ignore[attr-defined]  # numba.config makes its options at run time


configure()
