"""Morphometrics of a moth (section 3 of the model documentation, ``docs/model.md``): S, R,
c_bar, AR, r2, r3, wing loading and body width; and isometric wing changes."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from mothbem.conventions.constants import RHO_BODY
from mothbem.exceptions import InputError
from mothbem.geometry.morphology import Moth

Array = NDArray[np.float64]


#: Units of the entries of :func:`morphometrics`.
MORPHOMETRIC_UNITS: dict[str, str] = {
    "name": "",
    "S": "m^2",
    "R": "m",
    "c_bar": "m",
    "AR": "1",
    "r2": "m",
    "r3": "m",
    "r2_hat": "1",
    "r3_hat": "1",
    "wing_loading": "kg m^-2",
    "mass": "kg",
    "wing_mass": "kg",
    "body_mass": "kg",
    "body_length": "m",
    "body_width": "m",
}


def morphometrics(moth: Moth, rho_body: float = RHO_BODY) -> dict[str, Any]:
    """The morphometrics of one moth, as one row of a table (docs/model.md section 3).

    Parameters
    ----------
    moth : Moth
    rho_body : float
        Body density for the body width [47], kg m^-3.

    Returns
    -------
    dict
        ``name``; ``S`` one combined wing's area (m^2); ``R`` wing length (m); ``c_bar = S/R``
        (m); ``AR = 2 R^2 / S``; ``r2``, ``r3`` radii of the second and third moments of area
        (m) and ``r2_hat = r2/R``, ``r3_hat = r3/R`` (Ellington 1984); ``wing_loading =
        m_t / (2 S)`` (kg m^-2); ``mass`` m_t, ``wing_mass`` m_w, ``body_mass`` m_b = m_t - 2 m_w
        (kg); ``body_length`` (m); ``body_width`` ``sqrt(6 m_b / (pi l_b rho_b))`` (m).
        Units in :data:`MORPHOMETRIC_UNITS`.

    Raises
    ------
    InputError
        ``moth`` is not a Moth.
    """
    if not isinstance(moth, Moth):
        raise InputError(f"moth must be a mothbem.Moth, got {type(moth).__name__}")
    w, b = moth.wing, moth.body
    big_r, r2, r3 = w.length, w.r2, w.r3
    return {
        "name": moth.name,
        "S": w.area,
        "R": big_r,
        "c_bar": w.mean_chord,
        "AR": w.aspect_ratio,
        "r2": r2,
        "r3": r3,
        "r2_hat": r2 / big_r,
        "r3_hat": r3 / big_r,
        "wing_loading": moth.wing_loading,
        "mass": b.mass,
        "wing_mass": b.wing_mass,
        "body_mass": b.body_mass,
        "body_length": b.length,
        "body_width": b.width(rho_body),
    }


__all__ = ["MORPHOMETRIC_UNITS", "morphometrics"]
