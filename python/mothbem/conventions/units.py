"""Units: the length units understood in files and arguments, with their size in metres.

One table for every reader (landmark tracks, outlines, moth files, synthetic recordings) so that
a unit accepted in one place is accepted everywhere.
"""

from __future__ import annotations

from typing import Any

from mothbem.exceptions import InputError

__all__ = ["LENGTH_UNITS", "length_factor"]

#: Length units and their size in m (``um``, ``µm`` and ``μm`` are micrometres).
LENGTH_UNITS: dict[str, float] = {
    "m": 1.0,
    "cm": 1e-2,
    "mm": 1e-3,
    "um": 1e-6,
    "\u00b5m": 1e-6,
    "\u03bcm": 1e-6,
}


def length_factor(unit: Any, *, where: str = "unit") -> float:
    """Size of a length unit in m.

    Parameters
    ----------
    unit : str
        One of ``m``, ``cm``, ``mm``, ``um`` (or ``µm``).
    where : str
        What the unit belongs to (a parameter, or a file name), for the error message.

    Raises
    ------
    InputError
        If the unit is missing or unknown.
    """
    known = ", ".join(k for k in LENGTH_UNITS if k.isascii())
    if unit is None or (isinstance(unit, str) and not unit.strip()):
        raise InputError(f"{where}: the length unit is missing: give one of {known}")
    key = unit.strip() if isinstance(unit, str) else unit
    if not isinstance(key, str) or key not in LENGTH_UNITS:
        raise InputError(f"{where}: unknown length unit {unit!r}: use one of {known}")
    return LENGTH_UNITS[key]
