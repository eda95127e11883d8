"""Morphology: wings as blade-element strips, bodies, moths; wings from digitised outlines;
morphometrics (docs/model.md, section 3)."""

from __future__ import annotations

from mothbem.geometry.measures import MORPHOMETRIC_UNITS, morphometrics
from mothbem.geometry.morphology import Body, Moth, Wing
from mothbem.geometry.outline import (
    Outline,
    OutlineRepairWarning,
    WingGeometry,
    geometry_from_outline,
    geometry_from_outlines,
    scale_to,
    strips_from_polygon,
    wing_from_outline,
    wing_from_outlines,
    with_shape_of,
)

__all__ = [
    "Wing",
    "Body",
    "Moth",
    "OutlineRepairWarning",
    "Outline",
    "strips_from_polygon",
    "WingGeometry",
    "geometry_from_outline",
    "wing_from_outline",
    "geometry_from_outlines",
    "wing_from_outlines",
    "scale_to",
    "with_shape_of",
    "MORPHOMETRIC_UNITS",
    "morphometrics",
]
