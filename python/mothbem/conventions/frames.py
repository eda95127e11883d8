"""Frames and rotations on the Python side (docs/model.md section 1), vectorised with numpy.

The same conventions as the Rust kernel's ``frames`` module (tested against it): right-handed
frames; body-attached ``b`` (x forward horizontal, z down, y to the right wing); body-long ``l``
with ``v_b = Ry(chi) v_l``; stroke plane ``s`` with ``v_b = Rx(beta_r) Ry(-beta) v_s``; wing
``w`` with ``v_s = Rz(phi) Rx(theta) v_w``. Standard active rotation matrices. The left wing is
the mirror image of the right in the sagittal plane, ``P = diag(1, -1, 1)``.

Every function takes scalars or arrays of angles (rad) and returns ``(..., 3, 3)`` matrices.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


#: The sagittal reflection: ``F_left = MIRROR @ F_right``, ``M_left = -MIRROR @ M_right``.
MIRROR = np.diag([1.0, -1.0, 1.0])


def _rot(a: ArrayLike, axis: int) -> Array:
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a), np.sin(a)
    out = np.zeros(a.shape + (3, 3))
    i, j = [k for k in range(3) if k != axis]
    out[..., axis, axis] = 1.0
    out[..., i, i] = c
    out[..., j, j] = c
    # x: [[1,0,0],[0,c,-s],[0,s,c]]; y: [[c,0,s],[0,1,0],[-s,0,c]]; z: [[c,-s,0],[s,c,0],[0,0,1]]
    sign = -1.0 if axis != 1 else 1.0
    out[..., i, j] = sign * s
    out[..., j, i] = -sign * s
    return out


def rx(a: ArrayLike) -> Array:
    """Active rotation by ``a`` about x."""
    return _rot(a, 0)


def ry(a: ArrayLike) -> Array:
    """Active rotation by ``a`` about y."""
    return _rot(a, 1)


def rz(a: ArrayLike) -> Array:
    """Active rotation by ``a`` about z."""
    return _rot(a, 2)


def r_lb(chi: ArrayLike) -> Array:
    """Body-long to body-attached, ``Ry(chi)``."""
    return ry(chi)


def r_sb(beta_r: ArrayLike, beta: ArrayLike) -> Array:
    """Stroke plane to body, ``Rx(beta_r) Ry(-beta)``."""
    return rx(beta_r) @ ry(-np.asarray(beta, dtype=float))


def r_ws(phi: ArrayLike, theta: ArrayLike) -> Array:
    """Wing to stroke plane (right wing), ``Rz(phi) Rx(theta)``."""
    return rz(phi) @ rx(theta)


def r_wb(beta_r: ArrayLike, beta: ArrayLike, phi: ArrayLike, theta: ArrayLike) -> Array:
    """Wing to body (right wing), ``Rx(beta_r) Ry(-beta) Rz(phi) Rx(theta)`` (SI [22])."""
    return r_sb(beta_r, beta) @ r_ws(phi, theta)


def rotate(rot: ArrayLike, v: ArrayLike) -> Array:
    """``rot @ v`` for stacks of matrices ``(..., 3, 3)`` and vectors ``(..., 3)``."""
    return np.einsum("...ij,...j->...i", np.asarray(rot, dtype=float), np.asarray(v, dtype=float))


def rotate_back(rot: ArrayLike, v: ArrayLike) -> Array:
    """``rot.T @ v``, the inverse rotation, for stacks of matrices and vectors."""
    return np.einsum("...ji,...j->...i", np.asarray(rot, dtype=float), np.asarray(v, dtype=float))


def tip_direction_s(phi: ArrayLike, theta: ArrayLike) -> Array:
    """Span-axis (wing-tip) direction in the stroke-plane frame, ``(..., 3)``."""
    phi, theta = np.asarray(phi, dtype=float), np.asarray(theta, dtype=float)
    return np.stack(
        [-np.sin(phi) * np.cos(theta), np.cos(phi) * np.cos(theta), np.sin(theta)], axis=-1
    )


__all__ = [
    "MIRROR",
    "rx",
    "ry",
    "rz",
    "r_lb",
    "r_sb",
    "r_ws",
    "r_wb",
    "rotate",
    "rotate_back",
    "tip_direction_s",
]
