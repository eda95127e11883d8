"""The quasi-steady model: :func:`evaluate` one wingstroke, :func:`evaluate_batch` many in
parallel, per-strip forces, the model switches and the result types (docs/model.md, sections
4-8)."""

from __future__ import annotations

from mothbem.model.aerodynamics import BASIS, Aerodynamics, Polar
from mothbem.model.evaluation import (
    DEFAULT_N_SAMPLES,
    ModelOptions,
    UndefinedPowerWarning,
    evaluate,
    evaluate_batch,
    strip_forces,
    term_forces,
)
from mothbem.model.results import (
    COMPONENTS,
    BatchMeans,
    Component,
    EvaluationResult,
    Power,
    StripForces,
    TermForces,
    residuals,
)

__all__ = [
    "DEFAULT_N_SAMPLES",
    "UndefinedPowerWarning",
    "ModelOptions",
    "evaluate",
    "evaluate_batch",
    "strip_forces",
    "term_forces",
    "Aerodynamics",
    "Polar",
    "BASIS",
    "TermForces",
    "COMPONENTS",
    "Component",
    "Power",
    "EvaluationResult",
    "residuals",
    "BatchMeans",
    "StripForces",
]
