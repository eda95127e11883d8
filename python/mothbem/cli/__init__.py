"""The ``mothbem`` command line."""

from __future__ import annotations

from mothbem.cli.app import main

__all__ = ["main"]
