"""The rigid-body linear model of the longitudinal motion and its modes (docs/dynamics.md 4).

In the source's body frame (x forward along the horizontal, z down along gravity, turning
with neither the body's pitch nor its roll; docs/model.md section 1), the longitudinal equations
of motion of a rigid moth of mass ``m`` and pitch inertia ``I_yy`` are exact and linear in the
wingstroke-mean loads:

    m du/dt = X,   m dw/dt = Z + m g,   I_yy dq/dt = M,   dchi/dt = q

(``X``, ``Z``, ``M`` the mean force and pitching moment). Linearised about the point, the system
matrix is ``A = [[X_u/m, X_w/m, X_q/m, X_chi/m], [Z_u/m, ...], [M_u/I_yy, ...], [0, 0, 1, 0]]``.
Gravity is the constant ``m g``; the ``-g cos(theta)`` terms of the body-axis form appear here
as ``X_chi``, ``Z_chi``: the force turning with the wings. The eigenvalues do not depend on the
frame (the body-axis states are a linear transformation of these).

The lateral equations (:func:`lateral_matrix`), in the same frame turning with the body's yaw
(not its roll): ``m (dv/dt + u r) = Y``, ``J [dp/dt, dr/dt] = [L, N]`` (``J`` the inertia
tensor's x-z block in this frame) and ``droll/dt = p``. Gravity enters through ``Y_roll``, the
wings' force turning with the body; ``u`` is the equilibrium's mean forward speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
Complex = NDArray[np.complex128]

#: An eigenvalue is oscillatory when its imaginary part exceeds this fraction of its modulus.
OSCILLATORY_RTOL = 1e-9


def system_matrix(jacobian: Array, mass: float, I_yy: float) -> Array:
    """The longitudinal ``A`` (4, 4) in the states ``(u, w, q, chi)``.

    Parameters
    ----------
    jacobian : ndarray, shape (6, 4) or (6, 8)
        ``d (F_x, F_y, F_z, M_x, M_y, M_z) / d (u, w, q, chi)`` (the first four columns).
    mass : float
        Total mass, kg.
    I_yy : float
        Pitch moment of inertia, kg m^2.
    """
    jac = np.asarray(jacobian)[:, :4]
    a = np.zeros((4, 4))
    a[0] = jac[0] / mass
    a[1] = jac[2] / mass
    a[2] = jac[4] / I_yy
    a[3, 2] = 1.0
    return a


def lateral_matrix(jacobian: Array, mass: float, inertia_xz: Array, u: float) -> Array:
    """The lateral ``A`` (4, 4) in the states ``(v, p, r, roll)``.

    Parameters
    ----------
    jacobian : ndarray, shape (6, 4)
        ``d (F_x, F_y, F_z, M_x, M_y, M_z) / d (v, p, r, roll)``.
    mass : float
        Total mass, kg.
    inertia_xz : ndarray, shape (2, 2)
        ``[[J_xx, J_xz], [J_xz, J_zz]]``, the inertia tensor's x-z block in the frame, kg m^2.
    u : float
        The equilibrium's mean forward speed, m/s.
    """
    jac = np.asarray(jacobian)
    a = np.zeros((4, 4))
    a[0] = jac[1] / mass
    a[0, 2] -= u
    a[1:3] = np.linalg.solve(np.asarray(inertia_xz), jac[[3, 5]])
    a[3, 1] = 1.0
    return a


@dataclass(frozen=True)
class Mode:
    """One natural mode of the linear model.

    Attributes
    ----------
    name : str
        ``"oscillatory"``, ``"subsidence"`` or ``"divergence"``, with ``"fast"``/``"slow"``
        in front when there are several of a kind.
    kind : str
        ``"oscillatory"``, ``"subsidence"`` (real, decaying) or ``"divergence"`` (real,
        growing).
    eigenvalue : complex
        ``lambda``, 1/s (of an oscillatory pair, the one with ``Im > 0``).
    period : float or None
        ``2 pi / Im(lambda)``, s (oscillatory only).
    time_to_half : float or None
        ``ln 2 / -Re(lambda)``, s, for a decaying mode.
    time_to_double : float or None
        ``ln 2 / Re(lambda)``, s, for a growing mode.
    wingbeat_period : float
        ``1 / n``, s; the times in wingbeats divide by it.
    shape : dict of str to complex
        The eigenvector, scaled so its largest component in the non-dimensional states
        (``u/U, w/U, q c/U, chi``) is 1 (SI units: m/s, m/s, rad/s, rad).
    """

    name: str
    kind: str
    eigenvalue: complex
    period: float | None
    time_to_half: float | None
    time_to_double: float | None
    wingbeat_period: float
    shape: dict[str, complex]

    @property
    def stable(self) -> bool:
        """``Re(lambda) < 0``."""
        return self.eigenvalue.real < 0.0

    def in_wingbeats(self, seconds: float | None) -> float | None:
        """A time in wingbeats."""
        return None if seconds is None else seconds / self.wingbeat_period

    def describe(self) -> str:
        """One line: the eigenvalue, the period and the time to half or double."""
        lam = self.eigenvalue
        text = f"{self.name}: lambda = {lam.real:+.4g} {lam.imag:+.4g}i 1/s"
        if self.period is not None:
            text += f", period {self.period:.4g} s ({self.in_wingbeats(self.period):.3g} wingbeats)"
        if self.time_to_half is not None:
            t = self.time_to_half
            text += f", half in {t:.4g} s ({self.in_wingbeats(t):.3g} wingbeats)"
        if self.time_to_double is not None:
            t = self.time_to_double
            text += f", doubles in {t:.4g} s ({self.in_wingbeats(t):.3g} wingbeats)"
        return text


def _kind(lam: complex) -> str:
    if abs(lam.imag) > OSCILLATORY_RTOL * max(abs(lam), 1e-300):
        return "oscillatory"
    return "subsidence" if lam.real < 0.0 else "divergence"


def modes_of(
    eigenvalues: Complex,
    eigenvectors: Complex,
    states: tuple[str, ...],
    scales: Array,
    wingbeat_period: float,
    group: str = "",
) -> tuple[Mode, ...]:
    """The modes of an eigen-decomposition (one per real eigenvalue or complex pair).

    ``scales`` divides each state to make it non-dimensional (for the shapes' normalisation).
    Modes are ordered by kind (oscillatory first), then by ``|Re(lambda)|`` falling; ``group``
    (e.g. ``"lateral"``) starts each name.
    """
    picked = []
    for i, lam in enumerate(eigenvalues):
        kind = _kind(complex(lam))
        if kind == "oscillatory" and lam.imag < 0.0:
            continue  # the conjugate of a pair
        picked.append((i, complex(lam), kind))
    order = {"oscillatory": 0, "divergence": 1, "subsidence": 2}
    picked.sort(key=lambda x: (order[x[2]], -abs(x[1].real)))
    counts = {k: sum(1 for p in picked if p[2] == k) for k in order}
    seen = {k: 0 for k in order}
    out = []
    for i, lam, kind in picked:
        vec = eigenvectors[:, i] / scales
        big = vec[int(np.argmax(np.abs(vec)))]
        vec = eigenvectors[:, i] / big
        prefix = ""
        if counts[kind] > 1:
            prefix = ("fast " if seen[kind] == 0 else "slow ") if counts[kind] == 2 else ""
            prefix = prefix or f"{seen[kind] + 1}. "
        seen[kind] += 1
        re = lam.real
        out.append(
            Mode(
                name=(f"{group} " if group else "") + prefix + kind,
                kind=kind,
                eigenvalue=lam,
                period=2.0 * math.pi / lam.imag if kind == "oscillatory" else None,
                time_to_half=math.log(2.0) / -re if re < 0.0 else None,
                time_to_double=math.log(2.0) / re if re > 0.0 else None,
                wingbeat_period=wingbeat_period,
                shape={s: complex(v) for s, v in zip(states, vec)},
            )
        )
    return tuple(out)


def controllability_rank(a: Array, b: Array, scales: Array) -> int:
    """Rank of ``[B, AB, A^2 B, A^3 B]`` in non-dimensional states (``x / scales``).

    The states are scaled first so that the rank's tolerance does not depend on the units.
    """
    if b.shape[1] == 0:
        return 0
    s = np.diag(1.0 / scales)
    a_n = s @ a @ np.linalg.inv(s)
    b_n = s @ b
    b_n = b_n / np.maximum(np.abs(b_n).max(axis=0), 1e-300)
    blocks = [b_n]
    for _ in range(a.shape[0] - 1):
        blocks.append(a_n @ blocks[-1])
    c = np.hstack(blocks)
    c = c / np.maximum(np.abs(c).max(axis=0), 1e-300)
    return int(np.linalg.matrix_rank(c, tol=1e-9 * max(c.shape)))


__all__ = ["Mode", "controllability_rank", "lateral_matrix", "modes_of", "system_matrix"]
