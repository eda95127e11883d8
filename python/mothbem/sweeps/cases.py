"""One case of a sweep applied to a moth and kinematics.

The order is fixed: the ``swap`` parts come from the donor first
(:func:`mothbem.configurations.configure`); then ``wing_scale`` scales the (possibly swapped)
wing isometrically (:func:`mothbem.geometry.outline.scale_to`: lengths times s, area times
s^2); then ``mass`` sets the total mass (the wing mass kept); then ``n`` and ``beta_r`` replace
the frequency and the stroke-plane roll, and each angle's ``_mean`` and ``_pp`` set its mean
and peak-to-peak with its waveform kept (:func:`mothbem.conventions.fourier.set_mean_pp`), and
``speed`` sets the forward speed (the mean of ``u``, m/s, as
:meth:`mothbem.Kinematics.with_forward_speed`: all else kept); ``k_L`` and ``k_D`` are the
trim factors. The aerodynamic coefficients
(:data:`mothbem.sweeps.grid.COEFFICIENTS`) replace those of the sweep's ``aerodynamics=``
option (default the SI's Manduca set) by :meth:`mothbem.Aerodynamics.with_coefficients`.

:func:`case_moth` is the moth-level part and :func:`case_aerodynamics` the coefficient set
(what cases grouped into one batch share); :func:`case_kinematics` the rest as objects (for a
trim, or a direct check); :func:`batch_arrays` the same for many cases at once as the batch
kernel's arrays.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mothbem.configurations import configure
from mothbem.conventions.fourier import set_mean_pp
from mothbem.exceptions import InputError
from mothbem.geometry.morphology import Body, Moth
from mothbem.geometry.outline import scale_to
from mothbem.kinematics.series import ANGLES, VARIABLES, Kinematics
from mothbem.model.aerodynamics import Aerodynamics
from mothbem.sweeps.grid import COEFFICIENTS

#: The row of ``u`` in a kinematics' coefficient table (its mean: the forward speed).
_U = VARIABLES.index("u")

#: The parameters that change the moth (or, through a swap, the base kinematics).
MOTH_LEVEL: tuple[str, ...] = ("swap", "wing_scale", "mass")

#: The parameters that cases of one batch call must share: the moth-level ones and the
#: aerodynamic coefficients (a batch call has one coefficient set).
BATCH_LEVEL: tuple[str, ...] = (*MOTH_LEVEL, *COEFFICIENTS)


def _given(case: Mapping[str, Any], name: str) -> bool:
    v = case.get(name)
    if v is None:
        return False
    return not (isinstance(v, float) and math.isnan(v))


def case_moth(
    moth: Moth,
    kin: Kinematics,
    case: Mapping[str, Any],
    donor: tuple[Moth, Kinematics] | None = None,
) -> tuple[Moth, Kinematics]:
    """The moth and base kinematics of ``case``'s moth-level parameters (:data:`MOTH_LEVEL`).

    Parameters
    ----------
    moth : Moth
        The sweep's base.
    kin : Kinematics
        The sweep's base.
    case : mapping
        Parameter values (missing or NaN: not varied); ``swap`` as ``"a+b"`` or a tuple.
    donor : (Moth, Kinematics), optional
        Needed when ``case`` swaps parts.

    Returns
    -------
    (Moth, Kinematics)

    Raises
    ------
    InputError
        A swap without a donor, ``wing_scale`` not > 0, or a mass that leaves no body mass.
    """
    swap = case.get("swap") or ""
    parts = tuple(swap.split("+")) if isinstance(swap, str) else tuple(swap)
    parts = tuple(p for p in parts if p)
    if parts:
        if donor is None:
            raise InputError("swap needs donor=(moth, kinematics) in the sweep's options")
        c = configure((moth, kin), donor, parts)
        moth, kin = c.moth.replace(name=moth.name), c.kinematics
    if _given(case, "wing_scale"):
        s = float(case["wing_scale"])
        if not (math.isfinite(s) and s > 0):
            raise InputError(f"wing_scale must be > 0, got {s!r}")
        w = moth.wing
        moth = moth.replace(wing=scale_to(w, length=w.length * s, area=w.area * s * s))
    if _given(case, "mass"):
        b = moth.body
        body = Body(mass=float(case["mass"]), wing_mass=b.wing_mass, length=b.length, hinge=b.hinge)
        moth = moth.replace(body=body)
    return moth, kin


def case_aerodynamics(
    aerodynamics: Aerodynamics | None, case: Mapping[str, Any]
) -> Aerodynamics | None:
    """The coefficient set of ``case``: ``aerodynamics`` (None: the SI's Manduca set) with the
    case's coefficients (:data:`~mothbem.sweeps.grid.COEFFICIENTS`) replaced; ``aerodynamics``
    itself when the case gives none.

    Raises
    ------
    InputError
        A coefficient value :meth:`mothbem.Aerodynamics.with_coefficients` refuses.
    """
    changes = {k: float(case[k]) for k in COEFFICIENTS if _given(case, k)}
    if not changes:
        return aerodynamics
    return (aerodynamics or Aerodynamics()).with_coefficients(changes)


def check_coefficients(aerodynamics: Aerodynamics | None, cols: Mapping[str, Any]) -> None:
    """Raise for a varied coefficient value the coefficient set refuses (before any work).

    Each coefficient is checked on its own (:meth:`~mothbem.Aerodynamics.with_coefficients`
    checks each value independently of the others), once a distinct value.

    Raises
    ------
    InputError
        Naming ``vary[name]`` and why (e.g. ``wagner.scale`` not > 0).
    """
    for name in (k for k in COEFFICIENTS if k in cols):
        for v in dict.fromkeys(np.asarray(cols[name], dtype=float).tolist()):
            try:
                case_aerodynamics(aerodynamics, {name: v})
            except InputError as exc:
                raise InputError(f"vary[{name!r}] = {v!r}: {exc}") from None


def _check_kinematic(kin: Kinematics, case: Mapping[str, Any]) -> None:
    if _given(case, "n") and not float(case["n"]) > 0:
        raise InputError(f"n must be > 0, got {float(case['n'])!r}")
    for v in ANGLES:
        name = f"{v}_pp"
        if _given(case, name):
            pp = float(case[name])
            if pp < 0:
                raise InputError(f"{name} must be >= 0, got {pp!r}")
            if pp != 0 and kin.pp(v) == 0:
                raise InputError(f"{name}: {v} is constant in the kinematics: no waveform to scale")


def case_kinematics(
    kin: Kinematics, case: Mapping[str, Any], k_L: float = 1.0, k_D: float = 1.0
) -> tuple[Kinematics, float, float]:
    """``kin`` with ``case``'s kinematic parameters, and the case's ``k_L``, ``k_D``.

    Parameters
    ----------
    kin : Kinematics
        The case's base kinematics (after :func:`case_moth`).
    case : mapping
        Parameter values (missing or NaN: not varied).
    k_L : float
        The trim factors where the case does not give them.
    k_D : float
        The trim factors where the case does not give them.

    Returns
    -------
    (Kinematics, float, float)

    Raises
    ------
    InputError
        ``n`` not > 0, a negative peak-to-peak, or a peak-to-peak for a constant series.
    """
    _check_kinematic(kin, case)
    n = float(case["n"]) if _given(case, "n") else None
    beta_r = float(case["beta_r"]) if _given(case, "beta_r") else None
    out = kin.replace(n=n, beta_r=beta_r) if (n is not None or beta_r is not None) else kin
    for v in ANGLES:
        mean = float(case[f"{v}_mean"]) if _given(case, f"{v}_mean") else None
        pp = float(case[f"{v}_pp"]) if _given(case, f"{v}_pp") else None
        if mean is not None or pp is not None:
            out = out.with_mean_pp(v, mean, pp)
    if _given(case, "speed"):  # the sweep checks the speeds' plausibility once, not a case
        u = np.array(out.as_array()[_U], dtype=float)
        u[0] = float(case["speed"])
        out = out.replace(coeffs={"u": u})
    kl = float(case["k_L"]) if _given(case, "k_L") else float(k_L)
    kd = float(case["k_D"]) if _given(case, "k_D") else float(k_D)
    return out, kl, kd


def batch_arrays(
    kin: Kinematics,
    cols: Mapping[str, NDArray[Any]],
    k_L: float = 1.0,
    k_D: float = 1.0,
) -> dict[str, NDArray[np.float64]]:
    """The batch kernel's arrays for the cases ``cols`` on base kinematics ``kin``.

    The same numbers, bit for bit, as :func:`case_kinematics` case by case (the same
    :func:`~mothbem.conventions.fourier.set_mean_pp`, elementwise). The cases must be valid
    (see :func:`check_rows`).

    Returns
    -------
    dict
        ``coeffs`` (B, 7, 7), ``n``, ``beta_r``, ``k_L``, ``k_D`` (B,).
    """
    size = len(next(iter(cols.values())))
    table0 = np.array(kin.as_array(), dtype=float)
    coeffs = np.broadcast_to(table0, (size, 7, 7)).copy()
    for i, v in enumerate(ANGLES):
        mean_c, pp_c = cols.get(f"{v}_mean"), cols.get(f"{v}_pp")
        if mean_c is None and pp_c is None:
            continue
        pp0 = kin.pp(v)
        mean = np.full(size, table0[i, 0]) if mean_c is None else np.asarray(mean_c, float)
        pp = np.full(size, pp0) if pp_c is None else np.asarray(pp_c, float)
        coeffs[:, i] = set_mean_pp(table0[i], mean, pp, pp0=pp0)
    if cols.get("speed") is not None:
        coeffs[:, _U, 0] = np.asarray(cols["speed"], dtype=float)

    def col(name: str, default: float) -> NDArray[np.float64]:
        c = cols.get(name)
        return np.full(size, float(default)) if c is None else np.asarray(c, dtype=float)

    return {
        "coeffs": coeffs,
        "n": col("n", kin.n),
        "beta_r": col("beta_r", kin.beta_r),
        "k_L": col("k_L", k_L),
        "k_D": col("k_D", k_D),
    }


def check_rows(kin: Kinematics, cols: Mapping[str, NDArray[Any]]) -> list[str | None]:
    """For each case, None if its kinematic parameters are valid on ``kin``, else why not."""
    size = len(next(iter(cols.values())))
    names = [k for k in cols if k == "n" or k.endswith("_pp")]
    out: list[str | None] = [None] * size
    if not names:
        return out
    for j in range(size):
        try:
            _check_kinematic(kin, {k: cols[k][j] for k in names})
        except InputError as exc:
            out[j] = str(exc)
    return out


def error_message(exc: BaseException) -> str:
    """The ``message`` of a failed case: the error's type and text."""
    return f"{type(exc).__name__}: {exc}"


def halt_callback(halted: threading.Event | None) -> Callable[[dict[str, int]], None] | None:
    """A trim callback that stops the search (as Ctrl-C would) once ``halted`` is set."""
    if halted is None:
        return None

    def check(_info: dict[str, int]) -> None:
        if halted.is_set():
            raise KeyboardInterrupt

    return check


__all__ = [
    "BATCH_LEVEL",
    "MOTH_LEVEL",
    "batch_arrays",
    "case_aerodynamics",
    "case_kinematics",
    "case_moth",
    "check_coefficients",
    "check_rows",
    "error_message",
    "halt_callback",
]
