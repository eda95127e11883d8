"""A moth converted once into the kernel's input: :class:`PreparedModel` (batch means and exact
derivatives of one moth, many times: the trim's inner loop), and :func:`mean_jacobian`, the
kernel's forward mode (docs/model.md section 11)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mothbem import _core
from mothbem._util.renamed import deprecated
from mothbem._util.validate import finite_scalar
from mothbem.conventions.constants import DEFAULT_N_SAMPLES, Constants
from mothbem.exceptions import InputError
from mothbem.geometry.morphology import Moth
from mothbem.model.aerodynamics import Aerodynamics
from mothbem.model.kernel import checked_n_samples as _n_samples
from mothbem.model.kernel import f64 as _f64
from mothbem.model.kernel import fourier_batch as _fourier_batch
from mothbem.model.kernel import kernel_model as _kernel_model
from mothbem.model.motion import body_array
from mothbem.model.options import ModelOptions
from mothbem.model.results import KernelMeans


class PreparedModel:
    """A moth and its model settings, converted once into the kernel's input.

    For callers that evaluate one moth many times, as the trim's inner loop does: the checks
    and the conversion that :func:`evaluate_batch` and :func:`mean_jacobian` make on every
    call are made here once, and each call passes its arrays straight to the kernel (which
    checks them again, before any work).

    Parameters
    ----------
    moth : Moth
    n_samples : int
        Samples per wingstroke of :meth:`means` (and of :meth:`jacobian` unless it is given
        its own).
    options
        As for :func:`evaluate_batch` (``None`` for the defaults).
    constants
        As for :func:`evaluate_batch` (``None`` for the defaults).
    aerodynamics
        As for :func:`evaluate_batch` (``None`` for the defaults).

    Raises
    ------
    InputError
        As :func:`evaluate_batch` for the moth, ``n_samples`` and the settings.
    """

    __slots__ = ("constants", "model", "moth", "n_samples")

    def __init__(
        self,
        moth: Moth,
        *,
        n_samples: int = DEFAULT_N_SAMPLES,
        options: ModelOptions | None = None,
        constants: Constants | None = None,
        aerodynamics: Aerodynamics | None = None,
    ) -> None:
        if not isinstance(moth, Moth):
            raise InputError(f"moth must be a mothbem.Moth, got {type(moth).__name__}")
        self.constants, self.model = _kernel_model(moth, constants, None, options, aerodynamics)
        self.moth = moth
        self.n_samples = _n_samples(n_samples)

    def __repr__(self) -> str:
        return (
            f"PreparedModel({self.moth.name!r}, {self.moth.wing.n_strips} strips, "
            f"{self.n_samples} samples)"
        )

    def means(
        self,
        coeffs: ArrayLike,
        n: ArrayLike,
        beta_r: ArrayLike,
        k_L: ArrayLike,
        k_D: ArrayLike,
        *,
        with_power: bool = False,
    ) -> KernelMeans:
        """The wingstroke means at ``coeffs`` (B, 7, 7), ``n``, ``beta_r``, ``k_L``, ``k_D``
        (B,): one kernel call.

        Raises
        ------
        InputError
            The kernel's checks of the arrays (shapes, finiteness, sizes), before any work.
        ModelOverflowError
            The model overflowed (an :class:`InputError` too).
        """
        raw = _fourier_batch(self.model, coeffs, n, beta_r, k_L, k_D, self.n_samples, with_power)
        return KernelMeans(
            force_mean=raw["force_mean"],
            moment_mean=raw["moment_mean"],
            inertial_force_mean=raw["inertial_force_mean"],
            body_drag_mean=raw["body_drag_mean"],
            profile_power=raw["profile"],
            induced_power=raw["induced"],
            parasite_power=raw["parasite"],
            total_power=raw["total"],
            mean_abs_inertial_power=raw["mean_abs_inertial_power"],
            induced_defined=raw["induced_defined"],
        )

    def jacobian(
        self,
        coeffs: ArrayLike,
        n: float,
        beta_r: float,
        directions: dict[str, Any],
        *,
        k_L: float,
        k_D: float,
        with_power: bool,
        n_samples: int | None = None,
        parallel: bool = True,
        body: Mapping[str, float] | None = None,
    ) -> dict[str, Any]:
        """:func:`mean_jacobian` of this moth (the same arguments and result), at
        ``n_samples`` (default the model's). ``parallel=False`` runs it on the calling thread
        alone (the same result to the bit): for callers that keep the cores busy themselves
        or make many small calls with other work between them, which would otherwise wait
        for the kernel's worker threads to wake.

        Raises
        ------
        InputError
            A bad ``n_samples``, the kernel's checks, or a direction array of the wrong shape.
        """
        n_samples = self.n_samples if n_samples is None else _n_samples(n_samples)
        d = _direction_arrays(directions)
        extra = {"body": body_array(body)}
        if "dbody" in d:
            extra["dbody"] = np.ascontiguousarray(d["dbody"])
        return dict(
            _core.mean_jacobian(
                self.model,
                _f64("coeffs", coeffs, 2),
                finite_scalar("n", n),
                finite_scalar("beta_r", beta_r),
                finite_scalar("k_L", k_L),
                finite_scalar("k_D", k_D),
                d["dcoeffs"],
                d["dn"],
                d["dbeta_r"],
                d["dk_L"],
                d["dk_D"],
                n_samples,
                bool(with_power),
                bool(parallel),
                **extra,
            )
        )


def mean_jacobian(
    moth: Moth,
    coeffs: ArrayLike,
    n: float,
    beta_r: float,
    directions: dict[str, Any],
    *,
    k_L: float = 1.0,
    k_D: float = 1.0,
    n_samples: int = DEFAULT_N_SAMPLES,
    options: ModelOptions | None = None,
    constants: Constants | None = None,
    aerodynamics: Aerodynamics | None = None,
    with_power: bool = True,
    body: Mapping[str, float] | None = None,
) -> dict[str, Any]:
    """Exact derivatives of the wingstroke means along given directions (docs/model.md 11).

    The kernel's forward mode: at Fourier kinematics ``(coeffs, n, beta_r)`` and trim factors
    ``k_L``, ``k_D``, the derivatives of the mean aerodynamic force and moment, the mean
    inertial force, the mean body drag and the mean powers along each direction
    ``(dcoeffs[j], dn[j], dbeta_r[j], dk_L[j], dk_D[j])`` (e.g. from
    :func:`mothbem.equilibrium.bounds.parameter_directions`).

    Parameters
    ----------
    moth : Moth
        The moth.
    coeffs : array_like, shape (7, 7)
        The kinematics' Fourier coefficients (:meth:`Kinematics.as_array`).
    n : float
        Wingbeat frequency, Hz.
    beta_r : float
        Stroke-plane roll, rad.
    directions : dict
        ``dcoeffs`` (P, 7, 7) and ``dn``, ``dbeta_r``, ``dk_L``, ``dk_D`` (P,): the
        derivative keys are ``d`` and the parameter's name (``dk_l``, ``dk_d`` before 0.2, with
        a DeprecationWarning); optionally ``dbody`` (P, 5), the directions in the body's
        motion :data:`~mothbem.model.motion.BODY_MOTION` ``(v, p, q, r, roll)``.
    k_L : float
        Lift factor, as for :func:`evaluate_batch`.
    k_D : float
        Drag factor, as for :func:`evaluate_batch`.
    n_samples : int
        Samples per wingstroke, as for :func:`evaluate_batch`.
    options : ModelOptions, optional
        Model switches, as for :func:`evaluate_batch`.
    constants : Constants, optional
        Physical constants, as for :func:`evaluate_batch`.
    aerodynamics : Aerodynamics, optional
        The coefficient set, as for :func:`evaluate_batch`.
    with_power : bool
        Also the powers' derivatives, as for :func:`evaluate_batch`.
    body : mapping of str to float, optional
        The body's motion beyond the kinematics' series (docs/model.md section 12): any of
        ``v`` (m/s), ``p``, ``q``, ``r`` (rad/s) and ``roll`` (rad); default all 0.

    Returns
    -------
    dict
        ``outputs`` (the 17 names), ``values`` (17,) and ``jacobian`` (17, P); powers NaN
        (and their rows NaN) without ``with_power`` or where the induced speed is undefined.

    Raises
    ------
    InputError
        Bad inputs (the kernel's checks, before any work), or a direction array of the wrong
        shape.
    """
    kernel = PreparedModel(
        moth,
        n_samples=n_samples,
        options=options,
        constants=constants,
        aerodynamics=aerodynamics,
    )
    return kernel.jacobian(
        coeffs, n, beta_r, directions, k_L=k_L, k_D=k_D, with_power=with_power, body=body
    )


_DIRECTION_KEYS = ("dcoeffs", "dn", "dbeta_r", "dk_L", "dk_D")
#: The derivative keys' old spellings (before 0.2): they work, with a DeprecationWarning.
_RENAMED_DIRECTIONS = {"dk_l": "dk_L", "dk_d": "dk_D"}


def _direction_arrays(directions: Any) -> dict[str, NDArray[np.float64]]:
    """The directions' arrays by :data:`_DIRECTION_KEYS` (old keys renamed, with a warning).

    Raises
    ------
    InputError
        Not a dict, or a key missing or unknown (the message lists the keys).
    """
    if not isinstance(directions, Mapping):
        raise InputError(f"directions must be a dict, got {type(directions).__name__}")
    d = dict(directions)
    for old, new in _RENAMED_DIRECTIONS.items():
        if old in d:
            if new in d:
                raise InputError(f"directions: give {new!r} only ({old!r} is its old spelling)")
            deprecated(f"directions[{old!r}]", f"directions[{new!r}]", "mean_jacobian", 5)
            d[new] = d.pop(old)
    wrong = sorted((set(_DIRECTION_KEYS) ^ set(d)) - {"dbody"})
    if wrong:
        raise InputError(
            f"directions has missing or unknown key(s) {wrong}; it takes {list(_DIRECTION_KEYS)}"
        )
    ndim = {"dcoeffs": 3, "dbody": 2}
    return {k: _f64(f"directions[{k!r}]", d[k], ndim.get(k, 1)) for k in d}


__all__ = ["PreparedModel", "mean_jacobian"]
