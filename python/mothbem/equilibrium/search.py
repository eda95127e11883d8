"""Trim search: bounded, multi-start search for force and moment equilibrium (docs/model.md section 9).

The model's wingstroke-mean forces from a species' averaged kinematics are close to, but not
exactly in, equilibrium. The trim search adjusts the kinematics and the trim factors ``k_L``,
``k_D`` within bounds until the three dimensionless residuals of docs/model.md section 9 vanish:

``eps1 = F_x/(m_t g)``, ``eps2 = F_z/(m_t g) + 1``, ``eps3 = M_y/(m_t g r2)``,

cost ``G = eps1^2 + eps2^2 + eps3^2``. A *zero* is a parameter set with every ``|eps_i| <= tol``
(default 0.01, Table S4's criterion).

Unknowns
--------
Fourteen named parameters (:data:`PARAMETERS`), Hz and rad:

``n, beta_r, chi_mean, chi_pp, beta_mean, beta_pp, phi_mean, phi_pp, alpha_mean, alpha_pp,
theta_mean, theta_pp, k_L, k_D``.

``*_mean`` and ``*_pp`` are the mean and peak-to-peak of a waveform. Setting them follows
docs/model.md section 2: ``x'(t) = mean' + (pp'/pp0) (x(t) - a0)``, i.e. ``a0 = mean'`` and every
harmonic scaled by ``pp'/pp0``, with ``pp0`` the peak-to-peak of the start kinematics' series
(computed once per trim). The waveform's shape and phase are kept. By default the twelve the SI
trims are free and ``chi_pp``, ``beta_pp`` are held at their start values (``fixed=``).

The flight condition (``u``, ``w``) is not an unknown: ``condition="recorded"`` keeps the
kinematics' own ``u(t)``, ``w(t)``; a number ``U`` sets the mean forward speed (``u``'s a0 = U,
its harmonics and ``w`` unchanged; the SI uses 2 m/s).

Search
------
Multi-start local solves from points spread over the bounds (a scrambled Sobol sequence, or
Latin hypercube, seeded; the first start is the given kinematics itself), each on parameters
normalised to [0, 1] by their bounds, until ``n_zeros`` zeros are found or the budget
(``max_starts``, ``max_evaluations``, ``max_time``) ends.

* ``method="least_squares"`` (default): :func:`scipy.optimize.least_squares` on the three
  residuals with bounds, its ``"dogbox"`` algorithm (a rectangular trust region; variables at
  a bound leave the step). The problem is under-determined (3 equations, up to 14 unknowns),
  which Gauss-Newton handles well: each step heads for the nearest point of the
  9-or-more-dimensional zero set, and a start typically reaches ``|eps| < 1e-5`` in 4-6
  Jacobians. (``"trf"``, scipy's default, took about six times as many evaluations on the
  example moth: its scaling by the distance to the bounds shortens the steps near them.) The
  Jacobian is by finite differences, all its points evaluated in ONE batched, parallel kernel
  call (forward: ``n_free`` points, reusing the residuals at the current point; central:
  ``2 n_free``).
* ``method="nelder-mead"``: bounded Nelder-Mead (:func:`scipy.optimize.minimize`,
  ``method="Nelder-Mead"`` with bounds, adaptive parameters) on the cost ``G``, for comparison
  with the SI's ``fminsearchbnd``. One kernel evaluation per function call, so it is slow.
* ``method="closest"``: the least-squares multi-start, then a constrained solve for the
  *closest equilibrium*: minimise the distance below subject to ``eps = 0`` within the bounds
  (:func:`scipy.optimize.minimize`, SLSQP, constraint Jacobian from one batched kernel call),
  started from the reference point and from the nearest multi-start zeros.
  :attr:`TrimResult.comparison` compares its answer with the multi-start pick.

Several starts run at once on a thread pool (``n_workers``, default the kernel's thread count);
the kernel releases the GIL and each call is itself parallel over its batch. Measured on two
cores (``benches/bench_trim.py``): least squares gains ~15 % from a second worker (its
Jacobian batches already fill both cores; the single-point steps between them do not);
Nelder-Mead, all single-point calls, runs 1.6 times faster with two. Results are collected in
start order, and the zeros counted are those of the first starts, so the answer does not depend
on thread timing or ``n_workers``: the same seed gives the same answer. (The evaluation count
may differ slightly: starts still running when the last zero is found are cut short.)

A local solve stops as soon as any point it evaluates has every ``|eps_i| <= solve_tol``
(default ``tol / 1000``), or when the solver itself converges.

Choosing
--------
Among the zeros the one nearest to the reference is chosen, by the normalised distance

``D = sqrt( sum_{free i} ((p_i - p_ref,i) / (hi_i - lo_i))^2 )``

where ``p_ref`` is the start kinematics (the species' mean) for kinematic parameters and 1 for
``k_L`` and ``k_D``, and ``[lo_i, hi_i]`` the bounds. Fixed parameters do not count. A species
that does not trim is reported with the lowest-cost point found, ``trimmed=False``.

Force terms
-----------
Aerodynamic forces only by default (docs/model.md section 9). ``body_drag=True`` adds the body's
parasite drag force, ``-1/2 rho C_D,b S_b |V_b| V_b`` with ``C_D,b``, ``S_b`` and ``chi_e`` of
docs/model.md section 7 (the force whose power is the parasite power), acting at the COM (no
moment); body lift is not included. ``inertial=True`` adds the wings' inertial force of docs/model.md
section 6 (both wings). Its wingstroke mean is zero by construction, so it changes the residuals
by round-off only; docs/model.md defines no inertial moment, so none is added to ``eps3``. Both
extra terms are the kernel's (the batch returns their means).

Interrupting
------------
Ctrl-C (KeyboardInterrupt) during a search stops it and returns what was found so far, with
``interrupted=True``; starts cut short contribute the best point they had evaluated.
"""

from __future__ import annotations

import csv
import io
import math
import os
import sys
import threading
import time
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray
from scipy import optimize
from scipy.stats import qmc

from mothbem import _core
from mothbem._util.files import atomic_write_text
from mothbem._util.validate import finite_scalar, positive_int
from mothbem.conventions.constants import Constants
from mothbem.exceptions import InputError, TrimWarning
from mothbem.geometry.morphology import Moth
from mothbem.kinematics.series import VARIABLES, Kinematics
from mothbem.model.evaluation import DEFAULT_N_SAMPLES, ModelOptions, evaluate_batch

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


_IDX = {p: i for i, p in enumerate(PARAMETERS)}


# Rows of the (7, 7) table in VARIABLES order (chi, beta, phi, theta, alpha) and the parameter
# indices of their mean and p-p.
_ANGLE_ROWS = np.arange(5)


_MEAN_IDX = np.array([_IDX[f"{v}_mean"] for v in VARIABLES[:5]])


_PP_IDX = np.array([_IDX[f"{v}_pp"] for v in VARIABLES[:5]])


_METHODS = ("least_squares", "nelder-mead", "closest")


#: Residual value substituted inside the search for a non-finite model output (never reported
#: as a solution: every reported point is re-evaluated and checked).
_PENALTY = 1e3


class _Abort(Exception):
    """Internal: stop the current local solve (interrupt, budget, or a later start not needed)."""


class _Converged(Exception):
    """Internal: a point with every |eps| <= solve_tol was evaluated."""


# =================================================================================================
# Result types
# =================================================================================================
@dataclass(frozen=True)
class TrimSolution:
    """One parameter set of a trim search and its residuals.

    Attributes
    ----------
    params : dict of str to float
        All fourteen :data:`PARAMETERS` (Hz, rad, dimensionless k).
    kinematics : Kinematics
        The trimmed kinematics (flight condition included).
    k_L, k_D : float
        Trim factors on the lift and drag coefficients.
    residuals : ndarray, shape (3,)
        ``(eps1, eps2, eps3)`` of docs/model.md section 9, dimensionless.
    cost : float
        ``G = sum(eps^2)``.
    distance : float
        Normalised distance from the reference (module docstring).
    zero : bool
        Every ``|eps_i| <= tol`` of the search.
    start : int
        Index of the start it came from (0 is the given kinematics; -1 for the reference point
        itself or a closest-equilibrium solve).
    evaluations : int
        Kernel evaluations its local solve used.
    """

    params: dict[str, float]
    kinematics: Kinematics
    k_L: float
    k_D: float
    residuals: Array
    cost: float
    distance: float
    zero: bool
    start: int = -1
    evaluations: int = 0

    @property
    def max_residual(self) -> float:
        """``max |eps_i|``."""
        return float(np.max(np.abs(self.residuals)))

    def __repr__(self) -> str:
        e = self.residuals
        p = self.params
        d = math.degrees
        return (
            f"TrimSolution({'zero' if self.zero else 'NOT a zero'}, eps=({e[0]:+.2e}, "
            f"{e[1]:+.2e}, {e[2]:+.2e}), distance={self.distance:.4f}, n={p['n']:.4g} Hz, "
            f"phi_pp={d(p['phi_pp']):.4g} deg, alpha_mean={d(p['alpha_mean']):.4g} deg, "
            f"k_L={self.k_L:.4f}, k_D={self.k_D:.4f}, start={self.start})"
        )


@dataclass(frozen=True)
class TrimRun:
    """The outcome of one local solve.

    Attributes
    ----------
    index : int
        Start index (0: the given kinematics).
    x0 : ndarray
        Normalised start point of the free parameters.
    x : ndarray
        Normalised end point (the best point the solve evaluated).
    residuals : ndarray, shape (3,)
        Residuals at ``x``.
    evaluations : int
        Kernel evaluations of this solve.
    status : str
        ``"zero"`` (reached ``solve_tol``), ``"converged"`` (the solver stopped by itself),
        ``"max_local"`` (its local budget ended), ``"aborted"`` (interrupted or budget).
    """

    index: int
    x0: Array
    x: Array
    residuals: Array
    evaluations: int
    status: str

    @property
    def cost(self) -> float:
        """``G`` at ``x``."""
        return float(np.sum(self.residuals**2))


@dataclass
class TrimResult:
    """Outcome of :func:`trim`.

    Attributes
    ----------
    best : TrimSolution
        The chosen zero (nearest to the reference), or, if none was found, the lowest-cost point
        (then ``trimmed`` is False and it is not a trim).
    zeros : list of TrimSolution
        Every zero found, in start order.
    trimmed : bool
        ``best`` satisfies every ``|eps_i| <= tol``.
    start : TrimSolution
        The untrimmed start (the given kinematics, k at their start values) and its residuals.
    evaluations : int
        Kernel evaluations used (every batch item counts one).
    wall_time : float
        Seconds.
    starts : int
        Local solves counted (the first ``starts`` of the sequence).
    interrupted : bool
        Stopped by Ctrl-C (or a callback raising KeyboardInterrupt); results so far.
    method, condition : str, str or float
        As passed.
    tol : float
        The zero criterion.
    bounds : dict of str to (float, float)
        Bounds of every free parameter.
    default_bounds : set of str
        Free parameters whose bounds came from :data:`DEFAULT_BOX` (not observed ranges).
    free, fixed : tuple of str
        Parameter names.
    runs : list of TrimRun
        Every counted local solve.
    stop_reason : str
        ``"n_zeros"``, ``"max_starts"``, ``"max_evaluations"``, ``"max_time"`` or
        ``"interrupted"``.
    multistart : TrimSolution or None
        ``method="closest"``: the multi-start pick the closest equilibrium is compared with.
    comparison : dict or None
        ``method="closest"``: distances of both answers and their parameter differences.
    """

    best: TrimSolution
    zeros: list[TrimSolution]
    trimmed: bool
    start: TrimSolution
    evaluations: int
    wall_time: float
    starts: int
    interrupted: bool
    method: str
    condition: str | float
    tol: float
    bounds: dict[str, tuple[float, float]]
    default_bounds: set[str]
    free: tuple[str, ...]
    fixed: tuple[str, ...]
    runs: list[TrimRun] = field(default_factory=list, repr=False)
    stop_reason: str = ""
    multistart: TrimSolution | None = None
    comparison: dict[str, Any] | None = None
    name: str | None = None
    nonfinite_evaluations: int = 0

    @property
    def n_zeros(self) -> int:
        """Number of zeros found."""
        return len(self.zeros)

    def table(self, *, degrees: bool = True, name: str | None = None) -> TrimTable:
        """Table S4-style rows for this moth (see :func:`trim_table`)."""
        return trim_table({name or self.name or "moth": self}, degrees=degrees)

    def __repr__(self) -> str:
        e = self.best.residuals
        state = "TRIMMED" if self.trimmed else "NOT TRIMMED"
        cond = self.condition if isinstance(self.condition, str) else f"U={self.condition:g} m/s"
        extra = ", interrupted" if self.interrupted else ""
        return (
            f"TrimResult({state}, method={self.method!r}, condition={cond}, "
            f"best eps=({e[0]:+.2e}, {e[1]:+.2e}, {e[2]:+.2e}), "
            f"distance={self.best.distance:.4f}, zeros={len(self.zeros)}, "
            f"starts={self.starts}, evaluations={self.evaluations}, "
            f"wall_time={self.wall_time:.2f} s, stop={self.stop_reason!r}{extra})"
        )


# =================================================================================================
# Tables
# =================================================================================================
#: Table S4's rows: (quantity, unit in degrees mode, unit in SI mode).
TABLE_ROWS: tuple[tuple[str, str, str], ...] = (
    ("Fx_over_mg", "1", "1"),
    ("Fz_over_mg", "1", "1"),
    ("My_over_mgr2", "1", "1"),
    ("n", "Hz", "Hz"),
    ("chi_mean", "deg", "rad"),
    ("chi_pp", "deg", "rad"),
    ("beta_mean", "deg", "rad"),
    ("beta_pp", "deg", "rad"),
    ("beta_r", "deg", "rad"),
    ("phi_mean", "deg", "rad"),
    ("phi_pp", "deg", "rad"),
    ("alpha_mean", "deg", "rad"),
    ("alpha_pp", "deg", "rad"),
    ("theta_mean", "deg", "rad"),
    ("theta_pp", "deg", "rad"),
    ("k_L", "1", "1"),
    ("k_D", "1", "1"),
)


@dataclass(frozen=True)
class TrimTable:
    """A Table S4-style table: one row per quantity, one column per moth.

    Attributes
    ----------
    quantities : tuple of str
        Row names (:data:`TABLE_ROWS`).
    units : tuple of str
        Row units (``deg`` or ``rad`` for angles).
    columns : dict of str to list of float
        Per moth, the values in row order.
    trimmed : dict of str to bool
        Per moth, whether it trimmed (a non-trimming moth's column holds its best residuals).
    """

    quantities: tuple[str, ...]
    units: tuple[str, ...]
    columns: dict[str, list[float]]
    trimmed: dict[str, bool]

    def rows(self) -> list[dict[str, Any]]:
        """The table as a list of dicts ``{"quantity", "unit", <moth>: value, ...}``."""
        return [
            {"quantity": q, "unit": u, **{k: v[i] for k, v in self.columns.items()}}
            for i, (q, u) in enumerate(zip(self.quantities, self.units))
        ]

    def __getitem__(self, key: tuple[str, str]) -> float:
        """``table[quantity, moth]``."""
        q, m = key
        return self.columns[m][self.quantities.index(q)]

    def to_csv(self, path: str | os.PathLike[str], *, digits: int | None = None) -> Path:
        """Write the table as CSV in the layout of ``table_s4_trim_recorded_speed.csv``.

        The write is atomic (a temporary file in the same directory renamed into place). A moth
        that did not trim gets a ``trimmed`` row of 0 (the row is added whenever any column did
        not trim). ``digits`` rounds the values (default: full precision).
        """
        path = Path(path)
        buf = io.StringIO()
        wr = csv.writer(buf, lineterminator="\n")
        names = list(self.columns)
        wr.writerow(["quantity", "unit", *names])
        for i, (q, u) in enumerate(zip(self.quantities, self.units)):
            vals = [self.columns[m][i] for m in names]
            wr.writerow(
                [
                    q,
                    u,
                    *[(f"{v:.{digits}f}" if digits is not None else repr(float(v))) for v in vals],
                ]
            )
        if not all(self.trimmed.values()):
            wr.writerow(["trimmed", "1", *[int(self.trimmed[m]) for m in names]])
        _atomic_write(path, buf.getvalue())
        return path

    def __repr__(self) -> str:
        names = list(self.columns)
        width = max(12, *(len(n) + 2 for n in names))
        lines = [f"{'quantity':<14}{'unit':<6}" + "".join(f"{n:>{width}}" for n in names)]
        for i, (q, u) in enumerate(zip(self.quantities, self.units)):
            lines.append(
                f"{q:<14}{u:<6}" + "".join(f"{self.columns[n][i]:>{width}.4f}" for n in names)
            )
        bad = [n for n in names if not self.trimmed[n]]
        if bad:
            lines.append(f"NOT TRIMMED (best residuals shown): {', '.join(bad)}")
        return "\n".join(lines)


def trim_table(results: Mapping[str, TrimResult], *, degrees: bool = True) -> TrimTable:
    """A Table S4-style table of many moths' trims.

    Parameters
    ----------
    results : mapping of str to TrimResult
        Column name (species code) to its trim.
    degrees : bool
        Angles in degrees as Table S4 prints them (default), else radians. ``n`` in Hz.

    Returns
    -------
    TrimTable
        Rows ``Fx_over_mg, Fz_over_mg, My_over_mgr2`` (``F_z/(m g) = eps2 - 1``, about -1 when
        trimmed), then ``n``, the means and p-p of chi and beta, ``beta_r``, the means and p-p
        of phi, alpha and theta, ``k_L``, ``k_D``: the values of each result's ``best``.
    """
    if not isinstance(results, Mapping) or not results:
        raise InputError("results must be a non-empty mapping of name -> TrimResult")
    cols: dict[str, list[float]] = {}
    trimmed: dict[str, bool] = {}
    for name, res in results.items():
        if not isinstance(res, TrimResult):
            raise InputError(f"results[{name!r}] must be a TrimResult, got {type(res).__name__}")
        b = res.best
        e = b.residuals
        vals = {"Fx_over_mg": e[0], "Fz_over_mg": e[1] - 1.0, "My_over_mgr2": e[2], **b.params}
        col = []
        for q, _, _ in TABLE_ROWS:
            v = float(vals[q])
            col.append(math.degrees(v) if degrees and q in ANGULAR else v)
        cols[str(name)] = col
        trimmed[str(name)] = bool(res.trimmed)
    units = tuple(u_deg if degrees else u_si for _, u_deg, u_si in TABLE_ROWS)
    return TrimTable(tuple(q for q, _, _ in TABLE_ROWS), units, cols, trimmed)


def to_csv(
    table: TrimTable | Mapping[str, TrimResult] | TrimResult,
    path: str | os.PathLike[str],
    *,
    degrees: bool = True,
    digits: int | None = None,
) -> Path:
    """Write a :class:`TrimTable` (or the table of one or many results) to CSV, atomically."""
    if isinstance(table, TrimResult):
        table = table.table(degrees=degrees)
    elif not isinstance(table, TrimTable):
        table = trim_table(table, degrees=degrees)
    return table.to_csv(path, digits=digits)


def _atomic_write(path: Path, text: str) -> None:
    atomic_write_text(path, text, parents=True)


# =================================================================================================
# The problem: parameter vectors -> coefficient tables -> residuals, batched
# =================================================================================================
class _Problem:
    """Maps normalised free-parameter vectors to residuals through one batched kernel call."""

    def __init__(
        self,
        moth: Moth,
        kin: Kinematics,
        start: Array,
        free: np.ndarray,
        lo: Array,
        hi: Array,
        ref: Array,
        *,
        n_samples: int,
        options: ModelOptions | None,
        constants: Constants | None,
        body_drag: bool,
        inertial: bool,
        callback: Callable[[dict[str, int]], Any] | None,
        max_evaluations: int | None,
        deadline: float | None = None,
    ) -> None:
        self.moth = moth
        self.table0 = np.array(kin.as_array(), dtype=float)
        self.name = kin.name
        self.start = start
        self.free = free
        self.lo = lo
        self.hi = hi
        self.width = hi - lo
        self.ref = ref
        self.x_ref = (ref[free] - lo) / self.width
        self.n_samples = n_samples
        self.options = options
        self.constants = constants or Constants()
        self.body_drag = body_drag
        self.inertial = inertial
        self.callback = callback
        self.max_evaluations = max_evaluations
        self.deadline = deadline
        pp0 = np.array([kin.pp(v) for v in VARIABLES[:5]])
        self.pp0 = pp0
        self.scale_den = np.where(pp0 > 0, pp0, 1.0)
        self.lock = threading.Lock()
        self.stop = threading.Event()
        self.evaluations = 0
        self.calls = 0
        self.nonfinite = 0
        self.zeros_seen = 0
        self.starts_done = 0
        self.callback_error: BaseException | None = None
        self.interrupted = False
        weight = moth.body.mass * self.constants.g
        self.weight = weight
        self.r2 = moth.wing.r2

    # -- parameter maps -------------------------------------------------------------------------
    def full(self, x: Array) -> Array:
        """(B, 14) full parameter vectors from (B, k) normalised free parameters."""
        x = np.atleast_2d(x)
        p = np.broadcast_to(self.start, (x.shape[0], self.start.size)).copy()
        p[:, self.free] = self.lo + x * self.width
        return p

    def tables(self, p: Array) -> Array:
        """(B, 7, 7) coefficient tables from (B, 14) parameter vectors (vectorised)."""
        B = p.shape[0]
        t = np.broadcast_to(self.table0, (B, 7, 7)).copy()
        scale = p[:, _PP_IDX] / self.scale_den  # (B, 5)
        scale = np.where(self.pp0 > 0, scale, 1.0)  # constant series: kept
        t[:, :5, 1:] = self.table0[None, :5, 1:] * scale[:, :, None]
        t[:, :5, 0] = p[:, _MEAN_IDX]
        return t

    def distance(self, p: Array) -> Array:
        """Normalised distance of (B, 14) parameter vectors from the reference, (B,)."""
        p = np.atleast_2d(p)
        d = (p[:, self.free] - self.ref[self.free]) / self.width
        return np.sqrt(np.sum(d**2, axis=1))

    # -- evaluation -----------------------------------------------------------------------------
    def residuals_full(self, p: Array, *, count: bool = True, check_stop: bool = True) -> Array:
        """(B, 3) residuals at (B, 14) parameter vectors: one kernel call."""
        if check_stop and self.stop.is_set():
            raise _Abort
        if (
            check_stop
            and self.max_evaluations is not None
            and self.evaluations >= self.max_evaluations
        ):
            raise _Abort
        if check_stop and self.deadline is not None and time.perf_counter() >= self.deadline:
            raise _Abort
        t = self.tables(p)
        out = evaluate_batch(
            self.moth,
            coeffs=t,
            n=p[:, 0],
            beta_r=p[:, 1],
            k_L=p[:, _IDX["k_L"]],
            k_D=p[:, _IDX["k_D"]],
            n_samples=self.n_samples,
            options=self.options,
            constants=self.constants,
            with_power=False,
        )
        res = np.array(out.residuals, dtype=float)
        if self.body_drag or self.inertial:
            extra = np.zeros((p.shape[0], 3))
            if self.body_drag:
                extra += out.body_drag_mean
            if self.inertial:
                extra += out.inertial_force_mean
            res[:, 0] += extra[:, 0] / self.weight
            res[:, 1] += extra[:, 2] / self.weight
        bad = ~np.isfinite(res).all(axis=1)
        if count:
            with self.lock:
                self.evaluations += p.shape[0]
                self.calls += 1
                self.nonfinite += int(bad.sum())
                snap = {
                    "evaluations": self.evaluations,
                    "calls": self.calls,
                    "starts": self.starts_done,
                    "zeros": self.zeros_seen,
                }
            if self.callback is not None and check_stop:
                try:
                    self.callback(snap)
                except KeyboardInterrupt:
                    self.interrupted = True
                    self.stop.set()
                    raise _Abort from None
                except BaseException as exc:  # re-raised by the driver
                    self.callback_error = exc
                    self.stop.set()
                    raise _Abort from None
        if bad.any():
            res[bad] = _PENALTY
        return res

    def residuals(self, x: Array, **kw: Any) -> Array:
        return self.residuals_full(self.full(x), **kw)

    def solution(
        self, x: Array, *, tol: float, start: int = -1, evaluations: int = 0
    ) -> TrimSolution:
        """A :class:`TrimSolution` at normalised point ``x``, re-evaluated (uncounted)."""
        p = self.full(np.asarray(x, dtype=float)[None])
        res = self.residuals_full(p, check_stop=False)[0]
        if np.any(res == _PENALTY):
            raise FloatingPointError(f"the model returned non-finite residuals at {p[0]}")
        t = self.tables(p)[0]
        params = {name: float(v) for name, v in zip(PARAMETERS, p[0])}
        kin = Kinematics.from_array(
            params["n"], params["beta_r"], t, name=f"{self.name or 'kinematics'} (trimmed)"
        )
        return TrimSolution(
            params=params,
            kinematics=kin,
            k_L=params["k_L"],
            k_D=params["k_D"],
            residuals=res,
            cost=float(np.sum(res**2)),
            distance=float(self.distance(p)[0]),
            zero=bool(np.all(np.abs(res) <= tol)),
            start=start,
            evaluations=evaluations,
        )


def _start_vector(kin: Kinematics, k_L: float, k_D: float) -> Array:
    s = np.empty(len(PARAMETERS))
    s[_IDX["n"]] = kin.n
    s[_IDX["beta_r"]] = kin.beta_r
    for v in VARIABLES[:5]:
        s[_IDX[f"{v}_mean"]] = kin.mean(v)
        s[_IDX[f"{v}_pp"]] = kin.pp(v)
    s[_IDX["k_L"]] = k_L
    s[_IDX["k_D"]] = k_D
    return s


def default_bounds(kin: Kinematics) -> dict[str, tuple[float, float]]:
    """The default box (:data:`DEFAULT_BOX`, :data:`DEFAULT_K_BOUNDS`) around ``kin``.

    A convenience for trying the search, not the species' observed range.
    """
    s = _start_vector(kin, 1.0, 1.0)
    out: dict[str, tuple[float, float]] = {}
    for name, (kind, f) in DEFAULT_BOX.items():
        v = s[_IDX[name]]
        out[name] = (v * (1 - f), v * (1 + f)) if kind == "rel" else (v - f, v + f)
    out.update(DEFAULT_K_BOUNDS)
    return out


def _check_bounds(bounds: Mapping[str, Any] | None) -> dict[str, tuple[float, float]]:
    if bounds is None:
        return {}
    if not isinstance(bounds, Mapping):
        raise InputError(
            f"bounds must be a mapping of parameter name -> (lo, hi), got {type(bounds).__name__}"
        )
    out = {}
    for name, b in bounds.items():
        if name not in _IDX:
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


# =================================================================================================
# Local solvers
# =================================================================================================
class _Local:
    """State of one local solve: evaluation count, best point seen, early stop."""

    def __init__(
        self, prob: _Problem, solve_tol: float, max_local: int, stop: threading.Event
    ) -> None:
        self.prob = prob
        self.solve_tol = solve_tol
        self.max_local = max_local
        self.stop = stop
        self.evaluations = 0
        self.best_x: Array | None = None
        self.best_res: Array | None = None
        self.best_cost = np.inf
        self._cache_x: Array | None = None
        self._cache_r: Array | None = None

    def eval(self, X: Array) -> Array:
        """(B, 3) residuals at (B, k) normalised points; tracks the best, stops early."""
        if self.stop.is_set():
            raise _Abort
        if self.evaluations >= self.max_local:
            raise _Converged  # local budget: end with the best point so far
        R = self.prob.residuals(X)
        self.evaluations += X.shape[0]
        cost = np.sum(R**2, axis=1)
        i = int(np.argmin(cost))
        if cost[i] < self.best_cost:
            self.best_cost = float(cost[i])
            self.best_x = X[i].copy()
            self.best_res = R[i].copy()
        if np.max(np.abs(R[i])) <= self.solve_tol:
            raise _Converged
        return R

    def fun(self, x: Array) -> Array:
        r = self.eval(x[None])[0]
        self._cache_x, self._cache_r = x.copy(), r
        return r

    def jac(self, x: Array, *, central: bool, h: float) -> Array:
        k = x.size
        steps = np.full(k, h)
        if central:
            lo = np.clip(x - h, 0.0, 1.0)
            hi = np.clip(x + h, 0.0, 1.0)
            X = np.concatenate(
                [np.broadcast_to(x, (k, k)).copy(), np.broadcast_to(x, (k, k)).copy()]
            )
            X[np.arange(k), np.arange(k)] = hi
            X[k + np.arange(k), np.arange(k)] = lo
            R = self.eval(X)
            return ((R[:k] - R[k:]) / (hi - lo)[:, None]).T
        steps = np.where(x + h <= 1.0, h, -h)  # one-sided step that stays in bounds
        X = np.broadcast_to(x, (k, k)).copy()
        X[np.arange(k), np.arange(k)] += steps
        if self._cache_x is not None and np.array_equal(self._cache_x, x):
            R = self.eval(X)
            f0 = self._cache_r
        else:
            R = self.eval(np.vstack([X, x[None]]))
            f0, R = R[-1], R[:-1]
        return ((R - f0[None, :]) / steps[:, None]).T


def _solve_least_squares(loc: _Local, x0: Array, *, central: bool, h: float) -> str:
    optimize.least_squares(
        loc.fun,
        x0,
        jac=lambda x: loc.jac(x, central=central, h=h),
        bounds=(0.0, 1.0),
        method="dogbox",
        x_scale=1.0,
        ftol=1e-12,
        xtol=1e-12,
        gtol=1e-12,
        max_nfev=10_000,
    )
    return "converged"


def _solve_nelder_mead(loc: _Local, x0: Array) -> str:
    def cost(x: Array) -> float:
        r = loc.eval(np.clip(x, 0.0, 1.0)[None])[0]
        return float(np.sum(r**2))

    optimize.minimize(
        cost,
        x0,
        method="Nelder-Mead",
        bounds=[(0.0, 1.0)] * x0.size,
        options={
            "adaptive": True,
            "xatol": 1e-10,
            "fatol": 1e-14,
            "maxfev": 10**9,
            "maxiter": 10**9,
        },
    )
    return "converged"


def _run_start(
    prob: _Problem,
    index: int,
    x0: Array,
    method: str,
    *,
    solve_tol: float,
    max_local: int,
    central: bool,
    h: float,
    stop: threading.Event,
) -> TrimRun:
    loc = _Local(prob, solve_tol, max_local, stop)
    status = "converged"
    try:
        if method == "nelder-mead":
            _solve_nelder_mead(loc, x0)
        else:
            _solve_least_squares(loc, x0, central=central, h=h)
    except _Converged:
        status = (
            "max_local"
            if loc.best_res is None or np.max(np.abs(loc.best_res)) > solve_tol
            else "zero"
        )
    except _Abort:
        status = "aborted"
    except KeyboardInterrupt:
        prob.interrupted = True
        prob.stop.set()
        status = "aborted"
    if loc.best_x is None:
        x, r = x0.copy(), np.full(3, np.inf)
    else:
        x, r = loc.best_x, loc.best_res
    return TrimRun(index=index, x0=x0, x=x, residuals=r, evaluations=loc.evaluations, status=status)


# =================================================================================================
# The closest equilibrium
# =================================================================================================
def _closest(
    prob: _Problem,
    x_starts: Sequence[Array],
    *,
    tol: float,
    solve_tol: float,
    h: float,
    max_local: int,
    algorithm: str,
) -> list[tuple[Array, int]]:
    """Minimise the normalised distance subject to eps = 0 within the bounds, from each start.

    The constrained solver (SLSQP or trust-constr; constraint Jacobian from one batched kernel
    call) is stopped once the distance changes by less than 1e-8 over two iterations at a point
    with every |eps| <= tol; the point is then polished onto the equilibrium with a short
    least-squares solve (dogbox, whose Gauss-Newton steps move it by the minimum amount, of the
    order of the remaining residual), to every |eps| <= solve_tol. Returns, per start, the end
    point and the kernel evaluations used.
    """
    outs = []
    k = prob.free.size
    xr = prob.x_ref
    for x0 in x_starts:
        loc = _Local(prob, solve_tol=-1.0, max_local=max_local, stop=prob.stop)

        def cons(x: Array) -> Array:
            x = np.clip(x, 0.0, 1.0)
            if loc._cache_x is not None and np.array_equal(loc._cache_x, x):
                return loc._cache_r
            return loc.fun(x)

        def cons_jac(x: Array) -> Array:
            x = np.clip(x, 0.0, 1.0)
            if loc._cache_x is None or not np.array_equal(loc._cache_x, x):
                cons(x)
            return loc.jac(x, central=False, h=h)

        def obj(x: Array) -> float:
            return float(np.sum((x - xr) ** 2))

        def obj_jac(x: Array) -> Array:
            return 2.0 * (x - xr)

        hist: list[float] = []
        last = [np.asarray(x0, dtype=float)]

        def watch(x: Array, *_: Any) -> None:
            x = np.clip(np.asarray(x, dtype=float), 0.0, 1.0)
            last[0] = x
            hist.append(math.sqrt(obj(x)))
            if (
                len(hist) >= 3
                and abs(hist[-1] - hist[-2]) < 1e-8
                and abs(hist[-2] - hist[-3]) < 1e-8
                and np.all(np.abs(cons(x)) <= tol)
            ):
                raise _Converged

        end = np.asarray(x0, dtype=float)
        try:
            if algorithm == "trust-constr":
                con = optimize.NonlinearConstraint(cons, 0.0, 0.0, jac=cons_jac)
                r = optimize.minimize(
                    obj,
                    x0,
                    jac=obj_jac,
                    method="trust-constr",
                    bounds=optimize.Bounds(np.zeros(k), np.ones(k)),
                    constraints=[con],
                    callback=watch,
                    options={"maxiter": 300, "gtol": 1e-10, "xtol": 1e-12},
                )
            else:
                r = optimize.minimize(
                    obj,
                    x0,
                    jac=obj_jac,
                    method="SLSQP",
                    bounds=[(0.0, 1.0)] * k,
                    callback=watch,
                    constraints=[{"type": "eq", "fun": cons, "jac": cons_jac}],
                    options={"maxiter": 300, "ftol": 1e-12},
                )
            end = np.clip(r.x, 0.0, 1.0)
        except _Converged:
            end = last[0]
        except _Abort:
            end = last[0]
        used = loc.evaluations
        if not prob.stop.is_set():
            pol = _run_start(
                prob,
                -1,
                end,
                "least_squares",
                solve_tol=solve_tol,
                max_local=max(max_local // 4, 4 * (k + 1)),
                central=False,
                h=h,
                stop=prob.stop,
            )
            used += pol.evaluations
            if np.all(np.isfinite(pol.residuals)):
                end = pol.x
        outs.append((end, used))
        if prob.stop.is_set():
            break
    return outs


# =================================================================================================
# The search
# =================================================================================================
def _sampler(kind: str, d: int, seed: int | None, count: int) -> Array:
    if count <= 0:
        return np.zeros((0, d))
    if kind == "sobol":
        m = max(0, math.ceil(math.log2(count)))
        return qmc.Sobol(d, scramble=True, rng=seed).random_base2(m)[:count]
    if kind == "lhs":
        return qmc.LatinHypercube(d, rng=seed).random(count)
    raise InputError(f"sampler must be 'sobol' or 'lhs', got {kind!r}")


def trim(
    moth: Moth,
    kin: Kinematics,
    bounds: Mapping[str, Sequence[float]] | None = None,
    condition: str | float = "recorded",
    n_zeros: int = 10,
    seed: int | None = 0,
    method: Literal["least_squares", "nelder-mead", "closest"] = "least_squares",
    fixed: Iterable[str] | None = None,
    tol: float = 0.01,
    max_starts: int = 200,
    progress: bool = True,
    n_samples: int = DEFAULT_N_SAMPLES,
    *,
    max_evaluations: int | None = None,
    max_time: float | None = None,
    k_L: float = 1.0,
    k_D: float = 1.0,
    solve_tol: float | None = None,
    max_local_evaluations: int | None = None,
    jacobian: Literal["forward", "central"] = "forward",
    step: float = 1e-6,
    sampler: Literal["sobol", "lhs"] = "sobol",
    n_workers: int | None = None,
    body_drag: bool = False,
    inertial: bool = False,
    options: ModelOptions | None = None,
    constants: Constants | None = None,
    callback: Callable[[dict[str, int]], Any] | None = None,
    closest_starts: int = 4,
    closest_algorithm: Literal["SLSQP", "trust-constr"] = "SLSQP",
    clip_start: bool = False,
    name: str | None = None,
) -> TrimResult:
    """Search for force and moment equilibrium (docs/model.md section 9; see the module docstring).

    Parameters
    ----------
    moth : Moth
        The moth (``body.mass`` > 0 sets the weight the residuals are relative to).
    kin : Kinematics
        Start kinematics: the species' mean; the reference of the distance and the first start.
    bounds : mapping of str to (float, float), optional
        ``name -> (lo, hi)`` in Hz / rad (e.g. ``KinematicsSet.bounds``). Free kinematic
        parameters not given get the default box :data:`DEFAULT_BOX` around the start (listed
        in ``TrimResult.default_bounds``; not observed ranges); ``k_L``, ``k_D`` default to
        :data:`DEFAULT_K_BOUNDS`. Bounds of fixed parameters are checked but unused.
    condition : "recorded" or float
        Flight condition: the kinematics' own u(t), w(t), or a mean forward speed U, m/s.
    n_zeros : int
        Stop after this many zeros.
    seed : int or None
        Seed of the start sequence (None: fresh entropy, not reproducible).
    method : {"least_squares", "nelder-mead", "closest"}
        Local solver (module docstring).
    fixed : iterable of str, optional
        Parameters held at their start values; default ``{"chi_pp", "beta_pp"}``. Pass an
        empty set to free all fourteen.
    tol : float
        A zero has every ``|eps_i| <= tol``.
    max_starts : int
        Budget: local solves (including the first, from ``kin``).
    progress : bool
        tqdm progress bar (starts, zeros, best max|eps|) on stderr; shown only when stderr is a
        terminal. False: none.
    n_samples : int
        Samples per wingstroke of each evaluation.
    max_evaluations : int, optional
        Budget: kernel evaluations (checked before each kernel call).
    max_time : float, optional
        Budget: wall time, s (with it, and with ``max_evaluations`` on more than one worker,
        the number of starts may depend on timing).
    k_L, k_D : float
        Start values of the trim factors (the reference for the distance is always 1).
    solve_tol : float, optional
        A local solve stops at the first evaluated point with every ``|eps_i| <= solve_tol``;
        default ``tol / 1000``.
    max_local_evaluations : int, optional
        Budget of one local solve, kernel evaluations; default ``60 (n_free + 1)`` for
        least squares and SLSQP, ``400 n_free`` for Nelder-Mead.
    jacobian : {"forward", "central"}
        Finite-difference scheme (``n_free`` or ``2 n_free`` points, one kernel call).
    step : float
        Finite-difference step in normalised parameters (fraction of each bound width).
    sampler : {"sobol", "lhs"}
        scipy.stats.qmc sequence of the starts after the first.
    n_workers : int, optional
        Starts solved at once on a thread pool; default the kernel's thread count.
    body_drag, inertial : bool
        Add the body's parasite drag force / the wings' inertial force to the residuals.
    options, constants : optional
        Model switches and constants, as for :func:`mothbem.evaluate`.
    callback : callable, optional
        ``callback(info)`` after every kernel call, with ``info`` a dict of ``evaluations``,
        ``calls``, ``starts`` (finished) and ``zeros``; may be called from worker threads.
        Raising KeyboardInterrupt stops the search like Ctrl-C.
    closest_starts : int
        ``method="closest"``: constrained solves from the reference point and from the
        ``closest_starts - 1`` nearest multi-start zeros.
    closest_algorithm : {"SLSQP", "trust-constr"}
        ``method="closest"``: scipy's constrained minimiser.
    clip_start : bool
        A free parameter's start outside its bounds is an error (default); with True the first
        start is moved onto the nearest bound instead, with a warning (an averaged waveform's
        p-p can fall below every single wingstroke's), and the distance is still measured from
        the given kinematics.
    name : str, optional
        A label (table column).

    Returns
    -------
    TrimResult

    Raises
    ------
    ValueError
        Before any search, for any invalid input (names the parameter).
    """
    t_begin = time.perf_counter()
    # ---- validation -----------------------------------------------------------------------
    if not isinstance(moth, Moth):
        raise InputError(f"moth must be a mothbem.Moth, got {type(moth).__name__}")
    if not (isinstance(moth.body.mass, (int, float)) and moth.body.mass > 0):
        raise InputError(f"moth.body.mass must be > 0, got {moth.body.mass!r}")
    if not isinstance(kin, Kinematics):
        raise InputError(f"kin must be a mothbem.Kinematics, got {type(kin).__name__}")
    if method not in _METHODS:
        raise InputError(f"method must be one of {_METHODS}, got {method!r}")
    if isinstance(condition, str):
        if condition != "recorded":
            raise InputError(
                f"condition must be 'recorded' or a forward speed in m/s, got {condition!r}"
            )
        kin0 = kin
    else:
        if isinstance(condition, bool):
            raise InputError(
                f"condition must be 'recorded' or a forward speed in m/s, got {condition!r}"
            )
        condition = finite_scalar("condition (forward speed, m/s)", condition)
        kin0 = kin.with_forward_speed(condition)
    n_zeros = positive_int("n_zeros", n_zeros)
    max_starts = positive_int("max_starts", max_starts)
    if max_evaluations is not None:
        max_evaluations = positive_int("max_evaluations", max_evaluations)
    if max_time is not None:
        max_time = finite_scalar("max_time", max_time, positive=True)
    tol = finite_scalar("tol", tol, positive=True)
    solve_tol = (
        tol * 1e-3 if solve_tol is None else finite_scalar("solve_tol", solve_tol, positive=True)
    )
    if solve_tol > tol:
        raise InputError(f"solve_tol ({solve_tol!r}) must be <= tol ({tol!r})")
    n_samples = positive_int("n_samples", n_samples)
    k_L = finite_scalar("k_L", k_L, positive=True)
    k_D = finite_scalar("k_D", k_D, positive=True)
    step = finite_scalar("step", step, positive=True)
    if step >= 0.1:
        raise InputError(f"step must be < 0.1 (a fraction of each bound width), got {step!r}")
    if jacobian not in ("forward", "central"):
        raise InputError(f"jacobian must be 'forward' or 'central', got {jacobian!r}")
    if sampler not in ("sobol", "lhs"):
        raise InputError(f"sampler must be 'sobol' or 'lhs', got {sampler!r}")
    if closest_algorithm not in ("SLSQP", "trust-constr"):
        raise InputError(
            f"closest_algorithm must be 'SLSQP' or 'trust-constr', got {closest_algorithm!r}"
        )
    closest_starts = positive_int("closest_starts", closest_starts)
    n_workers = _core.num_threads() if n_workers is None else positive_int("n_workers", n_workers)
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer))):
        raise InputError(f"seed must be an integer or None, got {seed!r}")
    if callback is not None and not callable(callback):
        raise InputError("callback must be callable")
    if fixed is None:
        fixed_set = set(DEFAULT_FIXED)
    else:
        if isinstance(fixed, str):
            fixed = {fixed}
        fixed_set = set(fixed)
        unknown = sorted(fixed_set - set(PARAMETERS))
        if unknown:
            raise InputError(
                f"fixed has unknown parameter(s) {unknown}; expected some of {list(PARAMETERS)}"
            )
    free_names = tuple(p for p in PARAMETERS if p not in fixed_set)
    if not free_names:
        raise InputError("every parameter is fixed: nothing to trim")
    given = _check_bounds(bounds)
    start = _start_vector(kin0, k_L, k_D)
    pp0 = dict(zip((f"{v}_pp" for v in VARIABLES[:5]), start[_PP_IDX]))
    for pname, v in pp0.items():
        if pname in free_names and v == 0.0:
            raise InputError(
                f"{pname} is free but the start's {pname[:-3]} series is constant "
                f"(p-p 0): its p-p cannot be set by scaling; fix it or give the "
                f"series a waveform"
            )
    box = default_bounds(kin0)
    clipped: list[str] = []
    all_bounds: dict[str, tuple[float, float]] = {}
    defaulted: set[str] = set()
    for pname in free_names:
        if pname in given:
            all_bounds[pname] = given[pname]
        else:
            all_bounds[pname] = box[pname]
            if pname not in DEFAULT_K_BOUNDS:
                defaulted.add(pname)
        lo, hi = all_bounds[pname]
        if not hi > lo:
            raise InputError(
                f"bounds[{pname!r}] has zero width ({lo!r}, {hi!r}); add {pname!r} to fixed instead"
            )
        v = start[_IDX[pname]]
        if not lo <= v <= hi:
            unit = "Hz" if pname == "n" else ("" if pname.startswith("k_") else "rad")
            if not clip_start:
                raise InputError(
                    f"start value of {pname!r} ({v!r} {unit}) is outside its "
                    f"bounds ({lo!r}, {hi!r}); widen the bounds, change the start, "
                    f"or pass clip_start=True"
                )
            clipped.append(pname)
    free = np.array([_IDX[p] for p in free_names])
    lo = np.array([all_bounds[p][0] for p in free_names])
    hi = np.array([all_bounds[p][1] for p in free_names])
    ref = start.copy()
    ref[_IDX["k_L"]] = 1.0
    ref[_IDX["k_D"]] = 1.0
    k = free.size
    if max_local_evaluations is None:
        max_local = 400 * k if method == "nelder-mead" else 60 * (k + 1)
    else:
        max_local = positive_int("max_local_evaluations", max_local_evaluations)

    prob = _Problem(
        moth,
        kin0,
        start,
        free,
        lo,
        hi,
        ref,
        n_samples=n_samples,
        options=options,
        constants=constants,
        body_drag=body_drag,
        inertial=inertial,
        callback=callback,
        max_evaluations=max_evaluations,
        deadline=None if max_time is None else t_begin + max_time,
    )
    x_given = (start[free] - lo) / (hi - lo)
    start_sol = prob.solution(x_given, tol=tol, start=-1)
    x_start = np.clip(x_given, 0.0, 1.0)
    if clipped:
        warnings.warn(
            f"trim: the start of {clipped} lies outside the bounds; the first start "
            "is moved onto the nearest bound (the distance is still measured from "
            "the given kinematics)",
            TrimWarning,
            stacklevel=2,
        )

    # ---- multi-start ----------------------------------------------------------------------
    local_method = "nelder-mead" if method == "nelder-mead" else "least_squares"
    X0 = np.vstack([x_start[None], _sampler(sampler, k, seed, max_starts - 1)])
    runs: dict[int, TrimRun] = {}
    stop_reason = "max_starts"
    counted = 0  # runs 0..counted-1 are complete and counted
    zeros_idx: list[int] = []
    best_max = [np.inf]
    bar = _progress_bar(progress, max_starts, method)

    def budget_left() -> str | None:
        if max_evaluations is not None and prob.evaluations >= max_evaluations:
            return "max_evaluations"
        if max_time is not None and time.perf_counter() - t_begin >= max_time:
            return "max_time"
        return None

    def job(i: int, ev: threading.Event) -> TrimRun:
        return _run_start(
            prob,
            i,
            X0[i],
            local_method,
            solve_tol=solve_tol,
            max_local=max_local,
            central=jacobian == "central",
            h=step,
            stop=_AnyEvent(prob.stop, ev),
        )

    def absorb() -> bool:
        """Count finished runs in start order; True when enough zeros."""
        nonlocal counted
        while counted in runs:
            r = runs[counted]
            if np.all(np.abs(r.residuals) <= tol):
                zeros_idx.append(counted)
            best_max[0] = min(best_max[0], float(np.max(np.abs(r.residuals))))
            counted += 1
            with prob.lock:
                prob.starts_done = counted
                prob.zeros_seen = len(zeros_idx)
            if bar is not None:
                bar.set_postfix(
                    zeros=f"{len(zeros_idx)}/{n_zeros}",
                    best=f"{best_max[0]:.2e}",
                    evals=prob.evaluations,
                    refresh=False,
                )
                bar.update(1)
            if len(zeros_idx) >= n_zeros:
                return True
        return False

    pool = (
        ThreadPoolExecutor(max_workers=n_workers, thread_name_prefix="mothbem-trim")
        if n_workers > 1
        else None
    )
    pending: dict[Future, tuple[int, threading.Event]] = {}
    nxt = 0
    enough = False
    try:
        while True:
            while (
                not enough
                and not prob.stop.is_set()
                and nxt < max_starts
                and len(pending) < n_workers
            ):
                reason = budget_left()
                if reason:
                    stop_reason = reason
                    break
                ev = threading.Event()
                if pool is None:  # in the main thread: Ctrl-C lands inside
                    runs[nxt] = job(nxt, ev)
                else:
                    pending[pool.submit(job, nxt, ev)] = (nxt, ev)
                nxt += 1
                if pool is None:
                    break
            if pool is not None:
                if not pending:
                    break
                done, _ = wait(list(pending), timeout=0.25, return_when=FIRST_COMPLETED)
                for f in done:
                    i, _ev = pending.pop(f)
                    runs[i] = f.result()
            if not enough and absorb():
                enough = True
                stop_reason = "n_zeros"
                for _i, ev in pending.values():  # later starts are not needed
                    ev.set()
            if pool is None and (
                enough or prob.stop.is_set() or nxt >= max_starts or stop_reason != "max_starts"
            ):
                break
    except KeyboardInterrupt:
        prob.interrupted = True
    except BaseException:
        prob.stop.set()
        raise
    finally:
        if prob.interrupted:
            prob.stop.set()
        if pool is not None:
            for f, (i, _ev) in list(pending.items()):
                try:
                    runs[i] = f.result()
                except KeyboardInterrupt:
                    prob.interrupted = True
                except Exception:
                    if not prob.stop.is_set():
                        raise
            pool.shutdown(wait=True)
        if bar is not None:
            bar.refresh()
            bar.close()
    if prob.callback_error is not None:
        raise prob.callback_error
    if prob.interrupted:
        stop_reason = "interrupted"
        counted_runs = [runs[i] for i in sorted(runs)]  # every run, cut short or not
        zeros_idx = [r.index for r in counted_runs if np.all(np.abs(r.residuals) <= tol)]
    else:
        counted_runs = [runs[i] for i in range(counted)]
        zeros_idx = zeros_idx[:n_zeros]

    zeros = [
        prob.solution(runs[i].x, tol=tol, start=i, evaluations=runs[i].evaluations)
        for i in zeros_idx
    ]
    zeros = [z for z in zeros if z.zero]
    finite_runs = [r for r in counted_runs if np.isfinite(r.residuals).all()]
    if zeros:
        best = min(zeros, key=lambda z: (z.distance, z.start))
    elif finite_runs:
        r = min(finite_runs, key=lambda r: (r.cost, r.index))
        best = prob.solution(r.x, tol=tol, start=r.index, evaluations=r.evaluations)
        if start_sol.cost < best.cost:
            best = start_sol
    else:
        best = start_sol

    result = TrimResult(
        best=best,
        zeros=zeros,
        trimmed=bool(best.zero),
        start=start_sol,
        evaluations=prob.evaluations,
        wall_time=0.0,
        starts=len(counted_runs),
        interrupted=prob.interrupted,
        method=method,
        condition=condition,
        tol=tol,
        bounds={p: all_bounds[p] for p in free_names},
        default_bounds=defaulted,
        free=free_names,
        fixed=tuple(p for p in PARAMETERS if p in fixed_set),
        runs=counted_runs,
        stop_reason=stop_reason,
        name=name or moth.name,
        nonfinite_evaluations=prob.nonfinite,
    )

    # ---- closest equilibrium --------------------------------------------------------------
    if method == "closest" and not prob.interrupted:
        ms_pick = best if best.zero else None
        starts_c = [prob.x_ref.clip(0.0, 1.0)]
        for z in sorted(zeros, key=lambda z: z.distance)[: closest_starts - 1]:
            starts_c.append((np.array([z.params[p] for p in free_names]) - lo) / (hi - lo))
        try:
            ends = _closest(
                prob,
                starts_c,
                tol=tol,
                solve_tol=solve_tol,
                h=step,
                max_local=max_local * 4,
                algorithm=closest_algorithm,
            )
        except KeyboardInterrupt:
            prob.interrupted = True
            ends = []
        sols = [prob.solution(x, tol=tol, start=-1, evaluations=ev) for x, ev in ends]
        feasible = [s for s in sols if s.zero]
        tight = [s for s in feasible if s.max_residual <= solve_tol]
        if feasible:
            cbest = min(tight or feasible, key=lambda s: s.distance)
            result.best = cbest
            result.trimmed = True
        result.multistart = ms_pick
        result.comparison = _compare(
            result.best if feasible else None, ms_pick, free_names, all_bounds, sols
        )
        result.evaluations = prob.evaluations
        result.interrupted = prob.interrupted
        if prob.interrupted:
            result.stop_reason = "interrupted"

    if prob.nonfinite:
        warnings.warn(
            f"trim: {prob.nonfinite} evaluations returned non-finite residuals; "
            "they were treated as far from equilibrium",
            TrimWarning,
            stacklevel=2,
        )
    result.wall_time = time.perf_counter() - t_begin
    return result


class _AnyEvent:
    """``is_set`` is True when any of the events is set."""

    def __init__(self, *events: threading.Event) -> None:
        self.events = events

    def is_set(self) -> bool:
        return any(e.is_set() for e in self.events)


def _compare(
    closest: TrimSolution | None,
    pick: TrimSolution | None,
    free: Sequence[str],
    bounds: Mapping[str, tuple[float, float]],
    solves: Sequence[TrimSolution],
) -> dict[str, Any]:
    out: dict[str, Any] = {
        "closest_distance": None if closest is None else closest.distance,
        "multistart_distance": None if pick is None else pick.distance,
        "closest_found": closest is not None,
        "solves": [
            {"distance": s.distance, "max_residual": s.max_residual, "zero": s.zero} for s in solves
        ],
    }
    if closest is not None and pick is not None:
        out["distance_ratio"] = closest.distance / pick.distance if pick.distance > 0 else None
        out["parameter_difference"] = {p: closest.params[p] - pick.params[p] for p in free}
        out["normalised_difference"] = {
            p: (closest.params[p] - pick.params[p]) / (bounds[p][1] - bounds[p][0]) for p in free
        }
    return out


def _progress_bar(progress: bool, total: int, method: str):
    if not progress:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:  # pragma: no cover - tqdm is a dependency
        return None
    return tqdm(
        total=total,
        desc=f"trim ({method})",
        unit="start",
        disable=None,
        file=sys.stderr,
        leave=True,
    )


__all__ = [
    "PARAMETERS",
    "DEFAULT_FIXED",
    "DEFAULT_K_BOUNDS",
    "DEFAULT_BOX",
    "ANGULAR",
    "TrimSolution",
    "TrimRun",
    "TrimResult",
    "TABLE_ROWS",
    "TrimTable",
    "trim_table",
    "to_csv",
    "default_bounds",
    "trim",
]
