"""One local solve of the trim search, from one start (least squares or bounded Nelder-Mead).

Both run on the free parameters normalised to [0, 1]. The least-squares Jacobian is by finite
differences, all its points evaluated in one batched kernel call, or exact (the kernel's
forward mode, :meth:`Problem.jacobian`). A solve ends at the first
evaluated point with every ``|eps_i| <= solve_tol``, when its budget of kernel evaluations is
spent, when the solver converges by itself, or when the search stops it.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray
from scipy import optimize

from mothbem.equilibrium.problem import Abort, Converged, Problem
from mothbem.equilibrium.result import TrimRun

Array = NDArray[np.float64]


class StopFlag(Protocol):
    """Anything with ``is_set()``: a :class:`threading.Event` or :class:`AnyEvent`."""

    def is_set(self) -> bool: ...


class AnyEvent:
    """``is_set`` is True when any of the events is set."""

    def __init__(self, *events: threading.Event) -> None:
        self.events = events

    def is_set(self) -> bool:
        """Whether any of the events is set."""
        return any(e.is_set() for e in self.events)


@dataclass(frozen=True)
class LocalSettings:
    """How a local solve runs.

    Attributes
    ----------
    method : {"least_squares", "nelder-mead"}
        The local solver.
    solve_tol : float
        Stop at the first evaluated point with every ``|eps_i| <= solve_tol`` (-1: never).
    max_local : int
        Kernel evaluations allowed.
    central : bool
        Central (else forward) finite differences.
    step : float
        Finite-difference step, normalised.
    exact : bool
        Exact Jacobians (then ``central`` and ``step`` serve only where the model is not
        finite and the differences stand in).
    """

    method: str
    solve_tol: float
    max_local: int
    central: bool = False
    step: float = 1e-6
    exact: bool = False


class LocalSolve:
    """State of one local solve: evaluation count, best point seen, early stop."""

    def __init__(self, prob: Problem, solve_tol: float, max_local: int, stop: StopFlag) -> None:
        self.prob = prob
        self.solve_tol = solve_tol
        self.max_local = max_local
        self.stop = stop
        self.evaluations = 0
        self.best_x: Array | None = None
        self.best_res: Array | None = None
        self.best_cost = np.inf
        self.cache_x: Array | None = None
        self.cache_r: Array | None = None

    def eval(self, X: Array) -> Array:
        """(B, 3) residuals at (B, k) normalised points; tracks the best, stops early.

        Raises
        ------
        _Abort
            The search is to stop (interrupt, budget, or a later start no longer needed).
        _Converged
            A point with every |eps| <= solve_tol was evaluated.
        """
        if self.stop.is_set():
            raise Abort
        if self.evaluations >= self.max_local:
            raise Converged  # local budget: end with the best point so far
        R = self.prob.residuals(X)
        self.evaluations += X.shape[0]
        cost = np.sum(R**2, axis=1)
        i = int(np.argmin(cost))
        if cost[i] < self.best_cost:
            self.best_cost = float(cost[i])
            self.best_x = X[i].copy()
            self.best_res = R[i].copy()
        if np.max(np.abs(R[i])) <= self.solve_tol:
            raise Converged
        return R

    def fun(self, x: Array) -> Array:
        """Residuals at one point (remembered for a forward-difference Jacobian there)."""
        r = self.eval(x[None])[0]
        self.cache_x, self.cache_r = x.copy(), r
        return r

    def cached(self, x: Array) -> Array:
        """Residuals at ``x``, from the last :meth:`fun` call if it was at ``x``."""
        if self.cache_x is not None and self.cache_r is not None:
            if np.array_equal(self.cache_x, x):
                return self.cache_r
        return self.fun(x)

    def jac(self, x: Array, *, central: bool, h: float, exact: bool = False) -> Array:
        """(3, k) Jacobian at ``x``: exact, or by finite differences in one kernel call.

        An exact Jacobian counts as the ``k`` evaluations it replaces; where the model is not
        finite it falls back to the differences.

        Raises
        ------
        Abort, Converged
            As :meth:`eval`.
        """
        if exact:
            if self.stop.is_set():
                raise Abort
            if self.evaluations >= self.max_local:
                raise Converged
            J = self.prob.jacobian(x)
            self.evaluations += x.size
            if J is not None:
                return J
        if central:
            return self._jac_central(x, h)
        k = x.size
        steps = np.where(x + h <= 1.0, h, -h)  # one-sided step that stays in bounds
        X = np.broadcast_to(x, (k, k)).copy()
        X[np.arange(k), np.arange(k)] += steps
        if (
            self.cache_x is not None
            and self.cache_r is not None
            and np.array_equal(self.cache_x, x)
        ):
            R = self.eval(X)
            f0 = self.cache_r
        else:
            R = self.eval(np.vstack([X, x[None]]))
            f0, R = R[-1], R[:-1]
        return ((R - f0[None, :]) / steps[:, None]).T

    def _jac_central(self, x: Array, h: float) -> Array:
        k = x.size
        lo = np.clip(x - h, 0.0, 1.0)
        hi = np.clip(x + h, 0.0, 1.0)
        X = np.concatenate([np.broadcast_to(x, (k, k)).copy(), np.broadcast_to(x, (k, k)).copy()])
        X[np.arange(k), np.arange(k)] = hi
        X[k + np.arange(k), np.arange(k)] = lo
        R = self.eval(X)
        return ((R[:k] - R[k:]) / (hi - lo)[:, None]).T


def _solve_least_squares(
    loc: LocalSolve, x0: Array, *, central: bool, h: float, exact: bool = False
) -> None:
    optimize.least_squares(
        loc.fun,
        x0,
        jac=lambda x: loc.jac(x, central=central, h=h, exact=exact),
        bounds=(0.0, 1.0),
        method="dogbox",
        x_scale=1.0,
        ftol=1e-12,
        xtol=1e-12,
        gtol=1e-12,
        max_nfev=10_000,
    )


def _solve_nelder_mead(loc: LocalSolve, x0: Array) -> None:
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


def run_start(
    prob: Problem, index: int, x0: Array, settings: LocalSettings, stop: StopFlag
) -> TrimRun:
    """One local solve from normalised ``x0``; its best point, residuals and status.

    A KeyboardInterrupt inside marks the whole search interrupted (and stops it).
    """
    loc = LocalSolve(prob, settings.solve_tol, settings.max_local, stop)
    status = "converged"
    try:
        if settings.method == "nelder-mead":
            _solve_nelder_mead(loc, x0)
        else:
            _solve_least_squares(
                loc, x0, central=settings.central, h=settings.step, exact=settings.exact
            )
    except Converged:
        missed = loc.best_res is None or np.max(np.abs(loc.best_res)) > settings.solve_tol
        status = "max_local" if missed else "zero"
    except Abort:
        status = "aborted"
    except KeyboardInterrupt:
        prob.monitor.interrupted = True
        prob.monitor.stop.set()
        status = "aborted"
    if loc.best_x is None or loc.best_res is None:
        x, r = x0.copy(), np.full(3, np.inf)
    else:
        x, r = loc.best_x, loc.best_res
    return TrimRun(index=index, x0=x0, x=x, residuals=r, evaluations=loc.evaluations, status=status)


__all__ = ["AnyEvent", "LocalSettings", "LocalSolve", "run_start"]
