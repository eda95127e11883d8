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
                    evaluate_batch, strip_forces)
from .morphology import Body, Moth, Wing
from .results import BatchMeans, Component, EvaluationResult, Power, StripForces, residuals
from .tables import species, table_s4, table_s5, table_s6, table_s6_kinematics
from .examples import example_kinematics, example_moth
from .trim import TrimResult, TrimSolution, TrimTable, trim, trim_table
from .outline import (MORPHOMETRIC_UNITS, Outline, OutlineRepairWarning, WingGeometry,
                      geometry_from_outline, geometry_from_outlines, morphometrics, scale_to,
                      strips_from_polygon, wing_from_outline, wing_from_outlines, with_shape_of)
from .moth_io import read_moth, read_moth_geometry, write_moth
from .figures import (plot_aero_inertial, plot_configurations, plot_forces, plot_kinematics,
                      plot_wing)
from .landmarks import LandmarkTracks, list_landmarks, read_landmarks, tracks_from_arrays
from .extract import (BOUND_NAMES, KinematicsSet, PeriodicityTest, Wingstroke,
                      average_kinematics, extract_kinematics)
from .synthetic import MothGeometry, SyntheticRecording, synthesize_tracks
from .kinematics_io import read_kinematics, write_kinematics
from .tables import table_s4_kinematics
from .configure import PARTS, Configuration, compare, configure

# Constructors that live with the outline and file code, attached to the core types here so
# that morphology.py stays free of shapely and TOML.
Wing.from_outline = staticmethod(wing_from_outline)  # type: ignore[attr-defined]
Wing.from_outlines = staticmethod(wing_from_outlines)  # type: ignore[attr-defined]
Moth.from_toml = staticmethod(read_moth)  # type: ignore[attr-defined]
Moth.to_toml = write_moth  # type: ignore[attr-defined]

__version__ = "0.1.0"

__all__ = [
    "ANGLES", "VARIABLES", "DEFAULT_N_SAMPLES", "BatchMeans", "Body", "Component", "Constants",
    "EvaluationResult", "Kinematics", "ModelOptions", "Moth", "Power", "SampledKinematics",
    "UndefinedPowerWarning", "Wing", "evaluate", "evaluate_batch", "example_kinematics",
    "example_moth", "residuals", "species", "table_s4", "table_s5", "table_s6",
    "table_s6_kinematics", "MORPHOMETRIC_UNITS", "Outline", "OutlineRepairWarning",
    "WingGeometry", "geometry_from_outline", "geometry_from_outlines", "morphometrics",
    "scale_to", "strips_from_polygon", "wing_from_outline", "wing_from_outlines",
    "with_shape_of", "read_moth", "read_moth_geometry", "write_moth", "plot_wing",
    "TrimResult", "TrimSolution", "TrimTable", "trim", "trim_table",
    "plot_aero_inertial", "plot_configurations", "plot_forces", "plot_kinematics",
    "LandmarkTracks", "list_landmarks", "read_landmarks", "tracks_from_arrays", "BOUND_NAMES",
    "KinematicsSet", "PeriodicityTest", "Wingstroke", "average_kinematics",
    "extract_kinematics", "MothGeometry", "SyntheticRecording", "synthesize_tracks",
    "read_kinematics", "write_kinematics", "table_s4_kinematics", "PARTS", "Configuration",
    "compare", "configure", "strip_forces", "StripForces",
]
