"""Conventions defined once: physical constants and their defaults, the frames and rotation
matrices, the third-order Fourier series and units (docs/model.md, sections 1-2)."""

from __future__ import annotations

from mothbem.conventions import fourier, frames, units
from mothbem.conventions.constants import K_INDUCED, MU_AIR, RHO_AIR, RHO_BODY, Constants, G

__all__ = [
    "G",
    "K_INDUCED",
    "MU_AIR",
    "RHO_AIR",
    "RHO_BODY",
    "Constants",
    "fourier",
    "frames",
    "units",
]
