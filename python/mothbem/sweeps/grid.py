"""The cases of a sweep: a full grid of the values given per parameter, or a table of cases.

A sweep's cases are held as *columns*: a dict of parameter name to a numpy array, one entry a
case (float arrays; ``swap`` holds strings, the donor's parts joined by ``+``, ``""`` for
none). :func:`make_cases` builds them from a ``vary`` mapping (the full grid, the first name
varying slowest) or from a pandas DataFrame (one case a row).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from mothbem.configurations import PARTS
from mothbem.equilibrium.bounds import PARAMETERS
from mothbem.exceptions import InputError
from mothbem.model.aerodynamics import Aerodynamics

#: The aerodynamic coefficients a sweep may vary (:meth:`mothbem.Aerodynamics.coefficients`
#: names: ``C_L.sin_cos`` ... ``C_D.cos_w``, ``C_R``, ``added_mass.translational``,
#: ``added_mass.pitch``, ``rotational_drag``, ``wagner.scale``), each set on the sweep's
#: ``aerodynamics=`` option (default the SI's Manduca set).
COEFFICIENTS: tuple[str, ...] = Aerodynamics.coefficient_names(wagner=True)

#: What a sweep may vary: the fourteen trim unknowns (Hz, rad, dimensionless k), ``speed``
#: (the forward flight speed, m/s: the mean of ``u``, as
#: :meth:`~mothbem.Kinematics.with_forward_speed` sets it), ``wing_scale`` (an isometric change
#: of wing size: lengths times s, area times s^2), ``mass`` (total mass, kg, wing mass kept),
#: ``swap`` (parts taken from a donor moth) and the aerodynamic :data:`COEFFICIENTS`.
NAMES: tuple[str, ...] = (*PARAMETERS, "speed", "wing_scale", "mass", "swap", *COEFFICIENTS)

#: The most cases a sweep runs without an explicit ``chunk_size`` (a guard against a grid
#: that multiplies out far beyond what was meant).
MAX_CASES = 1_000_000

Columns = dict[str, np.ndarray]


def check_names(names: Any, what: str = "vary") -> None:
    """Raise :class:`InputError` for a name that is not in :data:`NAMES` (listing them).

    Raises
    ------
    InputError
        An unknown parameter name (the message lists the known ones).
    """
    unknown = [str(n) for n in names if n not in NAMES]
    if unknown:
        raise InputError(f"{what} has unknown parameter(s) {unknown}; known: {', '.join(NAMES)}")


def swap_label(value: Any, where: str = "swap") -> str:
    """A swap value (a part, a tuple of parts, ``"a+b"``, ``""``/None for none) as ``"a+b"``.

    Raises
    ------
    InputError
        A part not in :data:`mothbem.configurations.PARTS`.
    """
    if value is None or (isinstance(value, float) and math.isnan(value)):
        parts: tuple[str, ...] = ()
    elif isinstance(value, str):
        parts = tuple(p for p in value.split("+") if p) if value not in ("", "base") else ()
    else:
        try:
            parts = tuple(str(p) for p in value)
        except TypeError:
            raise InputError(f"{where}: expected a tuple of parts, got {value!r}") from None
    bad = [p for p in parts if p not in PARTS]
    if bad:
        raise InputError(f"{where}: unknown part(s) {bad}; parts: {', '.join(PARTS)}")
    return "+".join(parts)


def _values(name: str, values: Any) -> np.ndarray:
    if name == "swap":
        if isinstance(values, str):
            values = [values]  # one swap given bare: a single grid value
        vals = [swap_label(v, f"vary['swap'][{i}]") for i, v in enumerate(values)]
        return np.array(vals, dtype=object)
    try:
        arr = np.atleast_1d(np.asarray(values, dtype=float))
    except (TypeError, ValueError):
        raise InputError(f"vary[{name!r}] must be numbers, got {values!r:.80}") from None
    if arr.ndim != 1:
        raise InputError(f"vary[{name!r}] must be a 1-D sequence of values, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"vary[{name!r}] has non-finite values")
    return arr


def _from_frame(frame: Any) -> Columns:
    check_names(frame.columns, "cases")
    if len(frame) == 0:
        raise InputError("cases is an empty table: nothing to sweep")
    out: Columns = {}
    for name in frame.columns:
        if name == "swap":
            out[name] = np.array(
                [swap_label(v, f"cases['swap'][{i}]") for i, v in enumerate(frame[name])],
                dtype=object,
            )
        else:
            try:
                out[name] = np.asarray(frame[name], dtype=float)
            except (TypeError, ValueError):
                raise InputError(f"cases[{name!r}] must be numbers") from None
            if not np.all(np.isfinite(out[name])):
                raise InputError(f"cases[{name!r}] has non-finite values")
    return out


def make_cases(vary: Any, *, chunk_size: int | None = None) -> Columns:
    """The cases of ``vary``, as columns.

    Parameters
    ----------
    vary : mapping of str to sequence, or pandas.DataFrame
        Parameter name (:data:`NAMES`) to its values, taken as a full grid (the first name
        varies slowest); or a DataFrame with one case a row.
    chunk_size : int, optional
        Given explicitly, grids larger than :data:`MAX_CASES` are allowed.

    Returns
    -------
    dict of str to ndarray
        One array a parameter, all of the same length (the number of cases).

    Raises
    ------
    InputError
        An unknown name (the message lists the known ones), an empty grid or table, values
        that are not numbers (or parts for ``swap``), or more than :data:`MAX_CASES` cases
        without ``chunk_size``.
    """
    if hasattr(vary, "columns") and hasattr(vary, "iloc"):
        cols = _from_frame(vary)
        size = len(next(iter(cols.values())))
    else:
        if not isinstance(vary, Mapping):
            raise InputError(
                f"vary must be a mapping of name -> values or a DataFrame, got "
                f"{type(vary).__name__}"
            )
        if not vary:
            raise InputError("vary is empty: give at least one parameter and its values")
        check_names(vary)
        axes = {str(k): _values(str(k), v) for k, v in vary.items()}
        empty = [k for k, v in axes.items() if v.size == 0]
        if empty:
            raise InputError(f"vary: no values for {empty}: the grid is empty")
        size = math.prod(v.size for v in axes.values())
        if size > MAX_CASES and chunk_size is None:
            raise InputError(
                f"vary: the grid has {size:,} cases, more than {MAX_CASES:,}; give chunk_size "
                "to run it anyway (and a checkpoint folder)"
            )
        index = np.unravel_index(np.arange(size), tuple(v.size for v in axes.values()))
        cols = {k: v[index[j]] for j, (k, v) in enumerate(axes.items())}
    if size > MAX_CASES and chunk_size is None:
        raise InputError(
            f"cases: {size:,} cases, more than {MAX_CASES:,}; give chunk_size to run them anyway"
        )
    return cols


def n_cases(cols: Columns) -> int:
    """The number of cases in ``cols``."""
    return len(next(iter(cols.values()))) if cols else 0


def take(cols: Columns, sl: slice | np.ndarray) -> Columns:
    """The cases ``sl`` of ``cols``."""
    return {k: v[sl] for k, v in cols.items()}


__all__ = [
    "COEFFICIENTS",
    "MAX_CASES",
    "NAMES",
    "Columns",
    "check_names",
    "make_cases",
    "n_cases",
    "swap_label",
    "take",
]
