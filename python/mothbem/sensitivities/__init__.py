"""Sensitivity of the model's outputs to its parameters.

- :mod:`.local`: exact local derivatives at one point (the kernel's forward mode),
  :func:`sensitivity`;
- :mod:`.variance`: global, variance-based Sobol indices (first order and total, bootstrap
  confidence intervals, a convergence check), computed with SALib on the batch path.
"""

from __future__ import annotations

from mothbem.sensitivities.local import Sensitivity, sensitivity
from mothbem.sensitivities.variance import SobolResult, sobol, sobol_function

__all__ = ["Sensitivity", "SobolResult", "sensitivity", "sobol", "sobol_function"]
