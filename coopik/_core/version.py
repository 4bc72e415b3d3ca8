"""The package's version (also in pyproject.toml; tests/test_packaging.py holds them equal)."""

__all__ = ["__version__"]

__version__ = "0.1.0"
