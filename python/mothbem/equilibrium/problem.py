"""The trim's residual problem: normalised parameter vectors to residuals, one batched kernel call.

:class:`Problem` maps a batch of points of a :class:`~mothbem.equilibrium.bounds.ParameterSpace`
to (7, 7) coefficient tables (each angle's mean and p-p set as
:func:`mothbem.conventions.fourier.set_mean_pp` sets them) and evaluates them in one kernel
call, through a :class:`~mothbem.model.evaluation.PreparedModel` made once per search; inside
the local solves, each residual and each exact Jacobian is one call of the same map held in the
kernel (:attr:`Problem.held`, a ``mothbem._core.TrimProblem``), and each solve's best point is
reported at the residuals the solve evaluated there. A
:class:`Monitor`, shared by every local solve of a search, counts the evaluations, calls the
user's callback, and stops the search (budget, interrupt, callback error) by raising
:class:`Abort` before a kernel call.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mothbem import _core
from mothbem.conventions.constants import Constants
from mothbem.conventions.fourier import scaled_series
from mothbem.equilibrium.bounds import (
    INDEX,
    MEAN_INDEX,
    PARAMETERS,
    PP_INDEX,
    ParameterSpace,
    parameter_directions,
)
from mothbem.equilibrium.result import TrimSolution
from mothbem.exceptions import InputError
from mothbem.geometry.morphology import Moth
from mothbem.kinematics.series import VARIABLES, Kinematics
from mothbem.model.aerodynamics import Aerodynamics
from mothbem.model.evaluation import DEFAULT_N_SAMPLES, MAX_SAMPLES, ModelOptions, PreparedModel
from mothbem.model.results import residuals

Array = NDArray[np.float64]

#: Residual value substituted inside the search for a non-finite model output (never reported
#: as a solution: every reported point is checked for it).
PENALTY = 1e3
#: The trim factors' places in a parameter vector.
_K_L, _K_D = INDEX["k_L"], INDEX["k_D"]


class Abort(Exception):
    """Stop the current local solve (interrupt, budget, or a later start not needed)."""


class Converged(Exception):
    """A local solve is done: a point with every |eps| <= solve_tol, or its budget ended."""


class Monitor:
    """Evaluation counts, the user's callback and the stop signal, shared by a search's threads.

    Parameters
    ----------
    callback : callable, optional
        ``callback(info)`` after every counted kernel call (see :func:`mothbem.trim`).
    max_evaluations : int, optional
        Kernel evaluations after which no further call is made.
    deadline : float, optional
        :func:`time.perf_counter` time after which no further call is made.
    """

    def __init__(
        self,
        callback: Callable[[dict[str, int]], Any] | None = None,
        max_evaluations: int | None = None,
        deadline: float | None = None,
    ) -> None:
        self.callback = callback
        self.max_evaluations = max_evaluations
        self.deadline = deadline
        self.lock = threading.Lock()
        self.stop = threading.Event()
        self.evaluations = 0
        self.calls = 0
        self.nonfinite = 0
        self.zeros_seen = 0
        self.starts_done = 0
        self.callback_error: BaseException | None = None
        self.interrupted = False

    def check(self) -> None:
        """Raise :class:`Abort` if the search is stopped or a budget is spent.

        Raises
        ------
        Abort
            The search is to stop: interrupted, out of evaluations or time, or cut short.
        """
        if self.stop.is_set():
            raise Abort
        if self.max_evaluations is not None and self.evaluations >= self.max_evaluations:
            raise Abort
        if self.deadline is not None and time.perf_counter() >= self.deadline:
            raise Abort

    def record(self, points: int, nonfinite: int, *, notify: bool) -> None:
        """Count a kernel call of ``points`` items; with ``notify``, call the callback.

        Raises
        ------
        Abort
            The callback raised KeyboardInterrupt, or the evaluation budget ran out.
        """
        with self.lock:
            self.evaluations += points
            self.calls += 1
            self.nonfinite += nonfinite
            snap = {
                "evaluations": self.evaluations,
                "calls": self.calls,
                "starts": self.starts_done,
                "zeros": self.zeros_seen,
            }
        if self.callback is None or not notify:
            return
        try:
            self.callback(snap)
        except KeyboardInterrupt:
            self.interrupted = True
            self.stop.set()
            raise Abort from None
        except BaseException as exc:  # re-raised by the driver
            self.callback_error = exc
            self.stop.set()
            raise Abort from None

    def progress(self, starts: int, zeros: int) -> None:
        """Publish the finished starts and zeros (shown to the callback)."""
        with self.lock:
            self.starts_done = starts
            self.zeros_seen = zeros


class Problem:
    """Residuals of normalised free-parameter vectors, through one batched kernel call.

    Parameters
    ----------
    moth : Moth
        The moth (its weight ``m g`` and ``r2`` scale the residuals).
    kin : Kinematics
        The start kinematics, flight condition applied: the waveforms every point keeps.
    space : ParameterSpace
        The free parameters and their bounds.
    n_samples
        As for :func:`mothbem.evaluate_batch`.
    model_options
        As for :func:`mothbem.evaluate_batch`.
    constants
        As for :func:`mothbem.evaluate_batch`.
    aerodynamics
        As for :func:`mothbem.evaluate_batch`.
    body_drag : bool
        Add the body's parasite drag force to the residuals.
    inertial : bool
        Add the wings' inertial force to the residuals.
    jacobian_samples : int, optional
        Samples per wingstroke of :meth:`jacobian` (default ``n_samples``).
    monitor : Monitor, optional
        Counts and stops (default: a new one without budgets).
    """

    def __init__(
        self,
        moth: Moth,
        kin: Kinematics,
        space: ParameterSpace,
        *,
        n_samples: int = DEFAULT_N_SAMPLES,
        model_options: ModelOptions | None = None,
        constants: Constants | None = None,
        body_drag: bool = False,
        inertial: bool = False,
        monitor: Monitor | None = None,
        aerodynamics: Aerodynamics | None = None,
        jacobian_samples: int | None = None,
    ) -> None:
        self.moth = moth
        # Each residual's and Jacobian's samples on the kernel's thread pool (set by the
        # multi-start when it runs one start at a time on the main thread; the same bits)
        self.kernel_parallel = False
        self.jacobian_samples = jacobian_samples or n_samples
        if self.jacobian_samples > MAX_SAMPLES:
            raise InputError(
                f"jacobian_samples must be <= {MAX_SAMPLES}, got {self.jacobian_samples}"
            )
        self.aerodynamics = aerodynamics
        self.space = space
        self.table0 = np.array(kin.as_array(), dtype=float)
        self.name = kin.name
        self.pp0 = np.array([kin.pp(v) for v in VARIABLES[:5]])
        # Each angle's harmonics per unit p-p ratio (0 for a constant series, whose p-p the
        # parameter space never moves): the tables are ``a0 = mean``, harmonics times pp/pp0.
        self._flat = self.pp0 == 0.0
        self._live = ~self._flat
        self.x_ref = space.normalise(space.ref)
        self.model_options = model_options
        self.constants = constants or Constants()
        self.kernel = PreparedModel(
            moth,
            n_samples=n_samples,
            options=model_options,
            constants=self.constants,
            aerodynamics=aerodynamics,
        )
        self.n_samples = self.kernel.n_samples
        self.body_drag = body_drag
        self.inertial = inertial
        self.monitor = monitor or Monitor()
        self.weight = moth.body.mass * self.constants.g
        self.r2 = moth.wing.r2

    def tables(self, p: Array) -> Array:
        """(B, 7, 7) coefficient tables from (B, 14) parameter vectors (vectorised: the p-p
        ratios to the start's, then :func:`~mothbem.conventions.fourier.scaled_series`, as
        :func:`~mothbem.conventions.fourier.set_mean_pp` does after its checks)."""
        t = np.empty((p.shape[0], 7, 7))
        t[:] = self.table0
        scale = np.zeros((p.shape[0], 5))
        np.divide(p[:, PP_INDEX], self.pp0, out=scale, where=self._live)
        t[:, :5] = scaled_series(self.table0[:5], p[:, MEAN_INDEX], scale)
        return t

    def evaluate(self, p: Array) -> Array:
        """(B, 3) residuals at (B, 14) parameter vectors, possibly non-finite: one kernel call."""
        out = self.kernel.means(self.tables(p), p[:, 0], p[:, 1], p[:, _K_L], p[:, _K_D])
        res = residuals(out.force_mean, out.moment_mean, self.weight, self.r2)
        if self.body_drag or self.inertial:
            extra = np.zeros((p.shape[0], 3))
            if self.body_drag:
                extra += out.body_drag_mean
            if self.inertial:
                extra += out.inertial_force_mean
            res[:, 0] += extra[:, 0] / self.weight
            res[:, 1] += extra[:, 2] / self.weight
        return res

    @cached_property
    def directions(self) -> dict[str, Array]:
        """How the free unknowns move the kernel's inputs (the same at every point: the map
        from parameters to coefficients is linear in each, :func:`parameter_directions`)."""
        return parameter_directions(self.table0, self.pp0, [PARAMETERS[i] for i in self.space.free])

    @cached_property
    def held(self) -> _core.TrimProblem:
        """The search's model, start table, parameter layout, bounds and :attr:`directions`
        held in the kernel: each residual and each Jacobian of a local solve is then one call
        from the normalised point (the arithmetic of :meth:`evaluate` and of
        :meth:`PreparedModel.jacobian <mothbem.model.prepared.PreparedModel.jacobian>`)."""
        d = self.directions
        s = self.space
        return _core.TrimProblem(
            self.kernel.model,
            np.ascontiguousarray(self.table0),
            np.ascontiguousarray(self.pp0, dtype=float),
            [int(i) for i in MEAN_INDEX],
            [int(i) for i in PP_INDEX],
            [INDEX[k] for k in ("n", "beta_r", "k_L", "k_D")],
            np.ascontiguousarray(s.start, dtype=float),
            [int(i) for i in s.free],
            np.ascontiguousarray(s.lo, dtype=float),
            np.ascontiguousarray(s.hi, dtype=float),
            self.weight,
            self.r2,
            bool(self.body_drag),  # as the Python path reads them (``if self.body_drag``)
            bool(self.inertial),
            self.n_samples,
            self.jacobian_samples,
            *(np.ascontiguousarray(d[k], dtype=float)
              for k in ("dcoeffs", "dn", "dbeta_r", "dk_L", "dk_D")),
        )  # fmt: skip

    def jacobian(self, x: Array) -> Array | None:
        """(3, k) exact Jacobian of the residuals at normalised point ``x``, of the means
        sampled at ``jacobian_samples`` (counted as ``k`` evaluations), or None where the model
        is not finite there.

        Raises
        ------
        Abort
            The search is stopped or a budget is spent.
        """
        self.monitor.check()
        try:
            J, ok = self.held.jacobian(np.ascontiguousarray(x, dtype=float), self.kernel_parallel)
        except InputError:  # the kernel refused the point (not finite there)
            ok = False
        self.monitor.record(self.space.size, 0 if ok else 1, notify=True)
        return J if ok else None

    def residuals_full(self, p: Array, *, count: bool = True, check_stop: bool = True) -> Array:
        """(B, 3) residuals at (B, 14) parameter vectors, non-finite rows set to :data:`PENALTY`.

        With ``check_stop``, a stopped search or a spent budget raises :class:`Abort` first and
        the callback is called after; with ``count``, the call is counted.
        """
        if check_stop:
            self.monitor.check()
        res = self.evaluate(p)
        bad = np.logical_not(np.isfinite(res).all(axis=1))
        if count:
            self.monitor.record(p.shape[0], int(bad.sum()), notify=check_stop)
        if bad.any():
            res[bad] = PENALTY
        return res

    def residuals(self, x: Array, **kw: Any) -> Array:
        """(B, 3) residuals at (B, k) normalised points (see :meth:`residuals_full`): one call
        of :attr:`held`, the same numbers as ``residuals_full(space.full(x))``."""
        if kw:
            return self.residuals_full(self.space.full(x), **kw)
        self.monitor.check()
        x2 = np.ascontiguousarray(np.atleast_2d(x), dtype=float)
        res = self.held.residuals(x2, self.kernel_parallel)
        bad = np.logical_not(np.isfinite(res).all(axis=1))
        self.monitor.record(res.shape[0], int(bad.sum()), notify=True)
        if bad.any():
            res[bad] = PENALTY
        return res

    def solution(
        self,
        x: Array,
        *,
        tol: float,
        start: int = -1,
        evaluations: int = 0,
        residuals: Array | None = None,
    ) -> TrimSolution:
        """A :class:`TrimSolution` at normalised point ``x``: its ``residuals`` as a solve
        evaluated them there, or re-evaluated (counted, unstoppable) when not given.

        ``residuals`` must come from this problem's :meth:`residuals` at exactly ``x`` (as a
        local solve's best point and residuals do): the same parameter vector, tables and
        kernel call, so the same numbers as a re-evaluation. A non-finite point (its rows set
        to :data:`PENALTY`, or not finite) is re-evaluated, and raises as below.

        Raises
        ------
        FloatingPointError
            The model's residuals there are not finite.
        """
        p = self.space.full(np.asarray(x, dtype=float)[None])
        if (
            residuals is not None
            and np.isfinite(residuals).all()
            and not np.any(residuals == PENALTY)
        ):
            res = np.array(residuals, dtype=float)
        else:
            res = self.residuals_full(p, check_stop=False)[0]
        if np.any(res == PENALTY):
            raise FloatingPointError(f"the model returned non-finite residuals at {p[0]}")
        params = {name: float(v) for name, v in zip(PARAMETERS, p[0])}
        kin = Kinematics.from_array(
            params["n"],
            params["beta_r"],
            self.tables(p)[0],
            name=f"{self.name or 'kinematics'} (trimmed)",
        )
        return TrimSolution(
            params=params,
            kinematics=kin,
            k_L=params["k_L"],
            k_D=params["k_D"],
            residuals=res,
            cost=float(np.sum(res**2)),
            distance=float(self.space.distance(p)[0]),
            zero=bool(np.all(np.abs(res) <= tol)),
            start=start,
            evaluations=evaluations,
        )


__all__ = ["PENALTY", "Abort", "Converged", "Monitor", "Problem"]
