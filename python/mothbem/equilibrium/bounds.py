"""The trim unknowns and their bounds (docs/model.md section 9).

:data:`PARAMETERS` names the fourteen unknowns; :func:`resolve_space` turns a caller's bounds and
fixed set into a :class:`ParameterSpace`: the free parameters, their bounds (observed ranges, or
:data:`DEFAULT_BOX` / :data:`DEFAULT_K_BOUNDS` where none are given), the start and the reference
point, and the map between parameter vectors and the normalised [0, 1] coordinates the search
works in.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mothbem._util.renamed import renamed
from mothbem._util.validate import finite_scalar, names_arg
from mothbem.exceptions import InputError
from mothbem.kinematics.series import VARIABLES, Kinematics

Array = NDArray[np.float64]


#: The trim unknowns, in the order of parameter vectors (Hz for ``n``, rad for angles).
PARAMETERS: tuple[str, ...] = (
    "n",
    "beta_r",
    "chi_mean",
    "chi_pp",
    "beta_mean",
    "beta_pp",
    "phi_mean",
    "phi_pp",
    "alpha_mean",
    "alpha_pp",
    "theta_mean",
    "theta_pp",
    "k_L",
    "k_D",
)


#: Held at their start values unless freed: Table S4's chi_pp and beta_pp equal the recorded
#: series' p-p for every species (docs/model.md section 9).
DEFAULT_FIXED: frozenset[str] = frozenset({"chi_pp", "beta_pp"})


#: Trim-factor bounds, docs/model.md section 9. The SI's text gives k_D in [0.6, 1.4] and k_L in
#: [0.5, 2], but five species in Table S4 have k_D > 1.4 (AF at 2.000) while every k_L lies in
#: 0.604-1.152: the text's ranges are swapped. These defaults are consistent with the table.
DEFAULT_K_BOUNDS: dict[str, tuple[float, float]] = {"k_L": (0.6, 1.4), "k_D": (0.5, 2.0)}


#: Default box around the start for kinematic parameters the caller gives no bounds for:
#: ``("rel", f)`` is ``start * (1 -/+ f)``, ``("abs", d)`` is ``start -/+ d`` (rad). This is a
#: convenience, NOT the species' observed range: pass the observed per-wingstroke min/max
#: (e.g. ``KinematicsSet.bounds`` of the kinematics pipeline) to trim as the SI does.
DEFAULT_BOX: dict[str, tuple[str, float]] = {
    "n": ("rel", 0.15),
    "beta_r": ("abs", math.radians(10.0)),
    "chi_mean": ("abs", math.radians(10.0)),
    "chi_pp": ("rel", 0.25),
    "beta_mean": ("abs", math.radians(10.0)),
    "beta_pp": ("rel", 0.25),
    "phi_mean": ("abs", math.radians(10.0)),
    "phi_pp": ("rel", 0.25),
    "alpha_mean": ("abs", math.radians(10.0)),
    "alpha_pp": ("rel", 0.25),
    "theta_mean": ("abs", math.radians(5.0)),
    "theta_pp": ("rel", 0.25),
}


#: Angular parameters (shown in degrees in tables).
ANGULAR: frozenset[str] = frozenset(PARAMETERS[1:12])


#: Position of each parameter in a parameter vector.
INDEX: dict[str, int] = {p: i for i, p in enumerate(PARAMETERS)}


#: Parameter indices of the mean and p-p of the angle rows of the (7, 7) table, in VARIABLES
#: order (chi, beta, phi, theta, alpha).
MEAN_INDEX = np.array([INDEX[f"{v}_mean"] for v in VARIABLES[:5]])
PP_INDEX = np.array([INDEX[f"{v}_pp"] for v in VARIABLES[:5]])


def parameter_directions(table: Array, pp: Array, names: Iterable[str]) -> dict[str, Array]:
    """How each trim unknown moves the kernel's inputs: the derivatives of the (7, 7) table,
    ``n``, ``beta_r``, ``k_L`` and ``k_D`` with respect to each of ``names``.

    A mean moves its series' ``a0``; a p-p scales its series' harmonics
    (:func:`mothbem.conventions.fourier.set_mean_pp`), so its direction is the harmonics
    divided by the p-p. The map is linear in every unknown but the p-p's own, which enters
    only through this quotient, so these are exact at any point.

    Parameters
    ----------
    table : ndarray, shape (7, 7)
        The coefficient table at the point.
    pp : ndarray, shape (5,)
        The exact p-p of its first five series (chi, beta, phi, theta, alpha).
    names : iterable of str
        Unknowns of :data:`PARAMETERS`.

    Returns
    -------
    dict
        ``dcoeffs`` (P, 7, 7), ``dn``, ``dbeta_r``, ``dk_L``, ``dk_D`` (P,).

    Raises
    ------
    InputError
        An unknown name, or a p-p of a constant series (nothing to scale).
    """
    names = list(names)
    unknown = [n for n in names if n not in INDEX]
    if unknown:
        raise InputError(f"unknown parameter(s) {unknown}; known: {list(PARAMETERS)}")
    size = len(names)
    out: dict[str, Array] = {"dcoeffs": np.zeros((size, 7, 7))}
    out.update({k: np.zeros(size) for k in ("dn", "dbeta_r", "dk_L", "dk_D")})
    scalar = {"n": "dn", "beta_r": "dbeta_r", "k_L": "dk_L", "k_D": "dk_D"}
    for j, name in enumerate(names):
        if name in scalar:
            out[scalar[name]][j] = 1.0
            continue
        var, kind = name.rsplit("_", 1)
        v = VARIABLES.index(var)
        if kind == "mean":
            out["dcoeffs"][j, v, 0] = 1.0
        elif pp[v] == 0.0:
            raise InputError(f"{name}: {var} is constant (p-p 0); its p-p has no waveform to scale")
        else:
            out["dcoeffs"][j, v, 1:] = table[v, 1:] / pp[v]
    return out


def start_vector(kin: Kinematics, k_L: float, k_D: float) -> Array:
    """The (14,) parameter vector of ``kin`` with trim factors ``k_L``, ``k_D``."""
    s = np.empty(len(PARAMETERS))
    s[INDEX["n"]] = kin.n
    s[INDEX["beta_r"]] = kin.beta_r
    for v in VARIABLES[:5]:
        s[INDEX[f"{v}_mean"]] = kin.mean(v)
        s[INDEX[f"{v}_pp"]] = kin.pp(v)
    s[INDEX["k_L"]] = k_L
    s[INDEX["k_D"]] = k_D
    return s


@renamed(kin="kinematics")
def default_bounds(kinematics: Kinematics) -> dict[str, tuple[float, float]]:
    """The default box (:data:`DEFAULT_BOX`, :data:`DEFAULT_K_BOUNDS`) around ``kinematics``.

    A convenience for trying the search, not the species' observed range.

    Parameters
    ----------
    kinematics : Kinematics
        The kinematics the box is centred on (``kin=`` before 0.2).

    Returns
    -------
    dict of str to (float, float)
        Bounds of all fourteen :data:`PARAMETERS` (Hz, rad, dimensionless k).
    """
    s = start_vector(kinematics, 1.0, 1.0)
    out: dict[str, tuple[float, float]] = {}
    for name, (kind, f) in DEFAULT_BOX.items():
        v = s[INDEX[name]]
        out[name] = (v * (1 - f), v * (1 + f)) if kind == "rel" else (v - f, v + f)
    out.update(DEFAULT_K_BOUNDS)
    return out


def check_bounds(bounds: Mapping[str, Any] | None) -> dict[str, tuple[float, float]]:
    """Validate a caller's ``bounds`` mapping; returns ``name -> (lo, hi)`` as floats.

    Raises
    ------
    InputError
        Not a mapping, an unknown name, not a pair, not finite, ``lo > hi``, a frequency bound
        not above 0 or a negative p-p bound (the message names the entry).
    """
    if bounds is None:
        return {}
    if not isinstance(bounds, Mapping):
        raise InputError(
            f"bounds must be a mapping of parameter name -> (lo, hi), got {type(bounds).__name__}"
        )
    out = {}
    for name, b in bounds.items():
        if name not in INDEX:
            raise InputError(
                f"bounds has unknown parameter {name!r}; expected some of {list(PARAMETERS)}"
            )
        try:
            lo, hi = b
        except (TypeError, ValueError):
            raise InputError(f"bounds[{name!r}] must be a pair (lo, hi), got {b!r}") from None
        lo = finite_scalar(f"bounds[{name!r}] lower", lo)
        hi = finite_scalar(f"bounds[{name!r}] upper", hi)
        if lo > hi:
            raise InputError(f"bounds[{name!r}]: lower {lo!r} > upper {hi!r}")
        if name == "n" and not lo > 0:
            raise InputError(f"bounds['n']: the frequency's lower bound must be > 0, got {lo!r}")
        if name.endswith("_pp") and lo < 0:
            raise InputError(
                f"bounds[{name!r}]: a peak-to-peak cannot be negative, lower bound {lo!r}"
            )
        out[name] = (lo, hi)
    return out


def check_fixed(fixed: Iterable[str] | str | None) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The (free, fixed) parameter names, each in :data:`PARAMETERS` order.

    Raises
    ------
    InputError
        ``fixed`` names an unknown parameter, or fixes all of them.
    """
    if fixed is None:
        fixed_set = set(DEFAULT_FIXED)
    else:
        fixed_set = set(names_arg("fixed", fixed, one=True))
        unknown = sorted(fixed_set - set(PARAMETERS))
        if unknown:
            raise InputError(
                f"fixed has unknown parameter(s) {unknown}; expected some of {list(PARAMETERS)}"
            )
    free = tuple(p for p in PARAMETERS if p not in fixed_set)
    if not free:
        raise InputError("fixed: every parameter is fixed: nothing to trim")
    return free, tuple(p for p in PARAMETERS if p in fixed_set)


#: Bounds observed over fewer wingstrokes than this are likely too narrow for a trim: ``trim``
#: warns (``bounds_count=``) and suggests a ``bounds_margin``.
MIN_BOUND_WINGSTROKES = 10


def widen_bounds(
    bounds: Mapping[str, tuple[float, float]], margin: float
) -> dict[str, tuple[float, float]]:
    """``bounds`` widened by ``margin`` times each bound's width on both sides.

    ``(lo, hi)`` becomes ``(lo - margin (hi - lo), hi + margin (hi - lo))``; a peak-to-peak's
    lower bound stops at 0 (a p-p cannot be negative). A zero-width bound stays as it is.

    Parameters
    ----------
    bounds : mapping of str to (float, float)
        Checked bounds (:func:`check_bounds`).
    margin : float
        A fraction of each width, >= 0 (0: unchanged).

    Returns
    -------
    dict of str to (float, float)

    Raises
    ------
    InputError
        ``margin`` negative or not finite; the frequency's widened lower bound not above 0 (the
        message gives the largest margin that keeps it positive).
    """
    margin = finite_scalar("bounds_margin", margin)
    if margin < 0:
        raise InputError(f"bounds_margin must be >= 0 (a fraction of each width), got {margin!r}")
    out = {}
    for name, (lo, hi) in bounds.items():
        d = margin * (hi - lo)
        new_lo, new_hi = lo - d, hi + d
        if name.endswith("_pp"):
            new_lo = max(new_lo, 0.0)
        if name == "n" and not new_lo > 0:
            raise InputError(
                f"bounds_margin={margin!r} takes the frequency's lower bound to {new_lo!r} Hz "
                f"(<= 0); use bounds_margin < {lo / (hi - lo):.4g}"
            )
        out[name] = (new_lo, new_hi)
    return out


@dataclass(frozen=True, eq=False)
class ParameterSpace:
    """The free parameters, their bounds, and the start and reference points.

    Attributes
    ----------
    start : ndarray, shape (14,)
        The start's parameter vector (fixed parameters keep these values).
    ref : ndarray, shape (14,)
        The reference of the distance: the start, with ``k_L = k_D = 1``.
    free_names : tuple of str
        Free and fixed parameters, in :data:`PARAMETERS` order.
    fixed_names : tuple of str
        Free and fixed parameters, in :data:`PARAMETERS` order.
    free : ndarray of int
        Indices of the free parameters in a parameter vector.
    lo : ndarray
        Bounds of the free parameters.
    hi : ndarray
        Bounds of the free parameters.
    bounds : dict of str to (float, float)
        The same, by name.
    defaulted : frozenset of str
        Free parameters whose bounds came from :data:`DEFAULT_BOX`.
    clipped : tuple of str
        Free parameters whose start lies outside its bounds (allowed with ``clip_start``).
    """

    start: Array
    ref: Array
    free_names: tuple[str, ...]
    fixed_names: tuple[str, ...]
    free: NDArray[np.intp]
    lo: Array
    hi: Array
    bounds: dict[str, tuple[float, float]]
    defaulted: frozenset[str]
    clipped: tuple[str, ...]

    @cached_property
    def width(self) -> Array:
        """``hi - lo`` of the free parameters (read-only; computed once: the trim's every
        call reads it)."""
        w = self.hi - self.lo
        w.setflags(write=False)
        return w

    @property
    def size(self) -> int:
        """Number of free parameters."""
        return int(self.free.size)

    def normalise(self, p: Array) -> Array:
        """Normalised coordinates of the free entries of (..., 14) parameter vectors."""
        return (p[..., self.free] - self.lo) / self.width

    def full(self, x: Array) -> Array:
        """(B, 14) full parameter vectors from (B, k) normalised free parameters."""
        x = np.atleast_2d(x)
        p = np.empty((x.shape[0], self.start.size))
        p[:] = self.start
        p[:, self.free] = self.lo + x * self.width
        return p

    def distance(self, p: Array) -> Array:
        """Normalised distance of (B, 14) parameter vectors from the reference, (B,)."""
        p = np.atleast_2d(p)
        d = (p[:, self.free] - self.ref[self.free]) / self.width
        return np.sqrt(np.sum(d**2, axis=1))


def resolve_space(
    kin: Kinematics,
    *,
    bounds: Mapping[str, Any] | None,
    fixed: Iterable[str] | str | None,
    k_L: float,
    k_D: float,
    clip_start: bool,
) -> ParameterSpace:
    """The :class:`ParameterSpace` of a trim of ``kin`` (flight condition already applied).

    Raises
    ------
    InputError
        Bad ``bounds`` or ``fixed`` (see :func:`check_bounds`, :func:`check_fixed`); a free p-p
        whose series is constant; a zero-width bound; a start outside its bounds without
        ``clip_start``.
    """
    free_names, fixed_names = check_fixed(fixed)
    given = check_bounds(bounds)
    start = start_vector(kin, k_L, k_D)
    for pname, v in zip((f"{v}_pp" for v in VARIABLES[:5]), start[PP_INDEX]):
        if pname in free_names and v == 0.0:
            raise InputError(
                f"{pname} is free but the start's {pname[:-3]} series is constant "
                f"(p-p 0): its p-p cannot be set by scaling; fix it or give the "
                f"series a waveform"
            )
    box = default_bounds(kin)
    chosen = {p: given.get(p, box[p]) for p in free_names}
    defaulted = frozenset(p for p in free_names if p not in given and p not in DEFAULT_K_BOUNDS)
    clipped = tuple(p for p in free_names if _outside(p, chosen[p], start, clip_start))
    free = np.array([INDEX[p] for p in free_names])
    ref = start.copy()
    ref[INDEX["k_L"]] = 1.0
    ref[INDEX["k_D"]] = 1.0
    return ParameterSpace(
        start=start,
        ref=ref,
        free_names=free_names,
        fixed_names=fixed_names,
        free=free,
        lo=np.array([chosen[p][0] for p in free_names]),
        hi=np.array([chosen[p][1] for p in free_names]),
        bounds=chosen,
        defaulted=defaulted,
        clipped=clipped,
    )


def _outside(pname: str, b: tuple[float, float], start: Array, clip_start: bool) -> bool:
    """Whether the start of ``pname`` lies outside its bounds ``b`` (an error unless clipping)."""
    lo, hi = b
    if not hi > lo:
        raise InputError(
            f"bounds[{pname!r}] has zero width ({lo!r}, {hi!r}); add {pname!r} to fixed instead"
        )
    v = start[INDEX[pname]]
    if lo <= v <= hi:
        return False
    if not clip_start:
        unit = "Hz" if pname == "n" else ("" if pname.startswith("k_") else "rad")
        raise InputError(
            f"start value of {pname!r} ({v!r} {unit}) is outside its "
            f"bounds ({lo!r}, {hi!r}); widen the bounds, change the start, "
            f"or pass clip_start=True"
        )
    return True


__all__ = [
    "PARAMETERS",
    "DEFAULT_FIXED",
    "DEFAULT_K_BOUNDS",
    "DEFAULT_BOX",
    "ANGULAR",
    "MIN_BOUND_WINGSTROKES",
    "ParameterSpace",
    "default_bounds",
    "parameter_directions",
    "widen_bounds",
    "resolve_space",
]
