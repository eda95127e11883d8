"""Per-strip and per-term outputs of one wingstroke: :func:`strip_forces` (each strip's lift,
drag, rotational and added-mass force) and :func:`term_forces` (the force and moment split by
coefficient of the set), each one kernel call."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mothbem import _core
from mothbem._util.validate import finite_scalar, names_arg
from mothbem.conventions.constants import DEFAULT_N_SAMPLES, Constants
from mothbem.exceptions import InputError
from mothbem.geometry.morphology import Moth, Wing
from mothbem.kinematics.series import Kinematics, SampledKinematics
from mothbem.model.aerodynamics import Aerodynamics
from mothbem.model.kernel import (
    MANDUCA,
    MAX_STRIP_SAMPLES,
    as_moth,
    checked_n_samples,
    kernel_model,
    sampled_states,
)
from mothbem.model.options import ModelOptions
from mothbem.model.results import StripForces, TermForces


def _strip_samples(n_samples: int, n_strips: int) -> None:
    """Raise InputError when the per-strip arrays would exceed ``MAX_STRIP_SAMPLES`` entries."""
    if n_samples * n_strips > MAX_STRIP_SAMPLES:
        raise InputError(
            f"n_samples x n_strips must be <= {MAX_STRIP_SAMPLES} for per-strip forces, got "
            f"{n_samples} x {n_strips} = {n_samples * n_strips}: lower n_samples"
        )


def _states_of(
    kinematics: Kinematics | SampledKinematics, n_samples: int, n_strips: int | None = None
) -> tuple[NDArray[np.float64], float, NDArray[np.float64]]:
    """Sampled states ``(7, 3, N)``, period and sample times of either kind of kinematics."""
    if isinstance(kinematics, Kinematics):
        n_samples = checked_n_samples(n_samples)
        if n_strips is not None:
            _strip_samples(n_samples, n_strips)
        states = _core.sample_fourier(
            np.ascontiguousarray(kinematics.as_array()), kinematics.n, kinematics.beta_r, n_samples
        )
        return states, kinematics.period, np.arange(n_samples) * kinematics.period / n_samples
    if isinstance(kinematics, SampledKinematics):
        states = sampled_states(kinematics)
        if n_strips is not None:
            _strip_samples(states.shape[-1], n_strips)
        return states, kinematics.period, kinematics.t
    raise InputError(
        "kinematics must be a mothbem.Kinematics or SampledKinematics, got "
        f"{type(kinematics).__name__}"
    )


def _checked(moth: Any, hinge: Any, k_L: Any, k_D: Any) -> tuple[Moth, float, float]:
    """The per-strip and per-term outputs' shared checks: the trim factors, and the moth (a
    Wing gets a body at ``hinge``).

    Raises
    ------
    InputError
        A non-finite or non-positive factor, or not a Moth or Wing.
    """
    k_L = finite_scalar("k_L", k_L, positive=True)
    k_D = finite_scalar("k_D", k_D, positive=True)
    if not isinstance(moth, (Moth, Wing)):
        raise InputError(f"moth must be a mothbem.Moth or Wing, got {type(moth).__name__}")
    moth, _ = as_moth(moth, hinge)
    return moth, k_L, k_D


def strip_forces(
    moth: Moth | Wing,
    kinematics: Kinematics | SampledKinematics,
    k_L: float = 1.0,
    k_D: float = 1.0,
    *,
    n_samples: int = DEFAULT_N_SAMPLES,
    options: ModelOptions | None = None,
    constants: Constants | None = None,
    rho: float | None = None,
    aerodynamics: Aerodynamics | None = None,
    hinge: tuple[float, float] | None = None,
) -> StripForces:
    """Per-strip lift, drag, rotational and added-mass forces of the right wing.

    The same model and arguments as :func:`evaluate` (``aerodynamics`` the coefficient set; a
    Wing alone with ``hinge``); the per-strip arrays are ``(N, S, 3)`` (N samples, S strips),
    so keep ``n_samples`` modest for large wings. The rotational damping, when on, is part of
    ``rotational``; the Wagner factor, when on, multiplies ``lift``.

    Raises
    ------
    InputError
        If an argument is invalid, or a size is above its limit: ``n_samples`` above
        ``MAX_SAMPLES``, more than ``MAX_STRIPS`` strips, or samples x strips above
        ``MAX_STRIP_SAMPLES``.
    ModelOverflowError
        Inputs so large that the model's arithmetic overflows (an InputError; names the
        series).
    InternalError
        On an internal error of the kernel (a bug: please report it; a RuntimeError).
    """
    moth, k_L, k_D = _checked(moth, hinge, k_L, k_D)
    _, model = kernel_model(moth, constants, rho, options, aerodynamics)
    states, period, t = _states_of(kinematics, n_samples, moth.wing.n_strips)
    raw = _core.strip_forces(model, states, period, kinematics.beta_r, k_L, k_D)
    return StripForces(
        t=t,
        r=moth.wing.r,
        lift=raw["lift"],
        drag=raw["drag"],
        rotational=raw["rotational"],
        added_mass=raw["added_mass"],
        alpha_e=raw["alpha_e"],
    )


def term_forces(
    moth: Moth | Wing,
    kinematics: Kinematics | SampledKinematics,
    *,
    aerodynamics: Aerodynamics | None = None,
    terms: Sequence[str] | None = None,
    n_samples: int = DEFAULT_N_SAMPLES,
    k_L: float = 1.0,
    k_D: float = 1.0,
    options: ModelOptions | None = None,
    constants: Constants | None = None,
    rho: float | None = None,
    hinge: tuple[float, float] | None = None,
) -> TermForces:
    """The aerodynamic force and moment split by coefficient, from one kernel call.

    For each linear coefficient of the set (docs/model.md section 4.8), the force and moment of
    both wings (body frame, about the COM) with that coefficient at 1 and all others at 0, from
    per-term strip sums in one pass of the strip loop. The model is linear in every one of
    them, so for the coefficient values ``v_k`` of ``aerodynamics``,
    ``evaluate(...).force == sum_k v_k force[k]`` (to rounding); nothing is left over. The
    trim factors multiply the polar terms. Nonlinear coefficients are not terms: with the
    Wagner delay on, ``"wagner.scale"`` is not in ``names``, and every lift term carries the
    delay factor of that scale.

    Parameters
    ----------
    moth : Moth or Wing
        As for :func:`evaluate` (the terms need no body: a Wing alone with ``hinge``).
    kinematics : Kinematics or SampledKinematics
    aerodynamics : Aerodynamics, optional
        Its polar frequencies ``w``, its Wagner switch and scale and its values (``.values``)
        are used; default the SI's Manduca set.
    terms : sequence of str, optional
        The flat names to return (default all, in :meth:`Aerodynamics.coefficient_names`
        order).
    n_samples
        As for :func:`evaluate`.
    k_L
        As for :func:`evaluate`.
    k_D
        As for :func:`evaluate`.
    options
        As for :func:`evaluate`.
    constants
        As for :func:`evaluate`.
    rho
        As for :func:`evaluate`.
    hinge
        As for :func:`evaluate`.

    Returns
    -------
    TermForces

    Raises
    ------
    InputError
        If an argument is invalid, a name in ``terms`` is unknown (the message lists the known
        ones) or a size is above its limit.
    ModelOverflowError
        Inputs so large that the model's arithmetic overflows (an InputError; names the
        series).
    InternalError
        On an internal error of the kernel (a bug: please report it; a RuntimeError).
    """
    moth, k_L, k_D = _checked(moth, hinge, k_L, k_D)
    aero = aerodynamics if aerodynamics is not None else MANDUCA
    _, model = kernel_model(moth, constants, rho, options, aero)
    states, period, t = _states_of(kinematics, n_samples)
    raw = _core.term_forces(model, states, period, kinematics.beta_r, k_L, k_D)
    names = tuple(raw["names"])
    force, moment, values = raw["force"], raw["moment"], raw["values"]
    if terms is not None:
        wanted = names_arg("terms", terms)
        unknown = [x for x in wanted if x not in names]
        if unknown:
            raise InputError(
                f"terms has unknown name(s) {unknown}; known (linear) terms: {list(names)}"
            )
        idx = [names.index(x) for x in wanted]
        names = tuple(wanted)
        force, moment, values = force[idx], moment[idx], values[idx]
    return TermForces(
        names=names,
        t=t,
        force=force,
        moment=moment,
        values=values,
        aerodynamics=aero,
        wagner_dscale=np.asarray(raw["wagner_dscale"]),
    )


__all__ = ["strip_forces", "term_forces"]
