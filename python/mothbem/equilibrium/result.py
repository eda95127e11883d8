"""What a trim search returns: its solutions, its local solves and the result (all frozen), and
the Table S4-style tables of results."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mothbem.equilibrium.options import TrimOptions
from mothbem.equilibrium.table import TABLE_ROWS, TrimTable, column, units
from mothbem.exceptions import InputError
from mothbem.kinematics.series import Kinematics

Array = NDArray[np.float64]


def _read_only(*arrays: Array) -> None:
    for a in arrays:
        a.flags.writeable = False


@dataclass(frozen=True)
class TrimSolution:
    """One parameter set of a trim search and its residuals.

    Attributes
    ----------
    params : dict of str to float
        All fourteen :data:`~mothbem.equilibrium.PARAMETERS` (Hz, rad, dimensionless k).
    kinematics : Kinematics
        The trimmed kinematics (flight condition included).
    k_L, k_D : float
        Trim factors on the lift and drag coefficients.
    residuals : ndarray, shape (3,)
        ``(eps1, eps2, eps3)`` of docs/model.md section 9, dimensionless (read-only).
    cost : float
        ``G = sum(eps^2)``.
    distance : float
        Normalised distance from the reference (:mod:`mothbem.equilibrium.search`).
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

    def __post_init__(self) -> None:
        _read_only(self.residuals)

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
        Normalised start point of the free parameters (read-only).
    x : ndarray
        Normalised end point (the best point the solve evaluated; read-only).
    residuals : ndarray, shape (3,)
        Residuals at ``x`` (read-only).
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

    def __post_init__(self) -> None:
        _read_only(self.x0, self.x, self.residuals)

    @property
    def cost(self) -> float:
        """``G`` at ``x``."""
        return float(np.sum(self.residuals**2))

    def is_zero(self, tol: float) -> bool:
        """Every ``|eps_i| <= tol`` at ``x``."""
        return bool(np.all(np.abs(self.residuals) <= tol))


@dataclass(frozen=True)
class TrimResult:
    """Outcome of :func:`~mothbem.equilibrium.trim` (frozen: built once, when the search ends).

    Attributes
    ----------
    best : TrimSolution
        The chosen zero (nearest to the reference), or, if none was found, the lowest-cost point
        (then ``trimmed`` is False and it is not a trim).
    zeros : tuple of TrimSolution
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
    default_bounds : frozenset of str
        Free parameters whose bounds came from :data:`DEFAULT_BOX` (not observed ranges).
    free, fixed : tuple of str
        Parameter names.
    runs : tuple of TrimRun
        Every counted local solve.
    stop_reason : str
        ``"n_zeros"``, ``"max_starts"``, ``"max_evaluations"``, ``"max_time"`` or
        ``"interrupted"``.
    multistart : TrimSolution or None
        ``method="closest"``: the multi-start pick the closest equilibrium is compared with.
    comparison : dict or None
        ``method="closest"``: distances of both answers and their parameter differences.
    name : str or None
        A label (table column).
    nonfinite_evaluations : int
        Evaluations of the multi-start whose residuals were not finite.
    options : TrimOptions
        The solver settings used.
    """

    best: TrimSolution
    zeros: tuple[TrimSolution, ...]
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
    default_bounds: frozenset[str]
    free: tuple[str, ...]
    fixed: tuple[str, ...]
    runs: tuple[TrimRun, ...] = field(default=(), repr=False)
    stop_reason: str = ""
    multistart: TrimSolution | None = None
    comparison: dict[str, Any] | None = None
    name: str | None = None
    nonfinite_evaluations: int = 0
    options: TrimOptions = field(default_factory=TrimOptions, repr=False)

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

    Raises
    ------
    InputError
        ``results`` is empty or not a mapping, or one of its values is not a TrimResult.
    """
    if not isinstance(results, Mapping) or not results:
        raise InputError("results must be a non-empty mapping of name -> TrimResult")
    cols: dict[str, list[float]] = {}
    trimmed: dict[str, bool] = {}
    for name, res in results.items():
        if not isinstance(res, TrimResult):
            raise InputError(f"results[{name!r}] must be a TrimResult, got {type(res).__name__}")
        cols[str(name)] = column(res.best.residuals, res.best.params, degrees=degrees)
        trimmed[str(name)] = bool(res.trimmed)
    quantities = tuple(q for q, _, _ in TABLE_ROWS)
    return TrimTable(quantities, units(degrees=degrees), cols, trimmed)


def to_csv(
    table: TrimTable | Mapping[str, TrimResult] | TrimResult,
    path: str | os.PathLike[str],
    *,
    degrees: bool = True,
    digits: int | None = None,
) -> Path:
    """Write a :class:`TrimTable` (or the table of one or many results) to CSV, atomically.

    Parameters
    ----------
    table : TrimTable, mapping of str to TrimResult, or TrimResult
        The table, or the results to tabulate (see :func:`trim_table`).
    path : path-like
        The CSV file (parent directories are made).
    degrees : bool
        Angles in degrees (default) or radians, when the table is made here.
    digits : int, optional
        Round the values to this many decimals (default: full precision).

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    InputError
        ``table`` is a mapping that :func:`trim_table` rejects.
    """
    if isinstance(table, TrimResult):
        table = table.table(degrees=degrees)
    elif not isinstance(table, TrimTable):
        table = trim_table(table, degrees=degrees)
    return table.to_csv(path, digits=digits)


__all__ = ["TrimSolution", "TrimRun", "TrimResult", "trim_table", "to_csv"]
