"""Private helpers: argument validation, atomic writes and staged output folders, text."""

from __future__ import annotations

__all__ = []
