"""mothbem: Rust-accelerated quasi-steady blade-element analysis of moth flight.

The pipeline: morphology (:class:`Wing`, :class:`Body`, :class:`Moth`), kinematics
(:class:`Kinematics`, :class:`SampledKinematics`), the model (:func:`evaluate`,
:func:`evaluate_batch`), and the bundled tables of Aiello, Sikandar et al. (2021).
All SI units; angles in radians. Frames: body-attached, x forward, z down (MODEL.md).
"""

from __future__ import annotations

from .constants import Constants
from .kinematics import ANGLES, VARIABLES, Kinematics, SampledKinematics
from .model import (DEFAULT_N_SAMPLES, ModelOptions, UndefinedPowerWarning, evaluate,
                    evaluate_batch)
from .morphology import Body, Moth, Wing
from .results import BatchMeans, Component, EvaluationResult, Power, residuals
from .tables import species, table_s4, table_s5, table_s6, table_s6_kinematics
from .examples import example_kinematics, example_moth

__version__ = "0.1.0"

__all__ = [
    "ANGLES", "VARIABLES", "DEFAULT_N_SAMPLES", "BatchMeans", "Body", "Component", "Constants",
    "EvaluationResult", "Kinematics", "ModelOptions", "Moth", "Power", "SampledKinematics",
    "UndefinedPowerWarning", "Wing", "evaluate", "evaluate_batch", "example_kinematics",
    "example_moth", "residuals", "species", "table_s4", "table_s5", "table_s6",
    "table_s6_kinematics",
]
