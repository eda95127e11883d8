"""The trim search for equilibrium: multi-start bounded search over kinematics and trim factors
(docs/model.md, section 9).

:func:`trim` (in :mod:`~mothbem.equilibrium.search`) runs the search; its solver settings are a
:class:`TrimOptions`. The parts, in the order a search uses them: :mod:`.bounds` (the unknowns
and their bounds), :mod:`.problem` (parameter vectors to residuals, batched), :mod:`.local` (one
local solve), :mod:`.multistart` (the driver), :mod:`.pick` (choosing the zero),
:mod:`.closest` (the closest-equilibrium refinement), :mod:`.result` (what it returns, its
diagnosis and provenance, and :func:`trim_table` of results) and :mod:`.table` (the
:class:`TrimTable` type).
"""

from __future__ import annotations

from mothbem.equilibrium.bounds import (
    ANGULAR,
    DEFAULT_BOX,
    DEFAULT_FIXED,
    DEFAULT_K_BOUNDS,
    PARAMETERS,
    default_bounds,
)
from mothbem.equilibrium.options import TrimOptions
from mothbem.equilibrium.result import (
    AT_BOUND,
    TrimResult,
    TrimRun,
    TrimSolution,
    to_csv,
    trim_provenance,
    trim_table,
)
from mothbem.equilibrium.search import trim
from mothbem.equilibrium.table import STATUS_ROWS, TABLE_ROWS, TrimTable

__all__ = [
    "PARAMETERS",
    "DEFAULT_FIXED",
    "DEFAULT_K_BOUNDS",
    "DEFAULT_BOX",
    "ANGULAR",
    "TrimOptions",
    "TrimSolution",
    "TrimRun",
    "TrimResult",
    "TABLE_ROWS",
    "STATUS_ROWS",
    "AT_BOUND",
    "TrimTable",
    "trim_table",
    "trim_provenance",
    "to_csv",
    "default_bounds",
    "trim",
]
