"""Writing files so that nothing is ever half-written: one atomic writer for files, one staging
helper for folders, and the CSV and JSON conversions every table shares."""

from __future__ import annotations

import csv
import io
import math
import os
import shutil
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from mothbem.exceptions import FileFormatError, InputError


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


def read_text(path: str | os.PathLike[str], what: str) -> str:
    """The text of a UTF-8 file (a byte-order mark is accepted and dropped).

    Parameters
    ----------
    path : path-like
        The file.
    what : str
        What the file should be ("moth file", "outline"), for the messages.

    Raises
    ------
    FileFormatError
        The file cannot be read (``PATH: cannot read WHAT: reason``), or is not UTF-8 text
        (binary, UTF-16: ``not a UTF-8 text file: PATH``).
    """
    p = Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise FileFormatError(f"{p}: cannot read {what}: no such file") from None
    except IsADirectoryError:
        raise FileFormatError(f"{p}: cannot read {what}: it is a folder") from None
    except OSError as exc:
        raise FileFormatError(f"{p}: cannot read {what}: {exc.strerror or exc}") from None
    if raw.startswith((b"\xff\xfe", b"\xfe\xff")) or b"\x00" in raw:
        raise FileFormatError(f"not a UTF-8 text file: {p} (expected a {what})")
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise FileFormatError(
            f"not a UTF-8 text file: {p} (expected a {what}; byte {exc.start} is not UTF-8)"
        ) from None


def check_writable(path: Path) -> None:
    """Raise :class:`InputError` unless a file can be written at ``path`` (before any work)."""
    parent = path.resolve().parent
    if not parent.is_dir():
        raise InputError(f"{path}: cannot write: folder {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise InputError(f"{path}: cannot write: folder {parent} is not writable")
    if path.is_dir():
        raise InputError(f"{path}: cannot write: it is a folder")


def check_folder_target(target: Path) -> Path:
    """Raise :class:`InputError` unless ``target`` can be made or filled as a folder; returns
    its parent."""
    parent = target.resolve().parent
    if not parent.is_dir():
        raise InputError(f"{target}: cannot write: folder {parent} does not exist")
    if target.exists() and not target.is_dir():
        raise InputError(f"{target}: cannot write: it exists and is not a folder")
    if not os.access(parent, os.W_OK) or (target.is_dir() and not os.access(target, os.W_OK)):
        raise InputError(f"{target}: cannot write: not writable")
    return parent


@contextmanager
def staged_dir(target: Path) -> Iterator[Path]:
    """Write a folder's files into a temporary sibling, then move them in only on success.

    On any exception (an interrupt included) the stage is removed and ``target`` is left as it
    was.
    """
    target = Path(target)
    parent = check_folder_target(target)
    stage = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=parent))
    try:
        yield stage
        target.mkdir(exist_ok=True)
        for item in sorted(stage.iterdir()):
            dest = target / item.name
            if dest.is_dir():
                shutil.rmtree(dest)
            os.replace(item, dest)
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def jsonable(x: Any) -> Any:
    """``x`` with numpy arrays and scalars turned into lists and Python numbers, non-finite
    floats into None (JSON has no NaN)."""
    if isinstance(x, Mapping):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    if isinstance(x, (np.floating, float)):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def rows_csv_text(rows: Sequence[Mapping[str, Any]]) -> str:
    """Rows of dicts as CSV text: the union of their keys as columns, in order of appearance;
    None and non-finite numbers as empty cells."""
    cols: list[str] = []
    for r in rows:
        cols += [k for k in r if k not in cols]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=cols, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if v is None else v) for k, v in jsonable(r).items()})
    return buf.getvalue()


def write_rows_csv(path: Path, rows: Sequence[Mapping[str, Any]], *, header: str = "") -> None:
    """Write rows of dicts as one CSV file, atomically (see :func:`rows_csv_text`), after the
    ``header`` text (``#`` comment lines: a provenance record's ``csv_header()``)."""
    check_writable(path)
    atomic_write_text(path, header + rows_csv_text(rows))


__all__ = [
    "atomic_write_text",
    "read_text",
    "check_folder_target",
    "check_writable",
    "jsonable",
    "rows_csv_text",
    "staged_dir",
    "write_rows_csv",
]
