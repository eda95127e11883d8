"""Table S4-style tables of trim results (:class:`TrimTable`) and their CSV files.

The table type and its rows; :func:`~mothbem.equilibrium.trim_table` (in
:mod:`~mothbem.equilibrium.result`) makes one from results.
"""

from __future__ import annotations

import csv
import io
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from mothbem._util.files import atomic_write_text
from mothbem.equilibrium.bounds import ANGULAR

#: Table S4's rows: (quantity, unit in degrees mode, unit in SI mode).
TABLE_ROWS: tuple[tuple[str, str, str], ...] = (
    ("Fx_over_mg", "1", "1"),
    ("Fz_over_mg", "1", "1"),
    ("My_over_mgr2", "1", "1"),
    ("n", "Hz", "Hz"),
    ("chi_mean", "deg", "rad"),
    ("chi_pp", "deg", "rad"),
    ("beta_mean", "deg", "rad"),
    ("beta_pp", "deg", "rad"),
    ("beta_r", "deg", "rad"),
    ("phi_mean", "deg", "rad"),
    ("phi_pp", "deg", "rad"),
    ("alpha_mean", "deg", "rad"),
    ("alpha_pp", "deg", "rad"),
    ("theta_mean", "deg", "rad"),
    ("theta_pp", "deg", "rad"),
    ("k_L", "1", "1"),
    ("k_D", "1", "1"),
)


@dataclass(frozen=True)
class TrimTable:
    """A Table S4-style table: one row per quantity, one column per moth.

    Attributes
    ----------
    quantities : tuple of str
        Row names (:data:`TABLE_ROWS`).
    units : tuple of str
        Row units (``deg`` or ``rad`` for angles).
    columns : dict of str to list of float
        Per moth, the values in row order.
    trimmed : dict of str to bool
        Per moth, whether it trimmed (a non-trimming moth's column holds its best residuals).
    """

    quantities: tuple[str, ...]
    units: tuple[str, ...]
    columns: dict[str, list[float]]
    trimmed: dict[str, bool]

    def rows(self) -> list[dict[str, Any]]:
        """The table as a list of dicts ``{"quantity", "unit", <moth>: value, ...}``."""
        return [
            {"quantity": q, "unit": u, **{k: v[i] for k, v in self.columns.items()}}
            for i, (q, u) in enumerate(zip(self.quantities, self.units))
        ]

    def __getitem__(self, key: tuple[str, str]) -> float:
        """``table[quantity, moth]``."""
        q, m = key
        return self.columns[m][self.quantities.index(q)]

    def to_csv(self, path: str | os.PathLike[str], *, digits: int | None = None) -> Path:
        """Write the table as CSV in the layout of ``table_s4_trim_recorded_speed.csv``.

        The write is atomic (a temporary file in the same directory renamed into place). A moth
        that did not trim gets a ``trimmed`` row of 0 (the row is added whenever any column did
        not trim). ``digits`` rounds the values (default: full precision).
        """
        path = Path(path)
        buf = io.StringIO()
        wr = csv.writer(buf, lineterminator="\n")
        names = list(self.columns)
        wr.writerow(["quantity", "unit", *names])
        for i, (q, u) in enumerate(zip(self.quantities, self.units)):
            vals = [self.columns[m][i] for m in names]
            wr.writerow(
                [
                    q,
                    u,
                    *[(f"{v:.{digits}f}" if digits is not None else repr(float(v))) for v in vals],
                ]
            )
        if not all(self.trimmed.values()):
            wr.writerow(["trimmed", "1", *[int(self.trimmed[m]) for m in names]])
        atomic_write_text(path, buf.getvalue(), parents=True)
        return path

    def __repr__(self) -> str:
        names = list(self.columns)
        width = max(12, *(len(n) + 2 for n in names))
        lines = [f"{'quantity':<14}{'unit':<6}" + "".join(f"{n:>{width}}" for n in names)]
        for i, (q, u) in enumerate(zip(self.quantities, self.units)):
            lines.append(
                f"{q:<14}{u:<6}" + "".join(f"{self.columns[n][i]:>{width}.4f}" for n in names)
            )
        bad = [n for n in names if not self.trimmed[n]]
        if bad:
            lines.append(f"NOT TRIMMED (best residuals shown): {', '.join(bad)}")
        return "\n".join(lines)


def column(residuals: ArrayLike, params: Mapping[str, float], *, degrees: bool) -> list[float]:
    """One moth's column in :data:`TABLE_ROWS` order, from its residuals and parameters.

    ``F_z/(m g) = eps2 - 1`` (about -1 when trimmed); angles in degrees with ``degrees``.
    """
    e = np.asarray(residuals, dtype=float)
    vals = {"Fx_over_mg": e[0], "Fz_over_mg": e[1] - 1.0, "My_over_mgr2": e[2], **params}
    out = []
    for q, _, _ in TABLE_ROWS:
        v = float(vals[q])
        out.append(math.degrees(v) if degrees and q in ANGULAR else v)
    return out


def units(*, degrees: bool) -> tuple[str, ...]:
    """The units of :data:`TABLE_ROWS` (angles in ``deg`` or ``rad``)."""
    return tuple(u_deg if degrees else u_si for _, u_deg, u_si in TABLE_ROWS)


__all__ = ["TABLE_ROWS", "TrimTable", "column", "units"]
