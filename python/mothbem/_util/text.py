"""Text helpers for messages: lists of frame numbers, shortened."""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["frames_text"]


def frames_text(frames: Sequence[int], limit: int = 8) -> str:
    """``"3, 4, 5, ... (12 in all)"``: the first ``limit`` frame numbers of a list, for messages."""
    fr = list(frames)
    text = ", ".join(str(f) for f in fr[:limit])
    return text + (f", ... ({len(fr)} in all)" if len(fr) > limit else "")
