"""Outline CSV files: ``x, y`` rows with ``# unit:``, ``# hinge:``, ``# tip:`` and ``# name:``
declarations (read by :meth:`mothbem.geometry.Outline.from_csv`, written by
:func:`write_outline_csv`).

An outline's own file format lives beside it in :mod:`mothbem.geometry` (as its JSON form does,
:meth:`~mothbem.geometry.Outline.from_json`), so that an outline reads itself without the
geometry importing :mod:`mothbem.io`: the moth files of :mod:`mothbem.io.moth_file` use these
readers and build geometry objects, one direction only.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from mothbem._util.files import atomic_write_text, read_text
from mothbem.exceptions import FileFormatError

if TYPE_CHECKING:
    from mothbem.geometry.outline import Outline

Array = NDArray[np.float64]


def parse_outline_csv(path: Path) -> tuple[Array, dict[str, str]]:
    """Rows x, y of an outline CSV (see :meth:`Outline.from_csv`) and its declarations.

    The declarations are the ``# key: value`` comments (``unit``, ``hinge``, ``tip``, ``name``),
    with ``unit`` also taken from a unit column.

    Raises
    ------
    FileFormatError
        The file cannot be read, is not UTF-8, or a line is not ``x, y[, unit]`` (the message
        names the file and the line), or its units disagree.
    """
    where = str(path)
    text = read_text(path, "outline")
    declared: dict[str, str] = {}
    rows: list[tuple[float, float]] = []
    col_units: set[str] = set()
    header_seen = False
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            key, sep, value = line.lstrip("#").partition(":")
            key = key.strip().lower()
            if sep and key in ("unit", "units", "hinge", "tip", "name"):
                declared["unit" if key == "units" else key] = value.strip()
            continue
        cells = _split_row(line)
        try:
            x, y = float(cells[0]), float(cells[1])
        except (ValueError, IndexError):
            if not rows and not header_seen and not any(_is_number(c) for c in cells):
                header_seen = True  # a header row: x, y[, unit]
                continue
            raise FileFormatError(
                f"{where}: line {lineno}: expected x, y numbers, got {raw.strip()!r}"
            ) from None
        if len(cells) > 3 or (len(cells) == 3 and not cells[2]):
            raise FileFormatError(
                f"{where}: line {lineno}: expected x, y[, unit], got {raw.strip()!r}"
            )
        if len(cells) == 3:
            col_units.add(cells[2])
        rows.append((x, y))
    if len(col_units) > 1:
        raise FileFormatError(f"{where}: the unit column mixes units {sorted(col_units)}")
    if col_units:
        col = col_units.pop()
        if declared.get("unit", col) != col:
            raise FileFormatError(
                f"{where}: the unit comment says {declared['unit']!r} but the unit column {col!r}"
            )
        declared["unit"] = col
    return np.array(rows, dtype=float).reshape(-1, 2), declared


def write_outline_csv(
    outline: Outline, path: str | os.PathLike[str], *, comment: str | None = None
) -> Path:
    """Write an outline as the CSV :meth:`Outline.from_csv` reads: ``x,y`` rows in mm with its
    ``# unit``, ``# hinge``, ``# tip`` and ``# name`` declarations (17 significant digits, so
    it reads back to the same numbers); written atomically."""
    lines = [f"# {comment}"] if comment else []
    mm = 1e3
    lines += [
        "# unit: mm",
        f"# name: {outline.name or Path(path).stem}",
        f"# hinge: {float(outline.hinge[0]) * mm!r}, {float(outline.hinge[1]) * mm!r}",
        f"# tip: {float(outline.tip[0]) * mm!r}, {float(outline.tip[1]) * mm!r}",
        "x,y",
    ]
    lines += [f"{float(x) * mm!r},{float(y) * mm!r}" for x, y in outline.xy]
    return atomic_write_text(path, "\n".join(lines) + "\n")


def declared_point(declared: dict[str, str], key: str, where: str) -> list[float]:
    if key not in declared:
        raise FileFormatError(
            f"{where}: the {key} landmark is missing: pass {key}=(x, y) or declare "
            f"it in the file ('# {key}: x, y')"
        )
    try:
        point = [float(v) for v in _split_row(declared[key])]
    except ValueError:
        point = []
    if len(point) != 2:
        raise FileFormatError(
            f"{where}: '# {key}:' must be two numbers x, y, got {declared[key]!r}"
        )
    return point


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _split_row(line: str) -> list[str]:
    for sep in (",", ";", "\t"):
        if sep in line:
            return [c.strip() for c in line.split(sep)]
    return line.split()


__all__ = ["declared_point", "parse_outline_csv", "write_outline_csv"]
