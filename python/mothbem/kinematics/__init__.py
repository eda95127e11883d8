"""Kinematics: Fourier and sampled kinematics, their extraction from landmark tracks into
wingstroke sets, and species averages with trim bounds (docs/model.md, section 2)."""

from __future__ import annotations

from mothbem.kinematics.consistent import PerturbedKinematics, extraction_consistent, ramp
from mothbem.kinematics.extract import extract_kinematics
from mothbem.kinematics.frames_fit import (
    BodyFrames,
    StrokePlane,
    body_frames,
    fit_stroke_plane,
    wing_angles,
)
from mothbem.kinematics.series import ANGLES, VARIABLES, Kinematics, SampledKinematics
from mothbem.kinematics.wingstrokes import (
    BOUND_NAMES,
    DEFAULT_FLOORS,
    FitQuality,
    KinematicsSet,
    PeriodicityTest,
    Table,
    Wingstroke,
    average_kinematics,
)

__all__ = [
    "VARIABLES",
    "ANGLES",
    "Kinematics",
    "SampledKinematics",
    "BOUND_NAMES",
    "DEFAULT_FLOORS",
    "BodyFrames",
    "body_frames",
    "StrokePlane",
    "fit_stroke_plane",
    "wing_angles",
    "PeriodicityTest",
    "FitQuality",
    "Wingstroke",
    "Table",
    "KinematicsSet",
    "extract_kinematics",
    "average_kinematics",
    "PerturbedKinematics",
    "ramp",
    "extraction_consistent",
]
