"""Evaluate the blade-element model (docs/model.md sections 4-8) through the Rust kernel.

:func:`evaluate` runs one wingstroke and returns time series and means; :func:`evaluate_batch`
runs many parameter sets for one moth in parallel (GIL released) and returns means only: the
trim search's fast path.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike

from mothbem import _core
from mothbem._util.validate import finite_array, finite_scalar, positive_int
from mothbem.conventions.constants import Constants
from mothbem.exceptions import InputError, UndefinedPowerWarning
from mothbem.geometry.morphology import Moth
from mothbem.kinematics.series import Kinematics, SampledKinematics
from mothbem.model.results import (
    COMPONENTS,
    BatchMeans,
    Component,
    EvaluationResult,
    Power,
    StripForces,
    residuals,
)

#: Default number of samples per wingstroke, chosen by the convergence study in
#: ``benches/convergence.py`` (table in the README): on the ten Table S6 kinematics with the
#: example wing, every N >= 384 keeps the mean force within 0.1 % of its N = 4096 value (worst
#: 2.7e-4 at 512, Actias luna; 256 misses it at 1.4e-3). Convergence is only ~1/N, not spectral: the SI's lift
#: direction flips sign where the airflow crosses the wing plane with spanwise flow present,
#: and alpha_r folds at 90 deg. 512 is the first power of two past that threshold.
DEFAULT_N_SAMPLES = 512


@dataclass(frozen=True)
class ModelOptions:
    """The three model switches of docs/model.md section 4.

    Parameters
    ----------
    added_mass : {"potential_flow", "as_printed"}
        Added-mass pitch term: ``h alpha_h'' c^2`` (potential flow of a plate pitching about its
        axis, default) or the SI's printed ``+ alpha_h'' c^3 / 4``.
    pitch_rate : {"planar", "exact"}
        ``alpha_h' = alpha' - beta'`` (the SI's, default) or the exact rate at which the chord
        turns about the span axis, ``alpha' + Omega . y_w``.
    spanwise_flow : {"kept", "removed"}
        Keep the spanwise airflow in |V|, the angle of attack and the drag direction (the SI's,
        default), or drop it from the aerodynamic forces (profile power always uses the full
        airflow).
    """

    added_mass: Literal["potential_flow", "as_printed"] = "potential_flow"
    pitch_rate: Literal["planar", "exact"] = "planar"
    spanwise_flow: Literal["kept", "removed"] = "kept"

    def __post_init__(self) -> None:
        for name, allowed in (
            ("added_mass", ("potential_flow", "as_printed")),
            ("pitch_rate", ("planar", "exact")),
            ("spanwise_flow", ("kept", "removed")),
        ):
            if getattr(self, name) not in allowed:
                raise InputError(f"{name} must be one of {allowed}, got {getattr(self, name)!r}")

    @classmethod
    def as_printed(cls) -> ModelOptions:
        """The SI as printed: printed added-mass term, planar pitch rate, spanwise flow kept."""
        return cls(added_mass="as_printed", pitch_rate="planar", spanwise_flow="kept")

    def _args(self) -> tuple[str, str, str]:
        return (self.added_mass, self.pitch_rate, self.spanwise_flow)


def _moth_args(moth: Moth) -> tuple:
    if not isinstance(moth, Moth):
        raise InputError(f"moth must be a mothbem.Moth, got {type(moth).__name__}")
    w, b = moth.wing, moth.body
    return (w.r, w.c, w.e, w.dr, (b.mass, b.wing_mass, b.length, b.hinge[0], b.hinge[1]))


_DEFAULT_CONSTANTS = Constants()


def _total(parts: list) -> Any:
    """The sum of the three components' arrays (without ``sum``'s extra ``0 +`` copy)."""
    total = parts[0] + parts[1]
    for p in parts[2:]:
        total += p
    return total


def _const_args(constants: Constants | None, rho: float | None) -> tuple[Constants, tuple]:
    c = constants or _DEFAULT_CONSTANTS
    if rho is not None:
        c = Constants(rho=rho, mu=c.mu, g=c.g, rho_body=c.rho_body, k_induced=c.k_induced)
    return c, (c.rho, c.mu, c.g, c.rho_body, c.k_induced)


def _warn_undefined(defined: bool | np.ndarray, what: str) -> None:
    if not np.all(defined):
        warnings.warn(
            f"{what}: induced and profile power are undefined (no sweep, phi_pp = 0, "
            "or a stroke plane at or past vertical, cos(beta_mean) <= 0); they are "
            "reported as NaN. Forces, moments and the other powers are unaffected.",
            UndefinedPowerWarning,
            stacklevel=3,
        )


def evaluate(
    moth: Moth,
    kinematics: Kinematics | SampledKinematics,
    k_L: float = 1.0,
    k_D: float = 1.0,
    *,
    n_samples: int = DEFAULT_N_SAMPLES,
    options: ModelOptions | None = None,
    constants: Constants | None = None,
    rho: float | None = None,
) -> EvaluationResult:
    """Forces, moments and power of both wings over one wingstroke.

    Parameters
    ----------
    moth : Moth
        Wing strips, masses, body length and hinge.
    kinematics : Kinematics or SampledKinematics
        Fourier kinematics (sampled in Rust at ``n_samples`` phases) or sampled states.
    k_L, k_D : float
        Trim factors on the lift and drag coefficients [7]-[8].
    n_samples : int
        Samples per wingstroke for Fourier kinematics (ignored for sampled states).
    options : ModelOptions, optional
        Model switches; default potential-flow added mass, planar pitch rate, spanwise kept.
    constants : Constants, optional
        Air density, viscosity, g, body density, induced-power factor.
    rho : float, optional
        Shorthand to override the air density, kg m^-3.

    Returns
    -------
    EvaluationResult
    """
    k_L = finite_scalar("k_L", k_L)
    k_D = finite_scalar("k_D", k_D)
    opts = options or ModelOptions()
    c, cargs = _const_args(constants, rho)
    margs = _moth_args(moth)
    if isinstance(kinematics, Kinematics):
        n_samples = positive_int("n_samples", n_samples)
        raw = _core.evaluate_fourier(
            *margs,
            np.ascontiguousarray(kinematics.as_array()),
            kinematics.n,
            kinematics.beta_r,
            k_L,
            k_D,
            n_samples,
            cargs,
            *opts._args(),
        )
        t = np.arange(n_samples) * kinematics.period / n_samples
    elif isinstance(kinematics, SampledKinematics):
        raw = _core.evaluate_states(
            *margs,
            np.ascontiguousarray(kinematics.states),
            kinematics.period,
            kinematics.beta_r,
            k_L,
            k_D,
            cargs,
            *opts._args(),
        )
        t = kinematics.t
    else:
        raise InputError(
            "kinematics must be a mothbem.Kinematics or SampledKinematics, got "
            f"{type(kinematics).__name__}"
        )
    _warn_undefined(raw["induced_defined"], "evaluate")
    ser = raw["series"]
    comps = {
        k: Component(
            force=ser[f"force_{k}"],
            moment=ser[f"moment_{k}"],
            force_mean=raw[f"force_{k}"],
            moment_mean=raw[f"moment_{k}"],
        )
        for k in COMPONENTS
    }
    force = _total([comps[k].force for k in COMPONENTS])
    moment = _total([comps[k].moment for k in COMPONENTS])
    power = Power(
        profile=raw["profile"],
        induced=raw["induced"],
        parasite=raw["parasite"],
        total=raw["total"],
        mean_abs_inertial=raw["mean_abs_inertial_power"],
        mass=moth.body.mass,
        induced_defined=bool(raw["induced_defined"]),
        induced_speed=raw["induced_speed"],
        induced_speed_hover=raw["induced_speed_hover"],
        reynolds=raw["reynolds"],
        cd_profile=raw["cd_profile"],
        profile_lift=raw["profile_lift"],
    )
    return EvaluationResult(
        t=t,
        force=force,
        moment=moment,
        force_mean=_total([comps[k].force_mean for k in COMPONENTS]),
        moment_mean=_total([comps[k].moment_mean for k in COMPONENTS]),
        components=comps,
        inertial_force=ser["inertial_force"],
        inertial_power=ser["inertial_power"],
        mean_abs_inertial_power=float(raw["mean_abs_inertial_power"]),
        profile_power=ser["profile_power"],
        parasite_power=ser["parasite_power"],
        power=power,
        alpha_e_r2=ser["alpha_e_r2"],
        speed_r2=ser["speed_r2"],
        chi_e=ser["chi_e"],
        body_drag=ser["body_drag"],
        weight=moth.body.mass * c.g,
        r2=moth.wing.r2,
        k_L=k_L,
        k_D=k_D,
    )


def _broadcast(name: str, value: float | ArrayLike, size: int) -> np.ndarray:
    arr = finite_array(name, value)
    if arr.ndim == 0:
        return np.full(size, float(arr))
    if arr.shape != (size,):
        raise InputError(
            f"{name} has shape {arr.shape}; expected a scalar or ({size},) like the batch"
        )
    return np.ascontiguousarray(arr)


def evaluate_batch(
    moth: Moth,
    kinematics: Sequence[Kinematics] | None = None,
    k_L: float | ArrayLike = 1.0,
    k_D: float | ArrayLike = 1.0,
    *,
    coeffs: ArrayLike | None = None,
    n: ArrayLike | None = None,
    beta_r: ArrayLike | None = None,
    n_samples: int = DEFAULT_N_SAMPLES,
    options: ModelOptions | None = None,
    constants: Constants | None = None,
    rho: float | None = None,
    with_power: bool = True,
) -> BatchMeans:
    """Wingstroke means for many parameter sets of one moth, in parallel.

    Give either a sequence of :class:`Kinematics`, or the raw arrays ``coeffs`` (B, 7, 7),
    ``n`` (B,) and ``beta_r`` (B,) (the trim's path, which avoids building objects). The flight
    condition is part of each kinematics (its ``u`` and ``w``).

    Parameters
    ----------
    k_L, k_D : float or array_like (B,)
        Trim factors, one per item or one for all.
    with_power : bool
        Also compute the powers (the profile loop adds about 15 % to the time).

    Returns
    -------
    BatchMeans
    """
    opts = options or ModelOptions()
    c, cargs = _const_args(constants, rho)
    margs = _moth_args(moth)
    if kinematics is not None:
        if coeffs is not None or n is not None or beta_r is not None:
            raise InputError("give either kinematics or coeffs/n/beta_r, not both")
        kin = list(kinematics)
        if not kin:
            raise InputError("kinematics is an empty batch")
        for i, k in enumerate(kin):
            if not isinstance(k, Kinematics):
                raise InputError(
                    f"kinematics[{i}] must be a mothbem.Kinematics, got {type(k).__name__}"
                )
        table = np.stack([k.as_array() for k in kin])
        n_arr = np.array([k.n for k in kin])
        br_arr = np.array([k.beta_r for k in kin])
    else:
        if coeffs is None or n is None or beta_r is None:
            raise InputError("give kinematics, or all of coeffs, n and beta_r")
        table = finite_array("coeffs", coeffs, shape=(None, 7, 7))
        if table.shape[0] == 0:
            raise InputError("coeffs is an empty batch")
        n_arr = _broadcast("n", n, table.shape[0])
        if not (n_arr > 0).all():
            i = int(np.argmin(n_arr > 0))
            raise InputError(f"n must be > 0; entry {i} is {float(n_arr[i])!r}")
        br_arr = _broadcast("beta_r", beta_r, table.shape[0])
    size = table.shape[0]
    kl = _broadcast("k_L", k_L, size)
    kd = _broadcast("k_D", k_D, size)
    n_samples = positive_int("n_samples", n_samples)
    raw = _core.evaluate_batch(
        *margs,
        np.ascontiguousarray(table),
        n_arr,
        br_arr,
        kl,
        kd,
        n_samples,
        cargs,
        *opts._args(),
        bool(with_power),
    )
    power = None
    if with_power:
        _warn_undefined(raw["induced_defined"], "evaluate_batch")
        power = {k: raw[k] for k in ("profile", "induced", "parasite", "total")}
        power["mean_abs_inertial"] = raw["mean_abs_inertial_power"]
    return BatchMeans(
        force_mean=raw["force_mean"],
        moment_mean=raw["moment_mean"],
        residuals=residuals(
            raw["force_mean"], raw["moment_mean"], moth.body.mass * c.g, moth.wing.r2
        ),
        inertial_force_mean=raw["inertial_force_mean"],
        body_drag_mean=raw["body_drag_mean"],
        power=power,
    )


def strip_forces(
    moth: Moth,
    kinematics: Kinematics | SampledKinematics,
    k_L: float = 1.0,
    k_D: float = 1.0,
    *,
    n_samples: int = DEFAULT_N_SAMPLES,
    options: ModelOptions | None = None,
    constants: Constants | None = None,
    rho: float | None = None,
) -> StripForces:
    """Per-strip lift, drag, rotational and added-mass forces of the right wing.

    The same model and arguments as :func:`evaluate`; the per-strip arrays are ``(N, S, 3)``
    (N samples, S strips), so keep ``n_samples`` modest for large wings.
    """
    k_L = finite_scalar("k_L", k_L)
    k_D = finite_scalar("k_D", k_D)
    opts = options or ModelOptions()
    _, cargs = _const_args(constants, rho)
    margs = _moth_args(moth)
    if isinstance(kinematics, Kinematics):
        n_samples = positive_int("n_samples", n_samples)
        states = _core.sample_fourier(
            np.ascontiguousarray(kinematics.as_array()), kinematics.n, kinematics.beta_r, n_samples
        )
        period, t = kinematics.period, np.arange(n_samples) * kinematics.period / n_samples
    elif isinstance(kinematics, SampledKinematics):
        states, period, t = np.ascontiguousarray(kinematics.states), kinematics.period, kinematics.t
    else:
        raise InputError(
            "kinematics must be a mothbem.Kinematics or SampledKinematics, got "
            f"{type(kinematics).__name__}"
        )
    raw = _core.strip_forces(
        *margs, states, period, kinematics.beta_r, k_L, k_D, cargs, *opts._args()
    )
    return StripForces(
        t=t,
        r=moth.wing.r,
        lift=raw["lift"],
        drag=raw["drag"],
        rotational=raw["rotational"],
        added_mass=raw["added_mass"],
        alpha_e=raw["alpha_e"],
    )


__all__ = [
    "DEFAULT_N_SAMPLES",
    "UndefinedPowerWarning",
    "ModelOptions",
    "evaluate",
    "evaluate_batch",
    "strip_forces",
]
