"""The package version, defined once (pyproject.toml holds the same number; a test checks)."""

__version__ = "0.1.0"

__all__ = ["__version__"]
