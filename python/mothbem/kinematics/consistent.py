"""Kinematics that a landmark extraction recovers exactly, and perturbed kinematics for tests
of non-periodic recordings."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mothbem.tracks.synthetic import KinematicsLike

if TYPE_CHECKING:  # pragma: no cover
    pass
Array = NDArray[np.float64]
if TYPE_CHECKING:  # pragma: no cover
    from mothbem.kinematics.series import Kinematics


class PerturbedKinematics:
    """Kinematics plus an additive perturbation of some parameters (for non-periodic tests).

    Parameters
    ----------
    base : kinematics-like
        The kinematics to perturb.
    perturb : mapping of str -> callable
        Parameter name -> ``f(t)`` added to it (same units), ``t`` in s of the kinematics time.
    """

    def __init__(
        self, base: KinematicsLike, perturb: Mapping[str, Callable[[Array], Array]]
    ) -> None:
        self.base = base
        self.n = base.n
        self.beta_r = base.beta_r
        self.perturb = dict(perturb)

    def __call__(self, name: str, t: ArrayLike) -> Array:
        t = np.asarray(t, float)
        x = np.asarray(self.base(name, t), float)
        f = self.perturb.get(name)
        return x + np.asarray(f(t), float) if f is not None else x

    def __repr__(self) -> str:
        return f"PerturbedKinematics({self.base!r}, perturbs {sorted(self.perturb)})"


def ramp(t_start: float, t_end: float, size: float) -> Callable[[Array], Array]:
    """``f(t)``: 0 before ``t_start``, rising linearly to ``size`` at ``t_end``, then constant."""

    def f(t: Array) -> Array:
        return size * np.clip((np.asarray(t, float) - t_start) / (t_end - t_start), 0.0, 1.0)

    return f


def extraction_consistent(
    kinematics: Kinematics, *, align: bool = True, samples: int = 4096
) -> Kinematics:
    """Fourier kinematics that a landmark extraction can recover exactly.

    Kinematics measured from landmarks obey three definitions (SI G, docs/model.md 1-2) that
    arbitrary series (Table S6's among them) need not:

    1. the stroke plane is fixed to the body during a wingstroke, so ``beta + chi`` is
       constant: here beta's harmonics are set to minus chi's (its mean is kept);
    2. the stroke plane is the least-squares plane of the tip path through the hinge: the
       plane ``z_s(t) = Rx(beta_r) Ry(-beta(t)) z`` minimises ``sum (z_s . tip)^2`` over
       ``beta + chi`` and ``beta_r``, i.e. the wingstroke means of
       ``sin(theta) cos(theta) sin(phi)`` and ``sin(theta) cos(theta) cos(phi) cos(beta)``
       vanish: here theta's ``a0`` and ``a1`` are adjusted (Newton) until they do;
    3. (``align``) a wingstroke starts at the maximum of phi: the series are phase-shifted
       so that it is at ``t = 0``.

    Parameters
    ----------
    kinematics : Kinematics
    align : bool
        Shift the time origin to the maximum of phi.
    samples : int
        Samples per period for the means.

    Returns
    -------
    Kinematics
    """
    from mothbem.conventions import fourier
    from mothbem.kinematics.series import Kinematics

    tab = np.array(kinematics.as_array(), dtype=float)
    tab[1, 1:] = -tab[0, 1:]
    s = np.arange(samples) / samples
    phi = fourier.series(tab[2], 1.0, s)
    cbeta = np.cos(fourier.series(tab[1], 1.0, s))
    basis = np.stack([np.ones_like(s), np.cos(2 * np.pi * s)], axis=1)  # d theta / d(a0, a1)

    def resid(th: Array) -> Array:
        sc = 0.5 * np.sin(2 * th)
        return np.array([np.mean(sc * np.sin(phi)), np.mean(sc * np.cos(phi) * cbeta)])

    for _ in range(50):
        th = fourier.series(tab[3], 1.0, s)
        r = resid(th)
        c2 = np.cos(2 * th)
        jac = np.stack(
            [
                np.mean((c2 * np.sin(phi))[:, None] * basis, axis=0),
                np.mean((c2 * np.cos(phi) * cbeta)[:, None] * basis, axis=0),
            ]
        )
        step = np.linalg.solve(jac, -r)
        tab[3, 0] += step[0]
        tab[3, 1] += step[1]
        if np.max(np.abs(step)) < 1e-15:
            break
    if align:
        # time of the maximum of phi: dense grid, then Newton on the derivative
        t = s[int(np.argmax(fourier.series(tab[2], 1.0, s)))]
        for _ in range(20):
            d1 = float(fourier.series(tab[2], 1.0, np.array([t]), 1)[0])
            d2 = float(fourier.series(tab[2], 1.0, np.array([t]), 2)[0])
            if d2 >= 0:
                break
            t -= d1 / d2
        tab = fourier.phase_shift(tab, t)
    return Kinematics.from_array(kinematics.n, kinematics.beta_r, tab, name=kinematics.name)


__all__ = ["PerturbedKinematics", "ramp", "extraction_consistent"]
