"""The conversion of a moth, its constants and the model switches into the Rust kernel's input,
the kernel's size limits, and the argument checks every entry point shares (docs/model.md
sections 4-8)."""

from __future__ import annotations

import dataclasses
import threading
import warnings
import weakref
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mothbem import _core
from mothbem._util.validate import positive_int
from mothbem.conventions.constants import Constants
from mothbem.exceptions import InputError, UndefinedPowerWarning
from mothbem.geometry.morphology import Body, Moth, Wing
from mothbem.kinematics.series import SampledKinematics
from mothbem.model.aerodynamics import Aerodynamics
from mothbem.model.options import ModelOptions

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
#: The SI's Manduca coefficient set, the default of every entry point.
MANDUCA = Aerodynamics.manduca()


def at_most(name: str, value: int, limit: int, what: str = "") -> None:
    """Raise InputError naming ``name`` when ``value > limit``."""
    if value > limit:
        raise InputError(f"{name} must be <= {limit}, got {value}{what}")


def checked_n_samples(n_samples: Any) -> int:
    """``n_samples`` as an int in ``[1, MAX_SAMPLES]``, or InputError."""
    n = positive_int("n_samples", n_samples)
    at_most("n_samples", n, MAX_SAMPLES)
    return n


#: The stand-in body of a wing evaluated alone (``moth=`` a :class:`Wing`): its values reach
#: only the quantities a wing alone does not define (powers, inertia, residuals), which are
#: reported as None or NaN.
_NO_BODY_MASS, _NO_BODY_LENGTH = 1.0, 1.0


def as_moth(moth: Moth | Wing, hinge: Any) -> tuple[Moth, bool]:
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


def kernel_model(
    moth: Moth,
    constants: Constants | None,
    rho: float | None,
    options: ModelOptions | None,
    aerodynamics: Aerodynamics | None = None,
) -> tuple[Constants, _core.Model]:
    """The one conversion of a moth, constants and switches into the kernel's arguments.

    The last few conversions are kept (by the identity of ``moth`` and of the settings
    objects, and ``rho``'s value; all of them frozen): a repeated call with the same objects,
    as ``mb.evaluate`` in a loop makes, returns the model already built.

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
    key = _cache_key(moth, constants, rho, options, aerodynamics)
    if key is not None:
        hit = _CACHE.get(key)  # one dict read: atomic
        if hit is not None and hit[0]() is moth:
            return hit[1], hit[2]
    c, model = _convert(moth, constants, rho, options, aerodynamics)
    if key is not None:
        with _CACHE_LOCK:
            while len(_CACHE) >= _CACHE_SIZE:
                del _CACHE[next(iter(_CACHE))]
            # the settings held too: while they are, their ids in the key cannot be reused
            _CACHE[key] = (weakref.ref(moth), c, model, constants, options, aerodynamics)
    return c, model


#: The last few conversions (:func:`kernel_model`), by the identity of the moth and the
#: settings objects: all are frozen (the wing's arrays read-only), so the same objects make
#: the same kernel input. The moth is held weakly (checked alive and the same on a hit), the
#: settings strongly (so their ids stay theirs).
_CACHE: dict[tuple[Any, ...], tuple[Any, ...]] = {}
_CACHE_SIZE = 8
_CACHE_LOCK = threading.Lock()


def _cache_key(
    moth: Any, constants: Any, rho: Any, options: Any, aerodynamics: Any
) -> tuple[Any, ...] | None:
    """The cache key of a conversion, or None where it is not cached (not exactly a Moth, a
    ``rho`` that is not a plain float)."""
    if type(moth) is not Moth or not (rho is None or type(rho) is float):
        return None
    return (id(moth), id(constants), rho, id(options), id(aerodynamics))


def _convert(
    moth: Moth,
    constants: Constants | None,
    rho: float | None,
    options: ModelOptions | None,
    aerodynamics: Aerodynamics | None,
) -> tuple[Constants, _core.Model]:
    """:func:`kernel_model` without its cache."""
    if not isinstance(moth, Moth):
        raise InputError(f"moth must be a mothbem.Moth, got {type(moth).__name__}")
    at_most("n_strips", moth.wing.n_strips, MAX_STRIPS, " (the wing's strips)")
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
    if defined is True or (defined is not False and np.all(defined)):
        return
    warnings.warn(
        f"{what}: {UNDEFINED_POWER}; they are "
        "reported as NaN. Forces, moments and the other powers are unaffected.",
        UndefinedPowerWarning,
        stacklevel=3,
    )


def sampled_states(kinematics: SampledKinematics) -> NDArray[np.float64]:
    """The ``(7, 3, N)`` states of sampled kinematics, contiguous, with ``N <= MAX_SAMPLES``."""
    states = np.ascontiguousarray(kinematics.states, dtype=np.float64)
    at_most("n_samples", states.shape[-1], MAX_SAMPLES, " (the samples of the kinematics)")
    return states


def power_flag(with_power: bool | None, has_body: bool) -> bool:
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


def fourier_batch(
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
        f64("coeffs", table, 3),
        f64("n", n, 1),
        f64("beta_r", beta_r, 1),
        f64("k_L", kl, 1),
        f64("k_D", kd, 1),
        n_samples,
        with_power,
    )


def f64(name: str, x: ArrayLike, ndim: int) -> NDArray[np.float64]:
    """``x`` as a contiguous float64 array of ``ndim`` dimensions, or InputError naming it."""
    try:
        a = np.ascontiguousarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be an array of numbers: {exc}") from None
    if a.ndim != ndim:
        raise InputError(f"{name} must have {ndim} dimension(s), got shape {a.shape}")
    return a


__all__ = [
    "MANDUCA",
    "MAX_BATCH",
    "MAX_BATCH_SAMPLES",
    "MAX_SAMPLES",
    "MAX_STRIPS",
    "MAX_STRIP_SAMPLES",
    "UNDEFINED_POWER",
    "as_moth",
    "at_most",
    "checked_n_samples",
    "f64",
    "fourier_batch",
    "kernel_model",
    "power_flag",
    "sampled_states",
    "warn_undefined_power",
]
