"""Evaluate the blade-element model (docs/model.md sections 4-8) through the Rust kernel.

:func:`evaluate` runs one wingstroke and returns time series and means; :func:`evaluate_batch`
runs many parameter sets for one moth in parallel (GIL released) and returns means only: the
trim search's fast path.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mothbem import _core
from mothbem._util.renamed import deprecated
from mothbem._util.validate import finite_array, finite_scalar, names_arg, positive_int
from mothbem.conventions.constants import DEFAULT_N_SAMPLES as DEFAULT_N_SAMPLES  # re-exported
from mothbem.conventions.constants import Constants
from mothbem.exceptions import InputError, UndefinedPowerWarning
from mothbem.geometry.morphology import Body, Moth, Wing
from mothbem.kinematics.series import Kinematics, SampledKinematics
from mothbem.model.aerodynamics import Aerodynamics
from mothbem.model.motion import body_array
from mothbem.model.options import ModelOptions
from mothbem.model.overflow import largest_coefficient, largest_state, named_overflow
from mothbem.model.record import KinematicsRecord, unwrap
from mothbem.model.results import (
    COMPONENTS,
    BatchMeans,
    Component,
    EvaluationResult,
    Power,
    StripForces,
    TermForces,
    residuals,
)

#: The largest sizes the kernel accepts (its own limits, read from it): samples per wingstroke,
#: strips per wing, items per batch, and samples x strips for :func:`strip_forces`. They keep
#: every allocation under about 1 GB; the kernel checks them again.
MAX_SAMPLES: int = _core.MAX_SAMPLES
MAX_STRIPS: int = _core.MAX_STRIPS
MAX_BATCH: int = _core.MAX_BATCH
MAX_STRIP_SAMPLES: int = _core.MAX_STRIP_SAMPLES
#: Samples of all items together of one batch of sampled kinematics.
MAX_BATCH_SAMPLES: int = _core.MAX_BATCH_SAMPLES

_DEFAULT_CONSTANTS = Constants()
_MANDUCA = Aerodynamics.manduca()


def _at_most(name: str, value: int, limit: int, what: str = "") -> None:
    """Raise InputError naming ``name`` when ``value > limit``."""
    if value > limit:
        raise InputError(f"{name} must be <= {limit}, got {value}{what}")


def _n_samples(n_samples: Any) -> int:
    """``n_samples`` as an int in ``[1, MAX_SAMPLES]``, or InputError."""
    n = positive_int("n_samples", n_samples)
    _at_most("n_samples", n, MAX_SAMPLES)
    return n


#: The stand-in body of a wing evaluated alone (``moth=`` a :class:`Wing`): its values reach
#: only the quantities a wing alone does not define (powers, inertia, residuals), which are
#: reported as None or NaN.
_NO_BODY_MASS, _NO_BODY_LENGTH = 1.0, 1.0


def _as_moth(moth: Moth | Wing, hinge: Any) -> tuple[Moth, bool]:
    """``moth``, or a wing alone on a stand-in body at ``hinge``; and whether it has a body.

    Raises
    ------
    InputError
        If ``moth`` is neither a Moth nor a Wing, or ``hinge`` is given with a Moth or invalid.
    """
    if isinstance(moth, Wing):
        h = (0.0, 0.0) if hinge is None else hinge
        body = Body(mass=_NO_BODY_MASS, wing_mass=0.0, length=_NO_BODY_LENGTH, hinge=h)
        return Moth(moth, body), False
    if hinge is not None:
        raise InputError("hinge is for a wing evaluated alone; a Moth's hinge is in its body")
    return moth, True


def _kernel_model(
    moth: Moth,
    constants: Constants | None,
    rho: float | None,
    options: ModelOptions | None,
    aerodynamics: Aerodynamics | None = None,
) -> tuple[Constants, _core.Model]:
    """The one conversion of a moth, constants and switches into the kernel's arguments.

    Parameters
    ----------
    moth : Moth
    constants : Constants or None
        ``None`` for the defaults.
    rho : float or None
        Overrides ``constants.rho`` when given.
    options : ModelOptions or None
        ``None`` for the defaults.
    aerodynamics : Aerodynamics or None
        The coefficient set; ``None`` for the SI's Manduca set.

    Returns
    -------
    Constants
        The constants used (with ``rho`` applied).
    mothbem._core.Model
        The validated kernel input.

    Raises
    ------
    InputError
        If ``moth``, ``constants``, ``options`` or ``aerodynamics`` is not of its type, the wing
        has more than
        ``MAX_STRIPS`` strips, or ``rho`` is not finite and > 0.
    """
    if not isinstance(moth, Moth):
        raise InputError(f"moth must be a mothbem.Moth, got {type(moth).__name__}")
    _at_most("n_strips", moth.wing.n_strips, MAX_STRIPS, " (the wing's strips)")
    if constants is not None and not isinstance(constants, Constants):
        raise InputError(f"constants must be a mothbem.Constants, got {type(constants).__name__}")
    if options is not None and not isinstance(options, ModelOptions):
        raise InputError(f"options must be a mothbem.ModelOptions, got {type(options).__name__}")
    if aerodynamics is not None and not isinstance(aerodynamics, Aerodynamics):
        raise InputError(
            f"aerodynamics must be a mothbem.Aerodynamics, got {type(aerodynamics).__name__}"
        )
    c = constants or _DEFAULT_CONSTANTS
    if rho is not None:
        c = dataclasses.replace(c, rho=rho)
    o = options or ModelOptions()
    b = moth.body
    model = _core.Model(
        moth.wing.strip_table,
        mass=b.mass,
        wing_mass=b.wing_mass,
        length=b.length,
        hinge_x=b.hinge[0],
        hinge_z=b.hinge[1],
        rho=c.rho,
        mu=c.mu,
        g=c.g,
        rho_body=c.rho_body,
        k_induced=c.k_induced,
        added_mass=o.added_mass,
        pitch_rate=o.pitch_rate,
        spanwise_flow=o.spanwise_flow,
        **(aerodynamics._kernel_kwargs() if aerodynamics is not None else {}),
    )
    return c, model


def _total(parts: list[NDArray[np.float64]]) -> NDArray[np.float64]:
    """The sum of the three components' arrays (without ``sum``'s extra ``0 +`` copy)."""
    total = parts[0] + parts[1]
    for p in parts[2:]:
        total += p
    return total


#: Why induced and profile power can be undefined (the text of :class:`UndefinedPowerWarning`,
#: and of a sweep row's message).
UNDEFINED_POWER = (
    "induced and profile power are undefined (no sweep, phi_pp = 0, or a stroke plane at or "
    "past vertical, cos(beta_mean) <= 0)"
)


def warn_undefined_power(defined: bool | NDArray[np.bool_], what: str) -> None:
    """Issue :class:`UndefinedPowerWarning`, explaining why, unless every item is ``defined``.

    Parameters
    ----------
    defined : bool or ndarray of bool
        Whether induced power is defined (per item of a batch).
    what : str
        The caller's name, at the head of the message (the warning points at its caller).
    """
    if not np.all(defined):
        warnings.warn(
            f"{what}: {UNDEFINED_POWER}; they are "
            "reported as NaN. Forces, moments and the other powers are unaffected.",
            UndefinedPowerWarning,
            stacklevel=3,
        )


def _components(raw: _core._Evaluation) -> dict[str, Component]:
    """The three force components of a kernel evaluation, keyed as ``COMPONENTS``."""
    ser = raw["series"]
    comps = {
        "translational": Component(
            force=ser["force_translational"],
            moment=ser["moment_translational"],
            force_mean=raw["force_translational"],
            moment_mean=raw["moment_translational"],
        ),
        "rotational": Component(
            force=ser["force_rotational"],
            moment=ser["moment_rotational"],
            force_mean=raw["force_rotational"],
            moment_mean=raw["moment_rotational"],
        ),
        "added_mass": Component(
            force=ser["force_added_mass"],
            moment=ser["moment_added_mass"],
            force_mean=raw["force_added_mass"],
            moment_mean=raw["moment_added_mass"],
        ),
    }
    return {k: comps[k] for k in COMPONENTS}


def _sampled_states(kinematics: SampledKinematics) -> NDArray[np.float64]:
    """The ``(7, 3, N)`` states of sampled kinematics, contiguous, with ``N <= MAX_SAMPLES``."""
    states = np.ascontiguousarray(kinematics.states, dtype=np.float64)
    _at_most("n_samples", states.shape[-1], MAX_SAMPLES, " (the samples of the kinematics)")
    return states


def _power_flag(with_power: bool | None, has_body: bool) -> bool:
    """``with_power`` resolved: default True with a body, False for a wing alone."""
    if with_power is None:
        return has_body
    if not isinstance(with_power, (bool, np.bool_)):
        raise InputError(f"with_power must be True or False, got {with_power!r}")
    if with_power and not has_body:
        raise InputError(
            "with_power=True needs a body (its mass sets the induced speed): give a Moth, or "
            "with_power=False for a wing alone"
        )
    return bool(with_power)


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
    kinematics, m, applied = resolve(
        kinematics, k_L=k_L, k_D=k_D, n_samples=n_samples, options=options,
        constants=constants, aerodynamics=aerodynamics,
    )  # fmt: skip
    k_L = finite_scalar("k_L", m["k_L"], positive=True)
    k_D = finite_scalar("k_D", m["k_D"], positive=True)
    aerodynamics = m["aerodynamics"]
    if not isinstance(moth, (Moth, Wing)):
        raise InputError(f"moth must be a mothbem.Moth or Wing, got {type(moth).__name__}")
    moth, has_body = _as_moth(moth, hinge)
    with_power = _power_flag(with_power, has_body)
    c, model = _kernel_model(moth, m["constants"], rho, m["options"], aerodynamics)
    with named_overflow(lambda _: _largest_input(kinematics), moth):
        raw, t = _evaluate_one(model, kinematics, k_L, k_D, m["n_samples"], with_power)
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


def _largest_input(kinematics: Any) -> str:
    """The largest input of one evaluation's kinematics, named (for an overflow's message)."""
    if isinstance(kinematics, Kinematics):
        return largest_coefficient(kinematics.as_array(), kinematics.n)
    return largest_state(kinematics.states)


def _largest_item_input(items: Any, i: int | None) -> str:
    """The largest input of batch item ``i`` (of all items when None), named."""
    if len(items) == 1:
        sampled = items[0] if i is None else [items[0][i]]
        return max((largest_state(k.states) for k in sampled), key=len)
    table, n_arr, _ = items
    if i is None:
        i = int(np.argmax(np.abs(table).reshape(len(table), -1).max(axis=1)))
    return largest_coefficient(table[i], float(n_arr[i]))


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
        n_samples = _n_samples(n_samples)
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
        return raw, np.arange(n_samples) * kinematics.period / n_samples
    if isinstance(kinematics, SampledKinematics):
        states = _sampled_states(kinematics)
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

    def body_only(x: NDArray[np.float64]) -> NDArray[np.float64]:
        return x if has_body else np.full_like(x, np.nan)

    return EvaluationResult(
        t=t,
        force=_total([comps[k].force for k in COMPONENTS]),
        moment=_total([comps[k].moment for k in COMPONENTS]),
        force_mean=_total([comps[k].force_mean for k in COMPONENTS]),
        moment_mean=_total([comps[k].moment_mean for k in COMPONENTS]),
        components=comps,
        inertial_force=body_only(ser["inertial_force"]),
        inertial_power=body_only(ser["inertial_power"]),
        mean_abs_inertial_power=float(raw["mean_abs_inertial_power"]) if has_body else np.nan,
        profile_power=ser["profile_power"] if with_power else None,
        parasite_power=ser["parasite_power"] if with_power else None,
        power=power,
        alpha_e_r2=ser["alpha_e_r2"],
        speed_r2=ser["speed_r2"],
        chi_e=ser["chi_e"],
        body_drag=body_only(ser["body_drag"]),
        weight=moth.body.mass * g if has_body else np.nan,
        r2=moth.wing.r2,
        k_L=k_L,
        k_D=k_D,
        meta={"aerodynamics": aerodynamics or _MANDUCA},
    )


def _broadcast(
    name: str, value: float | ArrayLike, size: int, *, positive: bool = False
) -> np.ndarray:
    """``value`` as one entry per batch item (``positive``: each > 0, as trim factors are)."""
    arr = finite_array(name, value, positive=positive)
    if arr.ndim == 0:
        return np.full(size, float(arr))
    if arr.shape != (size,):
        raise InputError(
            f"{name} has shape {arr.shape}; expected a scalar or ({size},) like the batch"
        )
    return np.ascontiguousarray(arr)


def _batch_records(kinematics: Any, given: dict[str, Any]) -> tuple[Any, dict[str, Any]]:
    """A batch's kinematics with its :class:`KinematicsRecord` items unwrapped, and the model
    arguments: per item the records' ``k_L``/``k_D`` where the caller gave none; the records'
    coefficient set, options, constants and samples where the caller gave none, which must
    then be the same in every record.

    Raises
    ------
    InputError
        Two records that carry different values of an argument the caller did not give.
    """
    if kinematics is None or isinstance(kinematics, (str, bytes)):
        return kinematics, given
    if not isinstance(kinematics, Iterable):
        raise InputError(
            "kinematics must be a sequence of Kinematics, KinematicsRecord or SampledKinematics, "
            f"got {type(kinematics).__name__}"
        )
    items = list(kinematics)
    if not any(isinstance(k, KinematicsRecord) for k in items):
        return items, given
    out = dict(given)
    records = [(i, k) for i, k in enumerate(items) if isinstance(k, KinematicsRecord)]
    for key in ("aerodynamics", "options", "constants", "n_samples"):
        if out[key] is not None:
            continue
        values = {i: r.model[key] for i, r in records if key in r.model}
        first = next(iter(values.items()), None)
        for i, v in values.items():
            if first is not None and v != first[1]:
                raise InputError(
                    f"kinematics[{i}] and kinematics[{first[0]}] are records with different "
                    f"{key}: give {key}= to use one for the whole batch"
                )
        if first is not None:
            out[key] = first[1]
    for key in ("k_L", "k_D"):
        if out[key] is None and any(r.model.get(key) is not None for _, r in records):
            out[key] = [
                (k.model.get(key, 1.0) if isinstance(k, KinematicsRecord) else 1.0) for k in items
            ]
    plain = [k.kinematics if isinstance(k, KinematicsRecord) else k for k in items]
    return plain, out


def evaluate_batch(
    moth: Moth | Wing,
    kinematics: Sequence[Kinematics | KinematicsRecord] | Sequence[SampledKinematics] | None = None,
    k_L: float | ArrayLike | None = None,
    k_D: float | ArrayLike | None = None,
    *,
    coeffs: ArrayLike | None = None,
    n: ArrayLike | None = None,
    beta_r: ArrayLike | None = None,
    n_samples: int | None = None,
    options: ModelOptions | None = None,
    constants: Constants | None = None,
    rho: float | None = None,
    with_power: bool | None = None,
    aerodynamics: Aerodynamics | None = None,
    hinge: tuple[float, float] | None = None,
) -> BatchMeans:
    """Wingstroke means for many parameter sets of one moth, in parallel.

    Give either a sequence of :class:`Kinematics` or of :class:`SampledKinematics` (each item
    its own samples, of any harmonic content: measured traces, CFD kinematics; all items of one
    kind), or the raw arrays ``coeffs`` (B, 7, 7), ``n`` (B,) and ``beta_r`` (B,) (the trim's
    path, which avoids building objects). The flight condition is part of each kinematics (its
    ``u`` and ``w``).

    Parameters
    ----------
    moth : Moth or Wing
        As for :func:`evaluate` (a Wing alone: forces and moments only).
    kinematics : sequence of Kinematics, KinematicsRecord or SampledKinematics, optional
        The items. Records (:func:`mothbem.read_kinematics`) bring their trim factors, and
        their coefficient set, options, constants and samples (the same in every record),
        wherever the argument is not given.
    k_L : float or array_like (B,), optional
        Trim factor on lift, one per item or one for all; default 1 (or the records').
    k_D : float or array_like (B,), optional
        Trim factor on drag, one per item or one for all; default 1 (or the records').
    n_samples : int, optional
        Samples per wingstroke of Fourier kinematics (sampled kinematics keep their own);
        default :data:`DEFAULT_N_SAMPLES` (or the records').
    coeffs : array_like (B, 7, 7), optional
        Fourier coefficients of each item (:meth:`Kinematics.as_array`).
    n : array_like (B,), optional
        Wingbeat frequency of each item, Hz.
    beta_r : array_like (B,), optional
        Stroke-plane roll of each item, rad.
    options : ModelOptions, optional
        Model switches, as for :func:`evaluate`.
    constants : Constants, optional
        Physical constants, as for :func:`evaluate`.
    rho : float, optional
        Air density, kg m^-3, as for :func:`evaluate`.
    with_power : bool, optional
        Also compute the powers (the profile loop adds about 15 % to the time); default True
        for a Moth, False for a Wing.
    aerodynamics : Aerodynamics, optional
        The coefficient set (docs/model.md section 4.8); default the SI's Manduca set.
    hinge : (float, float), optional
        For a Wing alone, as for :func:`evaluate`.

    Returns
    -------
    BatchMeans
        For a Wing alone, ``residuals``, ``inertial_force_mean`` and ``body_drag_mean`` are NaN.

    Raises
    ------
    InputError
        If an argument is invalid, or a size is above its limit: more than ``MAX_BATCH`` items,
        ``n_samples`` above ``MAX_SAMPLES``, more than ``MAX_STRIPS`` strips, or sampled
        kinematics of more than ``MAX_BATCH_SAMPLES`` samples in all; or a batch mixing
        Kinematics and SampledKinematics.
    ModelOverflowError
        Inputs so large that the model's arithmetic overflows (an InputError; names the
        series).
    InternalError
        On an internal error of the kernel (a bug: please report it; a RuntimeError).
    """
    if not isinstance(moth, (Moth, Wing)):
        raise InputError(f"moth must be a mothbem.Moth or Wing, got {type(moth).__name__}")
    given: dict[str, Any] = {"k_L": k_L, "k_D": k_D, "n_samples": n_samples, "options": options}
    given.update(constants=constants, aerodynamics=aerodynamics)
    kinematics, m = _batch_records(kinematics, given)
    k_L = 1.0 if m["k_L"] is None else m["k_L"]
    k_D = 1.0 if m["k_D"] is None else m["k_D"]
    aerodynamics = m["aerodynamics"]
    moth, has_body = _as_moth(moth, hinge)
    with_power = _power_flag(with_power, has_body)
    c, model = _kernel_model(moth, m["constants"], rho, m["options"], aerodynamics)
    n_samples = _n_samples(DEFAULT_N_SAMPLES if m["n_samples"] is None else m["n_samples"])
    items = _batch_items(kinematics, coeffs, n, beta_r)
    size = len(items[0]) if isinstance(items[0], list) else items[0].shape[0]
    kl = _broadcast("k_L", k_L, size, positive=True)
    kd = _broadcast("k_D", k_D, size, positive=True)
    with named_overflow(lambda i: _largest_item_input(items, i), moth):
        raw = _run_batch(model, items, kl, kd, n_samples, with_power)
    power: dict[str, NDArray[np.float64]] | None = None
    if with_power:
        warn_undefined_power(raw["induced_defined"], "evaluate_batch")
        power = {k: raw[k] for k in ("profile", "induced", "parasite", "total")}
        power["mean_abs_inertial"] = raw["mean_abs_inertial_power"]
    weight = moth.body.mass * c.g if has_body else np.nan

    def body_only(x: NDArray[np.float64]) -> NDArray[np.float64]:
        return x if has_body else np.full_like(x, np.nan)

    return BatchMeans(
        force_mean=raw["force_mean"],
        moment_mean=raw["moment_mean"],
        residuals=residuals(raw["force_mean"], raw["moment_mean"], weight, moth.wing.r2),
        inertial_force_mean=body_only(raw["inertial_force_mean"]),
        body_drag_mean=body_only(raw["body_drag_mean"]),
        power=power,
    )


_BatchItems = (
    tuple[list[SampledKinematics]]
    | tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]
)


def _batch_items(
    kinematics: Sequence[Kinematics | SampledKinematics] | None,
    coeffs: ArrayLike | None,
    n: ArrayLike | None,
    beta_r: ArrayLike | None,
) -> _BatchItems:
    """A batch's items: ``(sampled,)`` for sampled states, or ``(table, n, beta_r)`` arrays
    for Fourier kinematics (given as objects or as arrays)."""
    if kinematics is not None:
        if coeffs is not None or n is not None or beta_r is not None:
            raise InputError("give either kinematics or coeffs/n/beta_r, not both")
        if isinstance(kinematics, (str, bytes)):
            raise InputError("kinematics must be a sequence of mothbem.Kinematics, got a str")
        if not isinstance(kinematics, Iterable):
            raise InputError(
                f"kinematics must be a sequence of mothbem.Kinematics, got "
                f"{type(kinematics).__name__}"
            )
        kin = list(kinematics)
        if not kin:
            raise InputError("kinematics is an empty batch")
        _at_most("len(kinematics)", len(kin), MAX_BATCH, " (the batch size)")
        kind = SampledKinematics if isinstance(kin[0], SampledKinematics) else Kinematics
        for i, k in enumerate(kin):
            if not isinstance(k, kind):
                raise InputError(
                    f"kinematics[{i}] must be a mothbem.{kind.__name__} like kinematics[0] (a "
                    f"batch is all Kinematics or all SampledKinematics), got {type(k).__name__}"
                )
        if kind is SampledKinematics:
            return ([k for k in kin if isinstance(k, SampledKinematics)],)
        fourier = [k for k in kin if isinstance(k, Kinematics)]
        return (
            np.stack([k.as_array() for k in fourier]),
            np.array([k.n for k in fourier]),
            np.array([k.beta_r for k in fourier]),
        )
    if coeffs is None or n is None or beta_r is None:
        raise InputError("give kinematics, or all of coeffs, n and beta_r")
    table = finite_array("coeffs", coeffs, shape=(None, 7, 7))
    if table.shape[0] == 0:
        raise InputError("coeffs is an empty batch")
    _at_most("len(coeffs)", table.shape[0], MAX_BATCH, " (the batch size)")
    n_arr = _broadcast("n", n, table.shape[0])
    if not (n_arr > 0).all():
        i = int(np.argmin(n_arr > 0))
        raise InputError(f"n must be > 0; entry {i} is {float(n_arr[i])!r}")
    return table, n_arr, _broadcast("beta_r", beta_r, table.shape[0])


def _run_batch(
    model: Any,
    items: _BatchItems,
    kl: NDArray[np.float64],
    kd: NDArray[np.float64],
    n_samples: int,
    with_power: bool,
) -> Any:
    """The kernel's batch call for sampled states or for Fourier kinematics."""
    if len(items) == 1:
        sampled = items[0]
        states = [np.ascontiguousarray(k.states, dtype=np.float64) for k in sampled]
        total = sum(s.shape[-1] for s in states)
        _at_most("the samples of kinematics", total, MAX_BATCH_SAMPLES, " (all items together)")
        return _core.evaluate_batch_states(
            model,
            states,
            np.array([k.period for k in sampled], dtype=np.float64),
            np.array([k.beta_r for k in sampled], dtype=np.float64),
            kl,
            kd,
            with_power,
        )
    table, n_arr, br_arr = items
    return _fourier_batch(model, table, n_arr, br_arr, kl, kd, n_samples, with_power)


def _fourier_batch(
    model: Any,
    table: ArrayLike,
    n: ArrayLike,
    beta_r: ArrayLike,
    kl: ArrayLike,
    kd: ArrayLike,
    n_samples: int,
    with_power: bool,
) -> Any:
    """The kernel's batch call for Fourier kinematics (arrays made contiguous float64).

    Raises
    ------
    InputError
        An array that is not numbers or has the wrong dimensions (named); the kernel's checks
        (its errors are mapped to mothbem's in the bindings).
    """
    return _core.evaluate_batch(
        model,
        _f64("coeffs", table, 3),
        _f64("n", n, 1),
        _f64("beta_r", beta_r, 1),
        _f64("k_L", kl, 1),
        _f64("k_D", kd, 1),
        n_samples,
        with_power,
    )


def _f64(name: str, x: ArrayLike, ndim: int) -> NDArray[np.float64]:
    """``x`` as a contiguous float64 array of ``ndim`` dimensions, or InputError naming it."""
    try:
        a = np.ascontiguousarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be an array of numbers: {exc}") from None
    if a.ndim != ndim:
        raise InputError(f"{name} must have {ndim} dimension(s), got shape {a.shape}")
    return a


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
    ) -> Any:
        """The kernel's raw batch means (a dict of arrays: ``force_mean``, ``moment_mean``,
        ``inertial_force_mean``, ``body_drag_mean``, ...) at ``coeffs`` (B, 7, 7), ``n``,
        ``beta_r``, ``k_L``, ``k_D`` (B,).

        Raises
        ------
        InputError
            The kernel's checks of the arrays (shapes, finiteness, sizes), before any work.
        ModelOverflowError
            The model overflowed (an :class:`InputError` too).
        """
        return _fourier_batch(self.model, coeffs, n, beta_r, k_L, k_D, self.n_samples, with_power)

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
        n_samples = _n_samples(n_samples)
        if n_strips is not None:
            _strip_samples(n_samples, n_strips)
        states = _core.sample_fourier(
            np.ascontiguousarray(kinematics.as_array()), kinematics.n, kinematics.beta_r, n_samples
        )
        return states, kinematics.period, np.arange(n_samples) * kinematics.period / n_samples
    if isinstance(kinematics, SampledKinematics):
        states = _sampled_states(kinematics)
        if n_strips is not None:
            _strip_samples(states.shape[-1], n_strips)
        return states, kinematics.period, kinematics.t
    raise InputError(
        "kinematics must be a mothbem.Kinematics or SampledKinematics, got "
        f"{type(kinematics).__name__}"
    )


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
    k_L = finite_scalar("k_L", k_L, positive=True)
    k_D = finite_scalar("k_D", k_D, positive=True)
    if not isinstance(moth, (Moth, Wing)):
        raise InputError(f"moth must be a mothbem.Moth or Wing, got {type(moth).__name__}")
    moth, _ = _as_moth(moth, hinge)
    _, model = _kernel_model(moth, constants, rho, options, aerodynamics)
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
    k_L = finite_scalar("k_L", k_L, positive=True)
    k_D = finite_scalar("k_D", k_D, positive=True)
    if not isinstance(moth, (Moth, Wing)):
        raise InputError(f"moth must be a mothbem.Moth or Wing, got {type(moth).__name__}")
    moth, _ = _as_moth(moth, hinge)
    aero = aerodynamics if aerodynamics is not None else _MANDUCA
    _, model = _kernel_model(moth, constants, rho, options, aero)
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
