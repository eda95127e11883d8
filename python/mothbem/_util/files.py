"""Writing files so that nothing is ever half-written: the one helper every writer uses."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write_text(path: str | os.PathLike[str], text: str, *, parents: bool = False) -> Path:
    """Write ``text`` (UTF-8, newlines as given) to a temporary file beside ``path``, then
    rename it over ``path``; on any failure the temporary file is removed and ``path`` is left
    as it was. ``parents`` creates missing parent folders first."""
    p = Path(path)
    directory = p.parent if str(p.parent) else Path(".")
    if parents:
        directory.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=f".{p.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes the file private; undo that
        os.replace(tmp, p)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    return p


__all__ = ["atomic_write_text"]
