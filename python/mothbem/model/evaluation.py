"""Evaluate the blade-element model (docs/model.md sections 4-8) through the Rust kernel.

:func:`evaluate` runs one wingstroke and returns time series and means. The other entry points
live beside it and are re-exported here: :func:`evaluate_batch` (:mod:`mothbem.model.batch`:
many parameter sets for one moth in parallel, means only, the trim search's fast path),
:func:`strip_forces` and :func:`term_forces` (:mod:`mothbem.model.outputs`), the kernel's
limits and the conversion (:mod:`mothbem.model.kernel`), :class:`PreparedModel` and
:func:`mean_jacobian` (:mod:`mothbem.model.prepared`).
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mothbem import _core
from mothbem._util.validate import finite_scalar
from mothbem.conventions.constants import DEFAULT_N_SAMPLES as DEFAULT_N_SAMPLES  # re-exported
from mothbem.conventions.constants import Constants
from mothbem.exceptions import InputError, ModelOverflowError, UndefinedPowerWarning
from mothbem.geometry.morphology import Moth, Wing
from mothbem.kinematics.series import Kinematics, SampledKinematics
from mothbem.model.aerodynamics import Aerodynamics
from mothbem.model.batch import evaluate_batch
from mothbem.model.kernel import (
    MANDUCA,
    MAX_BATCH,
    MAX_BATCH_SAMPLES,
    MAX_SAMPLES,
    MAX_STRIP_SAMPLES,
    MAX_STRIPS,
    UNDEFINED_POWER,
    as_moth,
    checked_n_samples,
    kernel_model,
    power_flag,
    sampled_states,
    warn_undefined_power,
)
from mothbem.model.options import ModelOptions
from mothbem.model.outputs import strip_forces, term_forces
from mothbem.model.overflow import largest_coefficient, largest_state, overflow_error
from mothbem.model.prepared import PreparedModel, mean_jacobian
from mothbem.model.record import KinematicsRecord, unwrap
from mothbem.model.results import (
    COMPONENTS,
    Component,
    EvaluationResult,
    Power,
)


def _components(raw: _core._Evaluation) -> dict[str, Component]:
    """The three force components of a kernel evaluation, keyed as ``COMPONENTS``."""
    ser: Any = raw["series"]
    r: Any = raw
    return {
        name: Component(force=ser[f], moment=ser[m], force_mean=r[f], moment_mean=r[m])
        for name, f, m in _COMPONENT_KEYS
    }


#: Each component's name and the kernel's keys of its force and moment (series and means).
_COMPONENT_KEYS = tuple((c, f"force_{c}", f"moment_{c}") for c in COMPONENTS)


def evaluate(
    moth: Moth | Wing,
    kinematics: Kinematics | SampledKinematics | KinematicsRecord,
    k_L: float | None = None,
    k_D: float | None = None,
    *,
    n_samples: int | None = None,
    options: ModelOptions | None = None,
    constants: Constants | None = None,
    rho: float | None = None,
    aerodynamics: Aerodynamics | None = None,
    with_power: bool | None = None,
    hinge: tuple[float, float] | None = None,
) -> EvaluationResult:
    """Forces, moments and power of both wings over one wingstroke.

    Parameters
    ----------
    moth : Moth or Wing
        Wing strips, masses, body length and hinge. A :class:`Wing` alone evaluates the
        aerodynamic forces without a body (no mass or length needed; ``hinge`` places it):
        forces and moments are those of any moth with that wing and hinge, while the powers,
        inertial force and power, body drag (NaN) and residuals (an error) are not defined.
    kinematics : Kinematics, SampledKinematics or KinematicsRecord
        Fourier kinematics (sampled in Rust at ``n_samples`` phases) or sampled states; or a
        record (:func:`mothbem.read_kinematics`, :meth:`TrimResult.kinematics_record`), whose
        trim factors, coefficient set, options, constants and samples apply wherever the
        argument below is not given (``result.meta["applied"]`` names them).
    k_L : float, optional
        Trim factor on the lift coefficient [7]; default 1 (or the record's).
    k_D : float, optional
        Trim factor on the drag coefficient [8]; default 1 (or the record's).
    n_samples : int, optional
        Samples per wingstroke for Fourier kinematics (ignored for sampled states); default
        :data:`DEFAULT_N_SAMPLES` (or the record's).
    options : ModelOptions, optional
        Model switches; default potential-flow added mass, planar pitch rate, spanwise kept (or
        the record's).
    constants : Constants, optional
        Air density, viscosity, g, body density, induced-power factor (default
        ``Constants()``, or the record's).
    rho : float, optional
        Shorthand to override the air density, kg m^-3.
    aerodynamics : Aerodynamics, optional
        The coefficient set (docs/model.md section 4.8); default the SI's Manduca set (or the
        record's).
    with_power : bool, optional
        Compute the aerodynamic powers (default True for a Moth, False for a Wing). False skips
        the profile-power loop: forces, moments and the inertial terms are identical, and
        ``power``, ``profile_power`` and ``parasite_power`` are None.
    hinge : (float, float), optional
        For a Wing alone: the hinge relative to the COM, ``(x_l, z_l)`` in the body-long frame,
        m (default the origin). Not allowed with a Moth.

    Returns
    -------
    EvaluationResult

    Raises
    ------
    InputError
        If an argument is invalid, or a size is above its limit: ``n_samples`` above
        ``MAX_SAMPLES`` (also the samples of sampled kinematics) or more than ``MAX_STRIPS``
        strips; or ``with_power=True`` for a Wing alone.
    ModelOverflowError
        Inputs so large that the model's arithmetic overflows (an InputError; names the
        series).
    InternalError
        On an internal error of the kernel (a bug: please report it; a RuntimeError).
    """
    applied: tuple[str, ...] = ()
    if isinstance(kinematics, KinematicsRecord):
        kinematics, m, applied = resolve(
            kinematics, k_L=k_L, k_D=k_D, n_samples=n_samples, options=options,
            constants=constants, aerodynamics=aerodynamics,
        )  # fmt: skip
        k_L, k_D, n_samples = m["k_L"], m["k_D"], m["n_samples"]
        options, constants, aerodynamics = m["options"], m["constants"], m["aerodynamics"]
    k_L = 1.0 if k_L is None else finite_scalar("k_L", k_L, positive=True)
    k_D = 1.0 if k_D is None else finite_scalar("k_D", k_D, positive=True)
    if not isinstance(moth, (Moth, Wing)):
        raise InputError(f"moth must be a mothbem.Moth or Wing, got {type(moth).__name__}")
    moth, has_body = as_moth(moth, hinge)
    with_power = power_flag(with_power, has_body)
    c, model = kernel_model(moth, constants, rho, options, aerodynamics)
    n_samples = DEFAULT_N_SAMPLES if n_samples is None else n_samples
    try:
        raw, t = _evaluate_one(model, kinematics, k_L, k_D, n_samples, with_power)
    except ModelOverflowError as exc:
        raise overflow_error(exc, lambda _: _largest_input(kinematics), moth) from None
    power = _power(raw, moth.body.mass) if with_power else None
    res = _single_result(raw, t, power, moth, has_body, c.g, k_L, k_D, aerodynamics)
    res.meta["applied"] = applied
    return res


def resolve(kinematics: Any, **given: Any) -> tuple[Any, dict[str, Any], tuple[str, ...]]:
    """The kinematics of a :class:`~mothbem.model.record.KinematicsRecord` (or the kinematics
    given) and the model arguments: the caller's where given (not None), else the record's,
    else ``k_L = k_D = 1`` and :data:`DEFAULT_N_SAMPLES` (the others stay None: the functions'
    own defaults); and the names taken from the record."""
    kinematics, out, _, applied = unwrap(kinematics, given)
    for key, default in (("k_L", 1.0), ("k_D", 1.0), ("n_samples", DEFAULT_N_SAMPLES)):
        if key in out and out[key] is None:
            out[key] = default
    return kinematics, out, applied


@functools.lru_cache(maxsize=16)
def _sample_indices(n_samples: int) -> NDArray[np.float64]:
    """``0, 1, ..., n_samples - 1`` as floats (read-only: shared), for the sample times."""
    out = np.arange(n_samples, dtype=np.float64)
    out.setflags(write=False)
    return out


def _largest_input(kinematics: Any) -> str:
    """The largest input of one evaluation's kinematics, named (for an overflow's message)."""
    if isinstance(kinematics, Kinematics):
        return largest_coefficient(kinematics.as_array(), kinematics.n)
    return largest_state(kinematics.states)


def _evaluate_one(
    model: Any,
    kinematics: Kinematics | SampledKinematics,
    k_L: float,
    k_D: float,
    n_samples: int,
    with_power: bool,
) -> tuple[Any, NDArray[np.float64]]:
    """One kernel evaluation: its raw result and the sample times."""
    if isinstance(kinematics, Kinematics):
        n_samples = checked_n_samples(n_samples)
        raw = _core.evaluate_fourier(
            model,
            np.ascontiguousarray(kinematics.as_array()),
            kinematics.n,
            kinematics.beta_r,
            k_L,
            k_D,
            n_samples,
            with_power,
        )
        t = _sample_indices(n_samples) * kinematics.period
        t /= n_samples
        return raw, t
    if isinstance(kinematics, SampledKinematics):
        states = sampled_states(kinematics)
        raw = _core.evaluate_states(
            model, states, kinematics.period, kinematics.beta_r, k_L, k_D, with_power
        )
        return raw, kinematics.t
    raise InputError(
        "kinematics must be a mothbem.Kinematics or SampledKinematics, got "
        f"{type(kinematics).__name__}"
    )


def _power(raw: Any, mass: float) -> Power:
    """The aerodynamic powers of one evaluation (warning where induced power is undefined)."""
    warn_undefined_power(raw["induced_defined"], "evaluate")
    return Power(
        profile=raw["profile"],
        induced=raw["induced"],
        parasite=raw["parasite"],
        total=raw["total"],
        mean_abs_inertial=raw["mean_abs_inertial_power"],
        mass=mass,
        induced_defined=bool(raw["induced_defined"]),
        induced_speed=raw["induced_speed"],
        induced_speed_hover=raw["induced_speed_hover"],
        reynolds=raw["reynolds"],
        cd_profile=raw["cd_profile"],
        profile_lift=raw["profile_lift"],
    )


def _single_result(
    raw: Any,
    t: NDArray[np.float64],
    power: Power | None,
    moth: Moth,
    has_body: bool,
    g: float,
    k_L: float,
    k_D: float,
    aerodynamics: Aerodynamics | None,
) -> EvaluationResult:
    """The result object of one evaluation (body terms NaN for a wing alone)."""
    ser = raw["series"]
    comps = _components(raw)
    with_power = power is not None
    if has_body:
        inertial_force, inertial_power = ser["inertial_force"], ser["inertial_power"]
        body_drag, weight = ser["body_drag"], moth.body.mass * g
        mean_abs = float(raw["mean_abs_inertial_power"])
    else:
        inertial_force = np.full_like(ser["inertial_force"], np.nan)
        inertial_power = np.full_like(ser["inertial_power"], np.nan)
        body_drag, weight, mean_abs = np.full_like(ser["body_drag"], np.nan), np.nan, np.nan
    return EvaluationResult(
        t=t,
        force=ser["force"],  # the kernel's (translational + rotational) + added mass
        moment=ser["moment"],
        force_mean=raw["force_mean"],
        moment_mean=raw["moment_mean"],
        components=comps,
        inertial_force=inertial_force,
        inertial_power=inertial_power,
        mean_abs_inertial_power=mean_abs,
        profile_power=ser["profile_power"] if with_power else None,
        parasite_power=ser["parasite_power"] if with_power else None,
        power=power,
        alpha_e_r2=ser["alpha_e_r2"],
        speed_r2=ser["speed_r2"],
        chi_e=ser["chi_e"],
        body_drag=body_drag,
        weight=weight,
        r2=moth.wing.r2,
        k_L=k_L,
        k_D=k_D,
        meta={"aerodynamics": aerodynamics or MANDUCA},
    )


__all__ = [
    "DEFAULT_N_SAMPLES",
    "PreparedModel",
    "MAX_BATCH",
    "MAX_SAMPLES",
    "MAX_STRIPS",
    "MAX_STRIP_SAMPLES",
    "MAX_BATCH_SAMPLES",
    "UNDEFINED_POWER",
    "UndefinedPowerWarning",
    "ModelOptions",
    "evaluate",
    "evaluate_batch",
    "mean_jacobian",
    "resolve",
    "strip_forces",
    "term_forces",
    "warn_undefined_power",
]
