"""Trim search: bounded, multi-start search for force and moment equilibrium (docs/model.md
section 9).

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

Bounds
------
The bounds of the SI are the observed per-wingstroke ranges (``KinematicsSet.bounds``). A range
observed over few wingstrokes (fewer than 10: ``bounds_count=``, or a ``KinematicsSet`` passed as
``bounds``) is narrow, and the search may end on a bound without a zero; ``trim`` then warns
(:class:`~mothbem.exceptions.TrimWarning`) but never widens the bounds by itself.
``bounds_margin=m`` widens every given bound by ``m`` times its width on both sides,
``(lo - m (hi - lo), hi + m (hi - lo))``, a p-p's lower bound stopping at 0 (a frequency's
lower bound must stay above 0); bounds not given (the default box, ``k_L``, ``k_D``) are not
widened. ``TrimResult.settings`` records the margin and the bounds as given;
:attr:`TrimResult.at_bounds` lists the parameters on a bound at the answer and
:meth:`TrimResult.diagnosis` what to try when it did not trim.

Search
------
Multi-start local solves from points spread over the bounds (a scrambled Sobol sequence, or
Latin hypercube, seeded; the first start is the given kinematics itself;
:mod:`~mothbem.equilibrium.multistart`), each on parameters
normalised to [0, 1] by their bounds, until ``n_zeros`` zeros are found or the budget
(``max_starts``, ``max_evaluations``, ``max_time``) ends.

* ``method="least_squares"`` (default): :func:`scipy.optimize.least_squares` on the three
  residuals with bounds, its ``"dogbox"`` algorithm (a rectangular trust region; variables at
  a bound leave the step). The problem is under-determined (3 equations, up to 14 unknowns),
  which Gauss-Newton handles well: each step heads for the nearest point of the
  9-or-more-dimensional zero set, and a start typically reaches ``|eps| < 1e-5`` in 4-6
  Jacobians. (``"trf"``, scipy's default, took about six times as many evaluations on the
  example moth: its scaling by the distance to the bounds shortens the steps near them.) The
  Jacobian is exact by default (the kernel's forward mode, of the means at
  ``TrimOptions.jacobian_samples``), or by finite differences, all its points evaluated in ONE
  batched, parallel kernel call (forward: ``n_free`` points, reusing the residuals at the
  current point; central: ``2 n_free``).
* ``method="nelder-mead"``: bounded Nelder-Mead (:func:`scipy.optimize.minimize`,
  ``method="Nelder-Mead"`` with bounds, adaptive parameters) on the cost ``G``, for comparison
  with the SI's ``fminsearchbnd``. One kernel evaluation per function call, so it is slow.
* ``method="closest"``: the least-squares multi-start, then a constrained solve for the
  *closest equilibrium*: minimise the distance below subject to ``eps = 0`` within the bounds
  (:func:`scipy.optimize.minimize`, SLSQP, constraint Jacobian from one batched kernel call),
  started from the reference point and from the nearest multi-start zeros
  (:mod:`~mothbem.equilibrium.closest`). :attr:`TrimResult.comparison` compares its answer
  with the multi-start pick.

Several starts run at once on a thread pool (``n_workers``, default the kernel's thread count);
the kernel releases the GIL and each call is itself parallel over its batch. With one worker,
called from the main thread, each single-point residual and each exact Jacobian has its
samples split over the kernel's threads instead (the same bits as on one thread; a residual of
the example moth at 512 samples took 360 us instead of 497 us on two cores). From a sweep's or
Dask's worker thread, where the cores are taken already, it stays on its thread.
Measured on two cores (``benches/bench_trim.py``), before that split: least squares gained
~15 % from a second worker; Nelder-Mead, all single-point calls, 1.6 times with two. Results
are collected in start order, and the zeros counted are those of the first starts, so the
answer does not depend on thread timing or ``n_workers``: the same seed gives the same answer.
(The evaluation count may differ slightly: starts still running when the last zero is found are
cut short.)

A local solve (:mod:`~mothbem.equilibrium.local`) stops as soon as any point it evaluates has
every ``|eps_i| <= solve_tol`` (default ``tol / 1000``), or when the solver itself converges.
The solver settings (the Jacobian, exact or by finite differences, with its samples or step;
``solve_tol``, the sampler, the local budget, the closest-mode settings) are
:class:`~mothbem.equilibrium.options.TrimOptions`, passed as ``solver=`` (``options=`` is the
model switches, :class:`~mothbem.ModelOptions`, as everywhere in mothbem).

Choosing
--------
Among the zeros the one nearest to the reference is chosen (:mod:`~mothbem.equilibrium.pick`),
by the normalised distance

``D = sqrt( sum_{free i} ((p_i - p_ref,i) / (hi_i - lo_i))^2 )``

where ``p_ref`` is the start kinematics (the species' mean) for kinematic parameters and 1 for
``k_L`` and ``k_D``, and ``[lo_i, hi_i]`` the bounds. Fixed parameters do not count. A species
that does not trim is reported with the lowest-cost point found, ``trimmed=False``.

Force terms
-----------
Aerodynamic forces only by default (docs/model.md section 9). ``body_drag=True`` adds the body's
parasite drag force, ``-1/2 rho C_D,b S_b |V_b| V_b`` with ``C_D,b``, ``S_b`` and ``chi_e`` of
docs/model.md section 7 (the force whose power is the parasite power), acting at the COM (no
moment); body lift is not included. ``inertial=True`` adds the wings' inertial force of
docs/model.md section 6 (both wings). Its wingstroke mean is zero by construction, so it
changes the residuals by round-off only; docs/model.md defines no inertial moment, so none is
added to ``eps3``. Both extra terms are the kernel's (the batch returns their means).

Interrupting
------------
Ctrl-C (KeyboardInterrupt) during a search, or a callback raising KeyboardInterrupt, stops it:
once its workers have stopped, :func:`trim` raises
:class:`~mothbem.exceptions.TrimInterrupted` (a KeyboardInterrupt) whose ``result`` is what was
found so far, with ``interrupted=True``; starts cut short contribute the best point they had
evaluated.
"""

from __future__ import annotations

import inspect
import time
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from mothbem import _core  # type: ignore[attr-defined, unused-ignore]  # no stub yet
from mothbem._util.renamed import Rename, apply_renames, renamed
from mothbem._util.validate import finite_scalar, positive_int
from mothbem.conventions.constants import Constants
from mothbem.equilibrium.bounds import (
    MIN_BOUND_WINGSTROKES,
    ParameterSpace,
    check_bounds,
    check_fixed,
    resolve_space,
    widen_bounds,
)
from mothbem.equilibrium.closest import ClosestOutcome, refine_closest
from mothbem.equilibrium.local import LocalSettings
from mothbem.equilibrium.multistart import (
    Budget,
    MultistartOutcome,
    run_multistart,
    start_points,
)
from mothbem.equilibrium.options import TrimOptions
from mothbem.equilibrium.pick import pick
from mothbem.equilibrium.problem import Monitor, Problem
from mothbem.equilibrium.result import TrimResult, TrimSolution
from mothbem.exceptions import InputError, TrimInterrupted, TrimWarning
from mothbem.geometry.morphology import Moth
from mothbem.kinematics.series import Kinematics, check_condition
from mothbem.model.aerodynamics import Aerodynamics
from mothbem.model.evaluation import DEFAULT_N_SAMPLES, ModelOptions, PreparedModel
from mothbem.provenance import model_settings

if TYPE_CHECKING:
    from mothbem.kinematics.wingstrokes import KinematicsSet

METHODS = ("least_squares", "nelder-mead", "closest")


def _is_solver_settings(value: Any) -> bool:
    """Whether an ``options=`` value is the trim's solver settings (its meaning before the
    vocabulary's one ``options``: a TrimOptions or a dict of its fields)."""
    return isinstance(value, (TrimOptions, Mapping))


#: trim's renamed keywords (the old spellings work for one release, with a DeprecationWarning):
#: ``options=`` given solver settings is ``solver=``; ``model_options=`` is ``options=``.
TRIM_RENAMES: dict[str, Rename] = {
    "options": ("solver", _is_solver_settings),
    "model_options": "options",
}


@renamed(**TRIM_RENAMES)
def trim(
    moth: Moth,
    kinematics: Kinematics,
    *,
    bounds: Mapping[str, Sequence[float]] | KinematicsSet | None = None,
    bounds_margin: float = 0.0,
    bounds_count: int | None = None,
    condition: str | float = "recorded",
    method: Literal["least_squares", "nelder-mead", "closest"] = "least_squares",
    fixed: Iterable[str] | None = None,
    k_L: float = 1.0,
    k_D: float = 1.0,
    n_zeros: int = 10,
    tol: float = 0.01,
    max_starts: int = 200,
    max_evaluations: int | None = None,
    max_time: float | None = None,
    seed: int | None = 0,
    n_workers: int | None = None,
    options: ModelOptions | None = None,
    constants: Constants | None = None,
    n_samples: int = DEFAULT_N_SAMPLES,
    aerodynamics: Aerodynamics | None = None,
    body_drag: bool = False,
    inertial: bool = False,
    clip_start: bool = False,
    solver: TrimOptions | Mapping[str, Any] | None = None,
    callback: Callable[[dict[str, int]], Any] | None = None,
    progress: bool = True,
    name: str | None = None,
) -> TrimResult:
    """Search for force and moment equilibrium (docs/model.md section 9; the module docstring).

    Parameters
    ----------
    moth : Moth
        The moth (``body.mass`` > 0 sets the weight the residuals are relative to).
    kinematics : Kinematics
        Start kinematics: the species' mean; the reference of the distance and the first start.
    bounds : mapping of str to (float, float), or KinematicsSet, optional
        ``name -> (lo, hi)``, Hz / rad, e.g. ``KinematicsSet.bounds`` (or the set itself: its
        bounds and kept wingstrokes). Free parameters not given: :data:`DEFAULT_BOX` around the
        start (``TrimResult.default_bounds``), :data:`DEFAULT_K_BOUNDS` for ``k_L``, ``k_D``.
    bounds_margin : float
        Widen each given bound by this fraction of its width on both sides (module docstring).
    bounds_count : int, optional
        Wingstrokes the given bounds come from: fewer than 10 without a margin warns.
    condition : "recorded" or float
        Flight condition: the kinematics' own u(t), w(t), or a mean forward speed U, m/s.
    method : {"least_squares", "nelder-mead", "closest"}
        Local solver, or least squares then the closest equilibrium.
    fixed : iterable of str, optional
        Parameters held at their start values; default ``{"chi_pp", "beta_pp"}``.
    k_L : float
        Start value of the lift factor (the reference for the distance is always 1).
    k_D : float
        Start value of the drag factor (the reference for the distance is always 1).
    n_zeros : int
        Stop after ``n_zeros`` zeros.
    tol : float
        A zero has every ``|eps_i| <= tol``.
    max_starts : int
        Budget of local solves (the first included).
    max_evaluations : int or None
        Budget of kernel evaluations; None for no limit.
    max_time : float or None
        Budget of wall time, s; None for no limit.
    seed : int or None
        Seed of the start sequence (None: fresh entropy, not reproducible).
    n_workers : int, optional
        Starts solved at once on a thread pool; default the kernel's thread count.
    options : ModelOptions, optional
        Model switches, as for :func:`mothbem.evaluate` (before 0.2: ``model_options=``).
    constants : Constants, optional
        Physical constants, as for :func:`mothbem.evaluate`.
    n_samples : int, optional
        Samples per wingstroke, as for :func:`mothbem.evaluate`.
    aerodynamics : Aerodynamics, optional
        The coefficient set (docs/model.md 4.8); default the SI's Manduca set.
    body_drag : bool
        Add the body's parasite drag force to the residuals.
    inertial : bool
        Add the wings' inertial force to the residuals.
    clip_start : bool
        Move a start outside its bounds onto them (a warning) instead of raising.
    solver : TrimOptions or dict, optional
        Solver settings (:class:`TrimOptions` or a dict of its fields: Jacobian, ``solve_tol``,
        sampler, local budget, closest mode; ``options=`` before 0.2, with a warning).
    callback : callable, optional
        ``callback(info)`` after every kernel call, maybe from a worker thread (``info``:
        ``evaluations``, ``calls``, ``starts``, ``zeros``); KeyboardInterrupt stops the search.
    progress : bool
        tqdm progress bar on stderr (shown only when stderr is a terminal).
    name : str, optional
        A label (table column); default the moth's name.

    Returns
    -------
    TrimResult

    Raises
    ------
    InputError
        Before any search, for any invalid input (the message names the parameter).
    TrimInterrupted
        On Ctrl-C, once the workers stopped: a KeyboardInterrupt whose ``.result`` is the rest.

    Warns
    -----
    TrimWarning
        Bounds from few wingstrokes without a margin, a start moved onto its bounds, non-finite
        evaluations.
    """
    t_begin = time.perf_counter()
    a = _Arguments.check(
        moth, kinematics, method, condition, (max_starts, max_evaluations, max_time, t_begin),
        (n_zeros, tol, n_samples, n_workers), solver, k_L, k_D, seed, callback,
    )  # fmt: skip
    kin0, condition, budget, opts, solve_tol = a.kin0, a.condition, a.budget, a.opts, a.solve_tol
    n_zeros, tol, n_samples, n_workers, k_L, k_D = a.counts + (a.k_L, a.k_D)
    space, record = _space(kin0, bounds, bounds_margin, bounds_count, fixed, k_L, k_D, clip_start)
    monitor = Monitor(callback, budget.max_evaluations, budget.deadline)
    model = (options, constants, body_drag, inertial)
    prob, model_record = _problem(
        moth, kin0, space, n_samples, model, monitor, condition, aerodynamics, opts
    )
    start = prob.solution(space.normalise(space.start), tol=tol, start=-1)
    search = _Search(prob, method, condition, opts, tol=tol, solve_tol=solve_tol, t_begin=t_begin)
    starts = {"n_zeros": n_zeros, "k_L_start": k_L, "k_D_start": k_D, "n_workers": n_workers}
    search.settings = {**model_record, **budget.as_record(), **record, **starts, "seed": seed}
    found = search.multistart(budget, seed, n_zeros, n_workers, progress)
    return search.finish(found, start, name=name or moth.name)


def check_trim_options(moth: Moth, kinematics: Kinematics, **options: Any) -> None:
    """Check :func:`trim`'s keywords ``options`` with trim's own checks, before any search, as
    far as they do not depend on the start kinematics' parameter space (a start outside its
    bounds, a free p-p of a constant series are found by :func:`trim` itself): what a sweep
    checks once for all its cases.

    Raises
    ------
    InputError
        An unknown keyword, or any value :func:`trim` refuses (the message names it).
    """
    options = apply_renames("trim()", TRIM_RENAMES, options)
    try:
        bound = inspect.signature(trim).bind(moth, kinematics, **options)
    except TypeError as exc:
        raise InputError(f"trim: {exc}") from None
    bound.apply_defaults()
    a = bound.arguments

    def named(name: str, check: Callable[[], Any]) -> Any:
        try:
            return check()
        except InputError as exc:
            raise (exc if str(exc).startswith(name) else InputError(f"{name}: {exc}")) from None

    budget = (a["max_starts"], a["max_evaluations"], a["max_time"], time.perf_counter())
    counts = (a["n_zeros"], a["tol"], a["n_samples"], a["n_workers"])
    checked = _Arguments.check(  # the settings below, so that their messages name them
        moth, kinematics, a["method"], a["condition"], budget, counts, None, a["k_L"], a["k_D"],
        a["seed"], a["callback"],
    )  # fmt: skip
    _given_bounds(a["bounds"], a["bounds_margin"], a["bounds_count"])
    check_fixed(a["fixed"])
    tol = checked.counts[1]
    named("solver", lambda: TrimOptions.from_value(a["solver"]).solve_tolerance(tol))
    named("options", lambda: PreparedModel(moth, options=a["options"]))
    PreparedModel(
        moth,
        n_samples=checked.counts[2],
        constants=a["constants"],
        aerodynamics=a["aerodynamics"],
    )


@dataclass(frozen=True)
class _Arguments:
    """:func:`trim`'s arguments checked before any work (those that do not need the parameter
    space), by :meth:`check`: the one sequence of checks :func:`trim` and
    :func:`check_trim_options` both run."""

    kin0: Kinematics
    condition: str | float
    budget: Budget
    counts: tuple[int, float, int, int]  # n_zeros, tol, n_samples, n_workers
    opts: TrimOptions
    solve_tol: float
    k_L: float
    k_D: float

    @classmethod
    def check(
        cls,
        moth: Moth,
        kinematics: Kinematics,
        method: Any,
        condition: Any,
        budget: tuple[Any, Any, Any, float],
        counts: tuple[Any, Any, Any, Any],
        options: Any,
        k_L: Any,
        k_D: Any,
        seed: Any,
        callback: Any,
    ) -> _Arguments:
        """Raises InputError naming the first argument that is wrong."""
        kin0, condition = _check_problem(moth, kinematics, method, condition)
        checked_budget = Budget.check(*budget)
        checked = _check_counts(*counts)
        opts = TrimOptions.from_value(options)
        solve_tol = opts.solve_tolerance(checked[1])
        k_L, k_D = (finite_scalar(k, v, positive=True) for k, v in (("k_L", k_L), ("k_D", k_D)))
        _check_seed_and_callback(seed, callback)
        return cls(kin0, condition, checked_budget, checked, opts, solve_tol, k_L, k_D)


def _check_counts(
    n_zeros: Any, tol: Any, n_samples: Any, n_workers: Any
) -> tuple[int, float, int, int]:
    """``n_zeros``, ``tol``, ``n_samples`` and ``n_workers`` (default the kernel's threads),
    checked."""
    return (
        positive_int("n_zeros", n_zeros),
        finite_scalar("tol", tol, positive=True),
        positive_int("n_samples", n_samples),
        _core.num_threads() if n_workers is None else positive_int("n_workers", n_workers),
    )


def _space(
    kin: Kinematics,
    bounds: Any,
    margin: Any,
    count: Any,
    fixed: Any,
    k_L: float,
    k_D: float,
    clip_start: bool,
) -> tuple[ParameterSpace, dict[str, Any]]:
    """The parameter space of the given bounds widened by ``margin``, and the record of the
    bounds (margin, wingstroke count, the bounds as given when widened); warns of bounds from
    few wingstrokes without a margin, and when a start was moved onto its bounds.

    Raises
    ------
    InputError
        Bad bounds (:func:`~mothbem.equilibrium.bounds.check_bounds`), margin
        (:func:`~mothbem.equilibrium.bounds.widen_bounds`) or fixed set; ``bounds_count`` not an
        integer >= 1, or given without bounds; a start outside its bounds (see
        :func:`~mothbem.equilibrium.bounds.resolve_space`).
    """
    given, widened, margin, count = _given_bounds(bounds, margin, count)
    space = resolve_space(kin, bounds=widened, fixed=fixed, k_L=k_L, k_D=k_D, clip_start=clip_start)
    if count is not None and count < MIN_BOUND_WINGSTROKES and margin == 0:
        _warn_few_wingstrokes(count)
    record: dict[str, Any] = {"bounds_margin": margin, "bounds_count": count}
    if margin > 0:  # the bounds before the margin (TrimResult.bounds are the widened ones)
        record["bounds_given"] = {k: [lo, hi] for k, (lo, hi) in given.items()}
    if space.clipped:
        _warn_clipped(space)
    return space, record


def _given_bounds(
    bounds: Any, margin: Any, count: Any
) -> tuple[dict[str, tuple[float, float]], dict[str, tuple[float, float]], float, int | None]:
    """The bounds as given (a KinematicsSet's own bounds and wingstroke count), widened by
    ``margin``; the margin and the count, checked (independent of the start kinematics).

    Raises
    ------
    InputError
        Bad bounds (:func:`~mothbem.equilibrium.bounds.check_bounds`) or margin
        (:func:`~mothbem.equilibrium.bounds.widen_bounds`); ``bounds_count`` not an integer
        >= 1, or given without bounds.
    """
    from mothbem.kinematics.wingstrokes import KinematicsSet

    if isinstance(bounds, KinematicsSet):
        if count is None:
            count = len(bounds.wingstrokes)
        bounds = bounds.bounds
    if count is not None:
        count = positive_int("bounds_count", count)
        if bounds is None:
            raise InputError("bounds_count is the wingstrokes behind bounds=, but no bounds given")
    given = check_bounds(bounds)
    widened = widen_bounds(given, margin)
    return given, widened, float(margin), count


def _problem(
    moth: Moth,
    kin: Kinematics,
    space: ParameterSpace,
    n_samples: int,
    model: tuple[Any, Any, bool, bool],
    monitor: Monitor,
    condition: str | float,
    aerodynamics: Aerodynamics | None = None,
    opts: TrimOptions | None = None,
) -> tuple[Problem, dict[str, Any]]:
    """The search's :class:`Problem` and its model settings, as
    :func:`mothbem.provenance.model_settings` names them (with ``body_drag``, ``inertial`` and
    ``jacobian_samples``, the exact Jacobian's samples per wingstroke, None with differences).

    Raises
    ------
    InputError
        Bad model options or constants (see :class:`Problem`).
    """
    options, constants, body_drag, inertial = model
    if constants is not None and not isinstance(constants, Constants):
        raise InputError(f"constants must be a mothbem.Constants, got {type(constants).__name__}")
    if options is not None and not isinstance(options, ModelOptions):
        raise InputError(f"options must be a mothbem.ModelOptions, got {type(options).__name__}")
    opts = opts or TrimOptions()
    jacobian_samples = opts.jacobian_sample_count(n_samples) if opts.jacobian == "exact" else None
    prob = Problem(
        moth,
        kin,
        space,
        n_samples=n_samples,
        model_options=options,
        constants=constants,
        body_drag=body_drag,
        inertial=inertial,
        monitor=monitor,
        aerodynamics=aerodynamics,
        jacobian_samples=jacobian_samples,
    )
    record = model_settings(
        moth,
        options if options is not None else ModelOptions(),
        constants if constants is not None else Constants(),
        n_samples=n_samples,
        flight_speed=condition,
    )
    if aerodynamics is not None:
        record = {**record, "aerodynamics": aerodynamics.as_dict()}
    return prob, {
        **record,
        "body_drag": bool(body_drag),
        "inertial": bool(inertial),
        "jacobian_samples": jacobian_samples,
    }


class _Search:
    """One search's settings and problem: the multi-start, the choice, the closest refinement."""

    def __init__(
        self,
        prob: Problem,
        method: str,
        condition: str | float,
        opts: TrimOptions,
        *,
        tol: float,
        solve_tol: float,
        t_begin: float,
    ) -> None:
        self.prob = prob
        self.method = method
        self.condition = condition
        self.opts = opts
        self.tol = tol
        self.solve_tol = solve_tol
        self.t_begin = t_begin
        self.settings: dict[str, Any] = {}

    def multistart(
        self,
        budget: Budget,
        seed: int | None,
        n_zeros: int,
        n_workers: int,
        progress: bool,
    ) -> MultistartOutcome:
        """Local solves from the (clipped) start and a seeded sequence (the least-squares
        multi-start for ``method="closest"``)."""
        space, opts = self.prob.space, self.opts
        local = LocalSettings(
            method="nelder-mead" if self.method == "nelder-mead" else "least_squares",
            solve_tol=self.solve_tol,
            max_local=opts.local_budget(self.method, space.size),
            central=opts.jacobian == "central",
            step=opts.step,
            exact=opts.jacobian == "exact",
        )
        x_first = np.clip(space.normalise(space.start), 0.0, 1.0)
        X0 = start_points(opts.sampler, x_first, seed, budget.max_starts)
        return run_multistart(
            self.prob,
            X0,
            local,
            budget,
            tol=self.tol,
            n_zeros=n_zeros,
            n_workers=n_workers,
            progress=progress,
            label=self.method,
        )

    def finish(
        self, found: MultistartOutcome, start: TrimSolution, *, name: str | None
    ) -> TrimResult:
        """Choose the answer (refined for ``method="closest"``) and build the result; raise
        :class:`TrimInterrupted` with it if the search was interrupted."""
        prob, monitor, space = self.prob, self.prob.monitor, self.prob.space
        zeros, best = pick(prob, found, start, tol=self.tol)
        nonfinite = monitor.nonfinite  # of the multi-start
        closest: ClosestOutcome | None = None
        if self.method == "closest" and not monitor.interrupted:
            closest = refine_closest(
                prob,
                best,
                zeros,
                tol=self.tol,
                solve_tol=self.solve_tol,
                max_local=self.opts.local_budget(self.method, space.size) * 4,
                options=self.opts,
            )
            best = closest.best
        if monitor.nonfinite:
            _warn_nonfinite(monitor.nonfinite)
        result = TrimResult(
            best=best,
            zeros=zeros,
            trimmed=bool(best.zero),
            start=start,
            evaluations=monitor.evaluations,
            wall_time=time.perf_counter() - self.t_begin,
            starts=len(found.runs),
            interrupted=monitor.interrupted,
            method=self.method,
            condition=self.condition,
            tol=self.tol,
            bounds=dict(space.bounds),
            default_bounds=space.defaulted,
            free=space.free_names,
            fixed=space.fixed_names,
            runs=found.runs,
            stop_reason="interrupted" if monitor.interrupted else found.stop_reason,
            multistart=None if closest is None else closest.multistart,
            comparison=None if closest is None else closest.comparison,
            name=name,
            nonfinite_evaluations=nonfinite,
            solver=self.opts,
            settings=self.settings,
        )
        if result.interrupted:  # the workers have stopped: hand the partial result over
            raise TrimInterrupted(result)
        return result


def _check_problem(
    moth: Any, kinematics: Any, method: Any, condition: Any
) -> tuple[Kinematics, str | float]:
    """The start kinematics with the flight condition applied, and the condition.

    Raises
    ------
    InputError
        Not a Moth with mass > 0, not Kinematics, an unknown method or condition.
    """
    if not isinstance(moth, Moth):
        raise InputError(f"moth must be a mothbem.Moth, got {type(moth).__name__}")
    if not (isinstance(moth.body.mass, (int, float)) and moth.body.mass > 0):
        raise InputError(f"moth.body.mass must be > 0, got {moth.body.mass!r}")
    if not isinstance(kinematics, Kinematics):
        hint = (
            " (a kinematics file's record: pass record.kinematics and bounds=record.bounds; "
            "the trim's own model arguments are its keywords)"
            if hasattr(kinematics, "kinematics") and hasattr(kinematics, "bounds")
            else ""
        )
        raise InputError(
            f"kinematics must be a mothbem.Kinematics, got {type(kinematics).__name__}{hint}"
        )
    if method not in METHODS:
        raise InputError(f"method must be one of {METHODS}, got {method!r}")
    condition = check_condition(condition)
    return kinematics.with_condition(condition), condition


def _check_seed_and_callback(seed: Any, callback: Any) -> None:
    """Raises InputError for a seed that is not an integer or None, or a non-callable callback."""
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer))):
        raise InputError(f"seed must be an integer or None, got {seed!r}")
    if callback is not None and not callable(callback):
        raise InputError("callback must be callable")


def _warn_few_wingstrokes(count: int) -> None:
    warnings.warn(
        f"trim: the bounds come from {count} wingstroke(s) (fewer than "
        f"{MIN_BOUND_WINGSTROKES}): an observed range of so few is narrow and the search may "
        "end at a bound without a zero; they are NOT widened unless you ask: pass "
        "bounds_margin (e.g. 0.1 adds 10 % of each bound's width on both sides; CLI "
        "--bounds-margin) or bounds from more wingstrokes",
        TrimWarning,
        stacklevel=4,
    )


def _warn_clipped(space: ParameterSpace) -> None:
    warnings.warn(
        f"trim: the start of {list(space.clipped)} lies outside the bounds; the first start "
        "is moved onto the nearest bound (the distance is still measured from "
        "the given kinematics)",
        TrimWarning,
        stacklevel=3,
    )


def _warn_nonfinite(count: int) -> None:
    warnings.warn(
        f"trim: {count} evaluations returned non-finite residuals; "
        "they were treated as far from equilibrium",
        TrimWarning,
        stacklevel=4,
    )


def trim_keywords() -> dict[str, str]:
    """The names :func:`mothbem.trim` takes a record's fields by: ``options`` (ModelOptions)
    as ``model_options`` while trim's solver settings are still called ``options``, else as
    ``options`` (one place for both spellings)."""
    from mothbem.model.record import MODEL_FIELDS

    params = inspect.signature(trim).parameters
    model_options = "options" if "solver" in params else "model_options"
    names = {k: k for k in MODEL_FIELDS}
    names["options"] = model_options
    return names


__all__ = ["METHODS", "check_trim_options", "trim", "trim_keywords"]
