"""The moth's mass and moments of inertia for the flight dynamics (docs/dynamics.md section 2).

From the :class:`~mothbem.geometry.morphology.Body` when it gives them (``Body.inertia``), else
estimated: the body as a solid ellipsoid of the body's length ``l_b`` and width ``w_b`` (as
wide as deep, docs/model.md section 3) and mass ``m_b``, plus both wings, their mass ``m_w``
spread over their strips as the inertial force of docs/model.md section 6 spreads it (``m_w / S``
per unit area, on the pitching axis), at their positions averaged over the wingstroke.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mothbem.conventions.constants import Constants
from mothbem.geometry.morphology import Moth
from mothbem.kinematics.series import Kinematics

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Inertia:
    """Mass and moments of inertia of the whole moth about its COM.

    Attributes
    ----------
    mass : float
        Total mass ``m_t``, kg.
    moments : tuple of float
        ``(I_xx, I_yy, I_zz)`` in the body-long frame (x toward the head, z ventral), kg m^2.
        ``I_yy`` (pitch) is the same in the source's body frame, which differs from the
        body-long frame by a rotation about y.
    estimated : bool
        True when estimated (ellipsoidal body plus strips), False when the Body gave them.
    body : tuple of float or None
        The estimate's body part, ``(I_xx, I_yy, I_zz)`` (None when not estimated).
    wings : tuple of float or None
        The estimate's wing part, ``(I_xx, I_yy, I_zz)`` (None when not estimated).
    """

    mass: float
    moments: tuple[float, float, float]
    estimated: bool
    body: tuple[float, float, float] | None = None
    wings: tuple[float, float, float] | None = None

    @property
    def I_yy(self) -> float:
        """Pitch moment of inertia, kg m^2."""
        return self.moments[1]

    def tensor(self, chi: float) -> Array:
        """The inertia tensor (3, 3) in the source's body frame at body angle ``chi`` (rad):
        ``Ry(chi) diag(I_xx, I_yy, I_zz) Ry(chi)^T``, kg m^2 (its x-z block is the lateral
        dynamics' ``J``; the body-long frame's products of inertia are taken as 0)."""
        ry = _ry(chi)
        return np.asarray(ry @ np.diag(self.moments) @ ry.T)

    def __repr__(self) -> str:
        how = "estimated: ellipsoidal body + strips" if self.estimated else "from the Body"
        m = ", ".join(f"{v:.4g}" for v in self.moments)
        return f"Inertia(mass={self.mass * 1e3:.4g} g, (I_xx, I_yy, I_zz)=({m}) kg m^2, {how})"


def _ry(chi: float) -> Array:
    """``Ry(chi)``, from the body-long frame to the source's body frame (``v_b = Ry(chi) v_l``)."""
    c, s = np.cos(chi), np.sin(chi)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def ellipsoid_moments(mass: float, length: float, width: float) -> tuple[float, float, float]:
    """A solid ellipsoid's ``(I_xx, I_yy, I_zz)`` about its centre, ``x`` along its length.

    Semi-axes ``a = length / 2`` and ``b = c = width / 2``: ``I_xx = m (b^2 + c^2) / 5``,
    ``I_yy = I_zz = m (a^2 + c^2) / 5``.
    """
    a2, b2 = (length / 2.0) ** 2, (width / 2.0) ** 2
    return (mass * 2.0 * b2 / 5.0, mass * (a2 + b2) / 5.0, mass * (a2 + b2) / 5.0)


def wing_moments(moth: Moth, kinematics: Kinematics, n_samples: int = 64) -> Array:
    """Both wings' inertia tensor (3, 3) about the COM in the body-long frame, kg m^2.

    The wing's mass at strip ``i`` is ``m_w c_i dr_i / S`` at ``l1 + r_i yw`` (``yw`` the span
    axis in the body frame, ``l1`` the hinge), averaged over ``n_samples`` phases of one
    wingstroke; the left wing is the right wing's mirror image (``P I P``, ``P = diag(1, -1,
    1)``); the tensor is turned into the body-long frame by the mean body angle.
    """
    w = moth.wing
    m_strip = moth.body.wing_mass * w.c * w.dr / w.area  # (S,)
    t = np.arange(n_samples) * kinematics.period / n_samples
    chi, beta = kinematics("chi", t), kinematics("beta", t)
    phi, theta = kinematics("phi", t), kinematics("theta", t)
    span_s = np.stack(
        [-np.sin(phi) * np.cos(theta), np.cos(phi) * np.cos(theta), np.sin(theta)], axis=-1
    )
    cb, sb = np.cos(-beta), np.sin(-beta)
    span_b = np.stack(  # Ry(-beta) then Rx(beta_r)
        [
            cb * span_s[:, 0] + sb * span_s[:, 2],
            span_s[:, 1],
            -sb * span_s[:, 0] + cb * span_s[:, 2],
        ],
        axis=-1,
    )
    cr, sr = np.cos(kinematics.beta_r), np.sin(kinematics.beta_r)
    span_b = np.stack(
        [
            span_b[:, 0],
            cr * span_b[:, 1] - sr * span_b[:, 2],
            sr * span_b[:, 1] + cr * span_b[:, 2],
        ],
        axis=-1,
    )
    hx, hz = moth.body.hinge
    cc, sc = np.cos(chi), np.sin(chi)
    hinge_b = np.stack([cc * hx + sc * hz, np.zeros_like(chi), -sc * hx + cc * hz], axis=-1)
    # sum over phases n and strips s of m_s p p^T with p = h_n + r_s y_n, expanded so that
    # the strips enter only through their moments M0 = sum m_s, M1 = sum m_s r_s, M2 = sum
    # m_s r_s^2 (O(N), not O(N S)): M0 H^T H + M1 (H^T Y + Y^T H) + M2 Y^T Y
    m0, m1, m2 = m_strip.sum(), (m_strip * w.r).sum(), (m_strip * w.r**2).sum()
    hy = hinge_b.T @ span_b
    tensor = (m0 * hinge_b.T @ hinge_b + m1 * (hy + hy.T) + m2 * span_b.T @ span_b) / n_samples
    tensor = 0.5 * (tensor + tensor.T)  # symmetric to the last bit
    right = np.eye(3) * np.trace(tensor) - tensor
    mirror = np.diag([1.0, -1.0, 1.0])
    both = right + mirror @ right @ mirror
    ry = _ry(kinematics.mean("chi"))
    return np.asarray(ry.T @ both @ ry)


def moth_inertia(moth: Moth, kinematics: Kinematics, constants: Constants | None = None) -> Inertia:
    """The moth's mass and moments of inertia: the Body's, or estimated (module docstring).

    Parameters
    ----------
    moth : Moth
        Its ``body.inertia`` is used when given.
    kinematics : Kinematics
        The wing positions the estimate averages over.
    constants : Constants, optional
        Its body density sets the body's width (docs/model.md section 3).

    Returns
    -------
    Inertia
    """
    b = moth.body
    if b.inertia is not None:
        return Inertia(b.mass, b.inertia, estimated=False)
    c = constants or Constants()
    body = ellipsoid_moments(b.body_mass, b.length, b.width(c.rho_body))
    wings = np.diag(wing_moments(moth, kinematics))
    wings_t = (float(wings[0]), float(wings[1]), float(wings[2]))
    total = (body[0] + wings_t[0], body[1] + wings_t[1], body[2] + wings_t[2])
    return Inertia(b.mass, total, estimated=True, body=body, wings=wings_t)


__all__ = ["Inertia", "ellipsoid_moments", "moth_inertia", "wing_moments"]
