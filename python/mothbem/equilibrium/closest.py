"""The closest equilibrium (``method="closest"``): the zero nearest to the reference, by a
constrained solve.

Minimise the normalised distance from the reference subject to ``eps = 0`` within the bounds
(:func:`scipy.optimize.minimize`, SLSQP or trust-constr, constraint Jacobian from one batched
kernel call), from the reference point and from the multi-start's nearest zeros, each end
polished onto the equilibrium by a short least-squares solve. The answer is compared with the
multi-start pick.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy import optimize

from mothbem.equilibrium.local import LocalSettings, LocalSolve, run_start
from mothbem.equilibrium.options import TrimOptions
from mothbem.equilibrium.problem import Abort, Converged, Problem
from mothbem.equilibrium.result import TrimSolution

Array = NDArray[np.float64]


@dataclass(frozen=True)
class ClosestOutcome:
    """The closest-equilibrium answer.

    Attributes
    ----------
    best : TrimSolution
        The closest feasible solve's point, or the multi-start pick if none was feasible.
    multistart : TrimSolution or None
        The multi-start pick, if it was a zero.
    comparison : dict
        See :attr:`mothbem.equilibrium.TrimResult.comparison`.
    """

    best: TrimSolution
    multistart: TrimSolution | None
    comparison: dict[str, Any]


def refine_closest(
    prob: Problem,
    pick: TrimSolution,
    zeros: Sequence[TrimSolution],
    *,
    tol: float,
    solve_tol: float,
    max_local: int,
    options: TrimOptions,
) -> ClosestOutcome:
    """Constrained solves from the reference and the nearest zeros; the nearest feasible end.

    A KeyboardInterrupt marks the search interrupted and keeps the multi-start pick.
    """
    space = prob.space
    starts = [prob.x_ref.clip(0.0, 1.0)]
    for z in sorted(zeros, key=lambda z: z.distance)[: options.closest_starts - 1]:
        starts.append((np.array([z.params[p] for p in space.free_names]) - space.lo) / space.width)
    try:
        ends = _solves(prob, starts, tol, solve_tol, max_local, options)
    except KeyboardInterrupt:
        prob.monitor.interrupted = True
        ends = []
    sols = [prob.solution(x, tol=tol, start=-1, evaluations=ev) for x, ev in ends]
    feasible = [s for s in sols if s.zero]
    tight = [s for s in feasible if s.max_residual <= solve_tol]
    best = min(tight or feasible, key=lambda s: s.distance) if feasible else pick
    ms_pick = pick if pick.zero else None
    comparison = compare(best if feasible else None, ms_pick, space.free_names, space.bounds, sols)
    return ClosestOutcome(best=best, multistart=ms_pick, comparison=comparison)


def _solves(
    prob: Problem,
    starts: Sequence[Array],
    tol: float,
    solve_tol: float,
    max_local: int,
    options: TrimOptions,
) -> list[tuple[Array, int]]:
    """Per start, the polished end point and the kernel evaluations used (until stopped)."""
    outs = []
    for x0 in starts:
        outs.append(_solve(prob, x0, tol, solve_tol, max_local, options))
        if prob.monitor.stop.is_set():
            break
    return outs


def _solve(
    prob: Problem, x0: Array, tol: float, solve_tol: float, max_local: int, options: TrimOptions
) -> tuple[Array, int]:
    """One constrained solve, then its polish: the end point and the evaluations used.

    The constrained solver is stopped once the distance changes by less than 1e-8 over two
    iterations at a point with every |eps| <= tol; the point is then polished onto the
    equilibrium with a short least-squares solve (dogbox, whose Gauss-Newton steps move it by
    the minimum amount, of the order of the remaining residual), to every |eps| <= solve_tol.
    """
    loc = LocalSolve(prob, solve_tol=-1.0, max_local=max_local, stop=prob.monitor.stop)
    exact = options.jacobian == "exact"
    con = _Constrained(loc, prob.x_ref, tol=tol, h=options.step, exact=exact)
    end = con.minimise(np.asarray(x0, dtype=float), options.closest_algorithm)
    used = loc.evaluations
    if not prob.monitor.stop.is_set():
        k = prob.space.size
        polish = LocalSettings(
            method="least_squares",
            solve_tol=solve_tol,
            max_local=max(max_local // 4, 4 * (k + 1)),
            central=False,
            step=options.step,
            exact=exact,
        )
        pol = run_start(prob, -1, end, polish, stop=prob.monitor.stop)
        used += pol.evaluations
        if np.all(np.isfinite(pol.residuals)):
            end = pol.x
    return end, used


class _Constrained:
    """Objective, constraint and stopping rule of one constrained solve."""

    def __init__(
        self, loc: LocalSolve, x_ref: Array, *, tol: float, h: float, exact: bool = False
    ) -> None:
        self.loc = loc
        self.exact = exact
        self.xr = x_ref
        self.tol = tol
        self.h = h
        self.hist: list[float] = []
        self.last: Array | None = None

    def cons(self, x: Array) -> Array:
        return self.loc.cached(np.clip(x, 0.0, 1.0))

    def cons_jac(self, x: Array) -> Array:
        x = np.clip(x, 0.0, 1.0)
        self.loc.cached(x)
        return self.loc.jac(x, central=False, h=self.h, exact=self.exact)

    def obj(self, x: Array) -> float:
        return float(np.sum((x - self.xr) ** 2))

    def obj_jac(self, x: Array) -> Array:
        return 2.0 * (x - self.xr)

    def watch(self, x: Array, *_: Any) -> None:
        x = np.clip(np.asarray(x, dtype=float), 0.0, 1.0)
        self.last = x
        hist = self.hist
        hist.append(math.sqrt(self.obj(x)))
        if (
            len(hist) >= 3
            and abs(hist[-1] - hist[-2]) < 1e-8
            and abs(hist[-2] - hist[-3]) < 1e-8
            and np.all(np.abs(self.cons(x)) <= self.tol)
        ):
            raise Converged

    def minimise(self, x0: Array, algorithm: str) -> Array:
        """The end point from ``x0`` (the last iterate if stopped early)."""
        self.last = x0
        k = x0.size
        try:
            if algorithm == "trust-constr":
                con = optimize.NonlinearConstraint(self.cons, 0.0, 0.0, jac=self.cons_jac)
                r = optimize.minimize(
                    self.obj,
                    x0,
                    jac=self.obj_jac,
                    method="trust-constr",
                    bounds=optimize.Bounds(np.zeros(k), np.ones(k)),
                    constraints=[con],
                    callback=self.watch,
                    options={"maxiter": 300, "gtol": 1e-10, "xtol": 1e-12},
                )
            else:
                r = optimize.minimize(
                    self.obj,
                    x0,
                    jac=self.obj_jac,
                    method="SLSQP",
                    bounds=[(0.0, 1.0)] * k,
                    callback=self.watch,
                    constraints=[{"type": "eq", "fun": self.cons, "jac": self.cons_jac}],
                    options={"maxiter": 300, "ftol": 1e-12},
                )
        except (Converged, Abort):
            return self.last
        return np.clip(r.x, 0.0, 1.0)


def compare(
    closest: TrimSolution | None,
    pick: TrimSolution | None,
    free: Sequence[str],
    bounds: Mapping[str, tuple[float, float]],
    solves: Sequence[TrimSolution],
) -> dict[str, Any]:
    """Distances of the closest equilibrium and the multi-start pick, and their differences."""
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


__all__ = ["ClosestOutcome", "refine_closest", "compare"]
