"""The trim search for equilibrium: multi-start bounded search over kinematics and trim factors
(docs/model.md, section 9)."""

from __future__ import annotations

from mothbem.equilibrium.search import (
    ANGULAR,
    DEFAULT_BOX,
    DEFAULT_FIXED,
    DEFAULT_K_BOUNDS,
    PARAMETERS,
    TABLE_ROWS,
    TrimResult,
    TrimRun,
    TrimSolution,
    TrimTable,
    default_bounds,
    to_csv,
    trim,
    trim_table,
)

__all__ = [
    "PARAMETERS",
    "DEFAULT_FIXED",
    "DEFAULT_K_BOUNDS",
    "DEFAULT_BOX",
    "ANGULAR",
    "TrimSolution",
    "TrimRun",
    "TrimResult",
    "TABLE_ROWS",
    "TrimTable",
    "trim_table",
    "to_csv",
    "default_bounds",
    "trim",
]
