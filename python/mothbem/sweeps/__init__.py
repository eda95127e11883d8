"""Sweeps: many cases of one moth and kinematics, evaluated, trimmed or analysed for their
stability, locally or on Dask.

:func:`sweep` (in :mod:`~mothbem.sweeps.run`) is the entry point. The parts:
:mod:`.grid` (the cases: a full grid or a table), :mod:`.cases` (a case applied to the moth
and kinematics), :mod:`.chunks` (the work of one chunk, and the output columns),
:mod:`.stability` (the stability task's cases and columns), :mod:`.checkpoint` (the
checkpoint folder, Parquet files) and :mod:`.distributed` (Dask).
"""

from __future__ import annotations

from mothbem.sweeps.checkpoint import read_provenance
from mothbem.sweeps.chunks import EVALUATE_OUTPUTS, STATUSES, TASKS, TRIM_OUTPUTS, output_columns
from mothbem.sweeps.distributed import ClusterError
from mothbem.sweeps.grid import MAX_CASES, NAMES, make_cases
from mothbem.sweeps.run import SweepInterrupted, sweep
from mothbem.sweeps.stability import MAX_MODES, STABILITY_OUTPUTS

__all__ = [
    "NAMES",
    "MAX_CASES",
    "TASKS",
    "STATUSES",
    "EVALUATE_OUTPUTS",
    "TRIM_OUTPUTS",
    "STABILITY_OUTPUTS",
    "MAX_MODES",
    "ClusterError",
    "SweepInterrupted",
    "make_cases",
    "output_columns",
    "read_provenance",
    "sweep",
]
