"""Sensitivity of the model's outputs to its parameters.

:mod:`.variance`: global, variance-based Sobol indices (first order and total, bootstrap
confidence intervals, a convergence check), computed with SALib on the batch path.
"""

from __future__ import annotations

from mothbem.sensitivity.variance import SobolResult, sobol, sobol_function

__all__ = ["SobolResult", "sobol", "sobol_function"]
