"""The body's motion relative to the air, as the model's input (docs/model.md section 12).

The kinematics' series give the body's forward and vertical speeds ``u(t)``, ``w(t)`` and its
pitch attitude ``chi(t)`` (whose rate moves the hinge). Beyond them the kernel takes, constant
over the wingstroke, the side-slip speed ``v``, the roll, pitch and yaw rates ``p``, ``q``,
``r`` and the roll attitude ``roll`` (:data:`BODY_MOTION`), all in the source's body frame
(x forward along the horizontal, y towards the right wing, z down; it turns with neither the
body's pitch nor its roll). With ``v``, ``p``, ``r`` or ``roll`` non-zero the left and right
wings see different air, and the kernel evaluates each in its own.

:data:`BODY_STATES` are the eight states of the flight dynamics, with their units; their
derivatives come exact from the kernel's forward mode (:func:`state_directions`). The flight
dynamics literature's theta and phi (the body's pitch and roll) are ``chi`` and ``roll``
here: ``theta`` and ``phi`` are the wing's deviation and sweep angles.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from mothbem.exceptions import InputError
from mothbem.kinematics.series import VARIABLES

#: The kernel's body-motion input, in its order: side-slip speed ``v`` (m/s, towards the
#: right wing > 0), roll rate ``p`` (rad/s, right wing down > 0), pitch rate ``q`` (rad/s,
#: nose up > 0, added to ``chi'`` with the stroke plane turning with the body), yaw rate
#: ``r`` (rad/s, nose right > 0), roll attitude ``roll`` (rad, right wing down > 0).
BODY_MOTION: tuple[str, ...] = ("v", "p", "q", "r", "roll")

#: The body's states and their units: ``u``, ``w`` shift the kinematics' speed series;
#: ``chi`` turns the body and its stroke plane nose-up together (``chi`` up, ``beta``, measured
#: from the horizontal, down by as much); the rest are :data:`BODY_MOTION`.
BODY_STATES: dict[str, str] = {
    "u": "m/s",
    "v": "m/s",
    "w": "m/s",
    "p": "rad/s",
    "q": "rad/s",
    "r": "rad/s",
    "chi": "rad",
    "roll": "rad",
}

_ROW = {v: i for i, v in enumerate(VARIABLES)}


def body_array(body: Mapping[str, float] | None) -> NDArray[np.float64]:
    """The kernel's ``(v, p, q, r, roll)`` from a mapping (missing keys 0).

    Raises
    ------
    InputError
        Not a mapping, an unknown key (the message lists the known ones), or a value that is
        not a finite number.
    """
    out = np.zeros(len(BODY_MOTION))
    if body is None:
        return out
    if not isinstance(body, Mapping):
        raise InputError(f"body must be a mapping of {list(BODY_MOTION)} to floats, got {body!r}")
    for key, value in body.items():
        if key not in BODY_MOTION:
            raise InputError(f"body: unknown key {key!r}; it takes {list(BODY_MOTION)}")
        try:
            x = float(value)
        except (TypeError, ValueError):
            raise InputError(f"body[{key!r}] must be a number, got {value!r}") from None
        if not np.isfinite(x):
            raise InputError(f"body[{key!r}] must be finite, got {x}")
        out[BODY_MOTION.index(key)] = x
    return out


def state_directions(states: Sequence[str]) -> dict[str, NDArray[np.float64]]:
    """Kernel directions (``dcoeffs``, ``dn``, ``dbeta_r``, ``dk_L``, ``dk_D``, ``dbody``) of
    the body states ``states`` (names of :data:`BODY_STATES`), one per state, unit steps in
    SI units.

    Raises
    ------
    InputError
        An unknown state.
    """
    unknown = [s for s in states if s not in BODY_STATES]
    if unknown:
        raise InputError(f"unknown body state(s) {unknown}; known: {list(BODY_STATES)}")
    p = len(states)
    dcoeffs = np.zeros((p, 7, 7))
    dbody = np.zeros((p, len(BODY_MOTION)))
    for j, s in enumerate(states):
        if s in ("u", "w"):
            dcoeffs[j, _ROW[s], 0] = 1.0
        elif s == "chi":
            dcoeffs[j, _ROW["chi"], 0] = 1.0
            dcoeffs[j, _ROW["beta"], 0] = -1.0
        else:
            dbody[j, BODY_MOTION.index(s)] = 1.0
    zeros = np.zeros(p)
    return {
        "dcoeffs": dcoeffs,
        "dn": zeros,
        "dbeta_r": zeros.copy(),
        "dk_L": zeros.copy(),
        "dk_D": zeros.copy(),
        "dbody": dbody,
    }


__all__ = ["BODY_MOTION", "BODY_STATES", "body_array", "state_directions"]
