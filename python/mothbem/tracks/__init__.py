"""Landmark tracks: roles, gap filling, smoothing, and synthetic recordings of a moth whose
kinematics are known (a forward model for testing the extraction)."""

from __future__ import annotations

from mothbem.tracks.smoothing import moving_average, moving_average_gain, moving_average_weights
from mothbem.tracks.synthetic import (
    MothGeometry,
    SyntheticRecording,
    file_rotation,
    synthesize_tracks,
)
from mothbem.tracks.tracks import REQUIRED_ROLES, ROLES, LandmarkTracks, tracks_from_arrays

__all__ = [
    "ROLES",
    "REQUIRED_ROLES",
    "LandmarkTracks",
    "tracks_from_arrays",
    "moving_average_weights",
    "moving_average",
    "moving_average_gain",
    "MothGeometry",
    "SyntheticRecording",
    "file_rotation",
    "synthesize_tracks",
]
