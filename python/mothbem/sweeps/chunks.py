"""The work of one chunk of a sweep: its cases evaluated (one batch call per moth), trimmed, or
analysed for their stability (:mod:`mothbem.sweeps.stability`).

:func:`run_chunk` is what a local loop, a process pool or a Dask worker calls: a plain function
of picklable arguments returning the chunk's output columns. A case that fails is a row with
``status = "failed"`` and the error's ``message``, never a failed chunk; Ctrl-C is not caught.
No NaN leaves a chunk silently: a case whose forces, moment or residuals are not finite is
``failed``, and one whose power is undefined (no sweep, or a stroke plane at or past vertical)
keeps its status but its ``message`` says so (:data:`POWER_UNDEFINED`).
"""

from __future__ import annotations

import inspect
import threading
from collections.abc import Mapping
from typing import Any

import numpy as np

from mothbem._util.renamed import apply_renames
from mothbem._util.validate import finite_scalar
from mothbem.conventions.constants import Constants
from mothbem.equilibrium.bounds import PARAMETERS
from mothbem.equilibrium.result import TrimSolution
from mothbem.equilibrium.search import TRIM_RENAMES, check_trim_options, trim
from mothbem.exceptions import InputError
from mothbem.geometry.morphology import Moth, Wing
from mothbem.kinematics.series import Kinematics
from mothbem.model.aerodynamics import Aerodynamics
from mothbem.model.evaluation import (
    DEFAULT_N_SAMPLES,
    UNDEFINED_POWER,
    PreparedModel,
    evaluate,
    evaluate_batch,
)
from mothbem.sweeps.cases import (
    BATCH_LEVEL,
    batch_arrays,
    case_aerodynamics,
    case_kinematics,
    case_moth,
    check_rows,
    error_message,
    halt_callback,
)
from mothbem.sweeps.grid import Columns, n_cases, take
from mothbem.sweeps.stability import (
    STABILITY_OPTIONS,
    STABILITY_OUTPUTS,
    check_stability_options,
    stability_chunk,
)

#: The tasks a sweep runs: :func:`mothbem.evaluate`, :func:`mothbem.trim` or
#: :func:`mothbem.stability` each case.
TASKS: tuple[str, ...] = ("evaluate", "trim", "stability")

#: Output columns of every task: mean force over weight (x forward, z down), pitching moment,
#: the trim residuals, total power (W and W per kg of total mass).
EVALUATE_OUTPUTS: tuple[str, ...] = (
    "Fx_over_mg",
    "Fz_over_mg",
    "My_Nm",
    "eps1",
    "eps2",
    "eps3",
    "P_total_W",
    "P_total_per_kg",
)

#: Further output columns of a trim: whether it trimmed, the trimmed parameters (all fourteen,
#: ``trimmed_k_L`` and ``trimmed_k_D`` included), the distance from the start, max |eps|.
TRIM_OUTPUTS: tuple[str, ...] = (
    "trimmed",
    *(f"trimmed_{p}" for p in PARAMETERS),
    "distance",
    "max_abs_eps",
)

#: The status of a case: evaluated (or trimmed), failed (``message`` says why), or a trim
#: that found no zero.
STATUSES: tuple[str, ...] = ("ok", "failed", "not trimmed")

#: The output columns a case's forces, moment and residuals are in (not finite: ``failed``).
FORCE_OUTPUTS: tuple[str, ...] = EVALUATE_OUTPUTS[:6]

#: The message of a case whose power is undefined (its status is kept: forces are fine).
POWER_UNDEFINED = (
    f"power undefined: {UNDEFINED_POWER}; P_total_W and P_total_per_kg are NaN (forces, "
    "moment and residuals are unaffected)"
)

#: Options of ``task="evaluate"`` (besides ``donor``): as for :func:`mothbem.evaluate`.
EVALUATE_OPTIONS: tuple[str, ...] = (
    "k_L",
    "k_D",
    "n_samples",
    "options",
    "constants",
    "rho",
    "aerodynamics",
)

#: Options of ``task="trim"`` (besides ``donor``): as for :func:`mothbem.trim`.
TRIM_OPTIONS: tuple[str, ...] = tuple(
    p
    for p in inspect.signature(trim).parameters
    if p not in ("moth", "kinematics", "callback", "progress", "n_workers")
)


def output_columns(task: str) -> tuple[str, ...]:
    """The output columns of ``task``, ``status`` and ``message`` last (``"stability"``:
    :data:`mothbem.sweeps.stability.STABILITY_OUTPUTS`, the same for every sweep)."""
    if task == "stability":
        return (*STABILITY_OUTPUTS, "status", "message")
    extra = TRIM_OUTPUTS if task == "trim" else ()
    return (*EVALUATE_OUTPUTS, *extra, "status", "message")


def _known_options(task: str) -> tuple[str, ...]:
    if task == "trim":
        return ("donor", *TRIM_OPTIONS)
    if task == "stability":
        return ("donor", *STABILITY_OPTIONS)
    return ("donor", *EVALUATE_OPTIONS)


def check_options(
    task: str, options: Mapping[str, Any], moth: Moth, kinematics: Kinematics
) -> dict[str, Any]:
    """``options`` checked for ``task`` on the base ``moth`` and ``kinematics`` (names and
    values, by the checks of :func:`mothbem.evaluate`, :func:`mothbem.trim` and
    :func:`mothbem.stability`; a trim's old spellings ``model_options=`` and ``options=`` of
    solver settings are renamed, with a DeprecationWarning); a trim's get ``n_workers=1`` (the
    sweep's workers run the cases).

    Raises
    ------
    InputError
        An unknown task, an unknown option (the message lists the known ones), a value the
        task refuses (the message names the option), or a ``donor`` that is not a (Moth,
        Kinematics) pair.
    """
    if task not in TASKS:
        raise InputError(f"task must be one of {TASKS}, got {task!r}")
    if task == "trim":
        options = apply_renames("sweep(task='trim')", TRIM_RENAMES, dict(options), stacklevel=5)
    known = _known_options(task)
    unknown = sorted(set(options) - set(known))
    if unknown:
        raise InputError(
            f"unknown option(s) {unknown} for task={task!r}; known: {', '.join(known)}"
        )
    donor = options.get("donor")
    if donor is not None and not (
        isinstance(donor, tuple)
        and len(donor) == 2
        and isinstance(donor[0], Moth)
        and isinstance(donor[1], Kinematics)
    ):
        raise InputError(f"donor must be a (Moth, Kinematics) pair, got {donor!r:.80}")
    out = dict(options)
    if task == "trim":
        out["n_workers"] = 1
        check_trim_options(moth, kinematics, **{k: v for k, v in out.items() if k != "donor"})
    elif task == "stability":
        out = check_stability_options(moth, kinematics, out)
    else:
        _check_evaluate(moth, out)
    return out


def _check_evaluate(moth: Moth, opts: Mapping[str, Any]) -> None:
    """The evaluation options' values, by the checks :func:`mothbem.evaluate_batch` makes."""
    for k in ("k_L", "k_D"):
        if k in opts:
            finite_scalar(k, opts[k], positive=True)
    if opts.get("rho") is not None:  # None: the constants' air density
        finite_scalar("rho", opts["rho"], positive=True)
    PreparedModel(
        moth,
        n_samples=opts.get("n_samples", DEFAULT_N_SAMPLES),
        options=opts.get("options"),
        constants=opts.get("constants"),
        aerodynamics=opts.get("aerodynamics"),
    )


def _empty(task: str, size: int) -> Columns:
    out: Columns = {c: np.full(size, np.nan) for c in output_columns(task)}
    out["status"] = np.full(size, "ok", dtype=object)
    out["message"] = np.full(size, "", dtype=object)
    if task == "trim":
        out["trimmed"] = np.zeros(size, dtype=bool)
    return out


def _fail(out: Columns, j: int | np.ndarray, message: str) -> None:
    out["status"][j] = "failed"
    out["message"][j] = message


def _groups(cols: Columns) -> list[np.ndarray]:
    """Indices of the cases that share their moth-level values and aerodynamic coefficients
    (:data:`~mothbem.sweeps.cases.BATCH_LEVEL`), in order of first appearance."""
    keys = [k for k in BATCH_LEVEL if k in cols]
    size = n_cases(cols)
    if not keys:
        return [np.arange(size)]
    found: dict[tuple[Any, ...], list[int]] = {}
    for j in range(size):
        found.setdefault(tuple(cols[k][j] for k in keys), []).append(j)
    return [np.array(v) for v in found.values()]


def _fill(
    out: Columns, j: Any, force: Any, moment: Any, eps: Any, power: Any, moth: Moth, g: float
) -> None:
    """Outputs of case(s) ``j``: forces over weight ``m g``, ``M_y``, residuals, power."""
    weight = moth.body.mass * g
    out["Fx_over_mg"][j] = force[..., 0] / weight
    out["Fz_over_mg"][j] = force[..., 2] / weight
    out["My_Nm"][j] = moment[..., 1]
    out["eps1"][j], out["eps2"][j], out["eps3"][j] = eps[..., 0], eps[..., 1], eps[..., 2]
    out["P_total_W"][j] = power
    out["P_total_per_kg"][j] = np.asarray(power) / moth.body.mass


def _g(opts: Mapping[str, Any]) -> float:
    c = opts.get("constants")
    return float((c or Constants()).g)


def _evaluate_group(
    out: Columns, idx: np.ndarray, moth: Moth, kin: Kinematics, cols: Columns, opts: dict[str, Any]
) -> None:
    reasons = check_rows(kin, take(cols, idx))
    for j, why in zip(idx, reasons):
        if why is not None:
            _fail(out, j, f"InputError: {why}")
    good = idx[[why is None for why in reasons]]
    if good.size == 0:
        return
    arr: dict[str, Any] = batch_arrays(
        kin, take(cols, good), opts.get("k_L", 1.0), opts.get("k_D", 1.0)
    )
    model = {k: opts[k] for k in ("options", "constants", "rho", "aerodynamics") if k in opts}
    n_samples = opts.get("n_samples", DEFAULT_N_SAMPLES)
    try:
        bm = evaluate_batch(moth, n_samples=n_samples, **arr, **model)
    except Exception:  # isolate the failing case(s): one evaluation each
        for pos, j in enumerate(good):
            try:
                r = evaluate(
                    moth,
                    Kinematics.from_array(arr["n"][pos], arr["beta_r"][pos], arr["coeffs"][pos]),
                    arr["k_L"][pos],
                    arr["k_D"][pos],
                    n_samples=n_samples,
                    **model,
                )
                assert r.power is not None  # a moth's evaluation has its power
                _fill(
                    out, j, r.force_mean, r.moment_mean, r.residuals, r.power.total, moth, _g(opts)
                )
            except Exception as exc:
                _fail(out, j, error_message(exc))
        return
    assert bm.power is not None
    _fill(out, good, bm.force_mean, bm.moment_mean, bm.residuals, bm.power["total"], moth, _g(opts))


def evaluate_chunk(
    moth: Moth, kin: Kinematics, cols: Columns, options: Mapping[str, Any]
) -> Columns:
    """Evaluate the cases ``cols``: one :func:`~mothbem.evaluate_batch` call per moth.

    Parameters
    ----------
    moth : Moth
        The sweep's base.
    kin : Kinematics
        The sweep's base.
    cols : dict of str to ndarray
        The cases (:func:`mothbem.sweeps.grid.make_cases`).
    options : mapping
        ``donor`` and :data:`EVALUATE_OPTIONS`.

    Returns
    -------
    dict of str to ndarray
        The :func:`output_columns` of ``"evaluate"``.

    Raises
    ------
    KeyboardInterrupt
        Passed on; any other error of a case is that case's ``failed`` row.
    """
    opts = dict(options)
    out = _empty("evaluate", n_cases(cols))
    for idx in _groups(cols):
        first = {k: cols[k][idx[0]] for k in BATCH_LEVEL if k in cols}
        try:
            m, k = case_moth(moth, kin, first, opts.get("donor"))
            aero = case_aerodynamics(opts.get("aerodynamics"), first)
        except Exception as exc:
            _fail(out, idx, error_message(exc))
            continue
        _evaluate_group(out, idx, m, k, cols, {**opts, "aerodynamics": aero})
    check_outputs(out)
    return out


def _note(out: Columns, j: int, message: str) -> None:
    old = out["message"][j]
    out["message"][j] = f"{old}; {message}" if old else message


def check_outputs(out: Columns) -> None:
    """Mark the cases whose outputs are not finite: ``failed`` when a force, the moment or a
    residual is (naming them), :data:`POWER_UNDEFINED` added to the message when the power
    is."""
    live = out["status"] != "failed"
    finite = {c: np.isfinite(np.asarray(out[c], dtype=float)) for c in FORCE_OUTPUTS}
    forces_ok = np.logical_and.reduce(list(finite.values()))
    # a Python loop over the few cases that need a message, not over every case
    for j in map(int, np.flatnonzero(live & ~forces_ok)):
        bad = [c for c in FORCE_OUTPUTS if not finite[c][j]]
        _fail(out, j, f"non-finite model output: {', '.join(bad)}")
    no_power = live & forces_ok & ~np.isfinite(np.asarray(out["P_total_W"], dtype=float))
    for j in map(int, np.flatnonzero(no_power)):
        _note(out, j, POWER_UNDEFINED)


def _trim_one(
    out: Columns,
    j: int,
    moth: Moth,
    kin: Kinematics,
    case: dict[str, Any],
    opts: dict[str, Any],
    halted: threading.Event | None = None,
) -> None:
    m, k = case_moth(moth, kin, case, opts.get("donor"))
    aero = case_aerodynamics(opts.get("aerodynamics"), case)
    k0, kl, kd = case_kinematics(k, case, opts.get("k_L", 1.0), opts.get("k_D", 1.0))
    topts = {x: v for x, v in opts.items() if x not in ("donor", "k_L", "k_D", "aerodynamics")}
    stop = halt_callback(halted)
    res = trim(m, k0, k_L=kl, k_D=kd, aerodynamics=aero, progress=False, callback=stop, **topts)
    if res.interrupted:
        raise KeyboardInterrupt
    best = res.best
    force, moment, power = _trimmed_means(m, best, aero, opts)
    eps = np.asarray(best.residuals)
    _fill(out, j, force, moment, eps, power, m, _g(opts))
    out["trimmed"][j] = bool(res.trimmed)
    for p in PARAMETERS:
        out[f"trimmed_{p}"][j] = best.params[p]
    out["distance"][j] = best.distance
    out["max_abs_eps"][j] = best.max_residual
    if not res.trimmed:
        out["status"][j] = "not trimmed"
        out["message"][j] = f"no zero: {res.stop_reason}, max |eps| = {best.max_residual:.3g}"


def _trimmed_means(
    moth: Moth, best: TrimSolution, aero: Aerodynamics | None, opts: Mapping[str, Any]
) -> tuple[np.ndarray, np.ndarray, float]:
    """The mean force (with the body drag and inertial force when the trim counted them, so
    that it is the force of the residuals), moment and total power of the trim's answer, by
    the trim's model (options, constants, samples, coefficient set)."""
    bm = evaluate_batch(
        moth,
        [best.kinematics],
        best.k_L,
        best.k_D,
        n_samples=opts.get("n_samples", DEFAULT_N_SAMPLES),
        options=opts.get("options"),
        constants=opts.get("constants"),
        aerodynamics=aero,
    )
    force = np.array(bm.force_mean[0])
    if opts.get("body_drag"):
        force += bm.body_drag_mean[0]
    if opts.get("inertial"):
        force += bm.inertial_force_mean[0]
    assert bm.power is not None
    return force, bm.moment_mean[0], float(bm.power["total"][0])


def trim_chunk(
    moth: Moth,
    kin: Kinematics,
    cols: Columns,
    options: Mapping[str, Any],
    halted: threading.Event | None = None,
) -> Columns:
    """Trim the cases ``cols`` one after the other (:func:`mothbem.trim`, no progress bar);
    once ``halted`` is set, the running trim stops as on Ctrl-C.

    The forces and power are those of the best solution, re-evaluated with the trim's model
    (:func:`mothbem.evaluate_batch` with its options, constants, samples and coefficients; the
    force with the body drag and inertial force when the trim counted them); ``eps1..3`` are
    the trim's own residuals.

    Returns
    -------
    dict of str to ndarray
        The :func:`output_columns` of ``"trim"``.

    Raises
    ------
    KeyboardInterrupt
        On Ctrl-C (also when a trim stops on it); any other error of a case is that case's
        ``failed`` row.
    """
    opts = dict(options)
    size = n_cases(cols)
    out = _empty("trim", size)
    for j in range(size):
        case = {k: cols[k][j] for k in cols}
        try:
            _trim_one(out, j, moth, kin, case, opts, halted)
        except Exception as exc:
            _fail(out, j, error_message(exc))
    check_outputs(out)
    return out


def own_arrays(moth: Moth) -> Moth:
    """``moth`` with its wing's strip arrays copied into fresh aligned, contiguous memory.

    A moth unpickled from Dask's out-of-band buffers can hold arrays the kernel's strip table
    refuses ("r must be a contiguous float64 array"); the copies hold the same numbers.
    """
    w = moth.wing
    wing = Wing(
        np.array(w.r, dtype=np.float64, order="C"),
        np.array(w.c, dtype=np.float64, order="C"),
        np.array(w.e, dtype=np.float64, order="C"),
        np.array(w.dr, dtype=np.float64, order="C"),
        name=w.name,
    )
    return moth.replace(wing=wing)


def run_chunk(
    task: str,
    base: tuple[Moth, Kinematics, Mapping[str, Any]],
    cols: Columns,
    halted: threading.Event | None = None,
) -> Columns:
    """The outputs of one chunk: ``base`` is ``(moth, kinematics, options)``; ``halted``
    (trims and stability analyses on local threads) stops a running case once set.

    Raises
    ------
    KeyboardInterrupt
        Passed on (cases' other errors are rows).
    """
    moth, kin, options = base
    moth = own_arrays(moth)
    if options.get("donor") is not None:
        options = {**options, "donor": (own_arrays(options["donor"][0]), options["donor"][1])}
    if task == "trim":
        return trim_chunk(moth, kin, cols, options, halted)
    if task == "stability":
        return stability_chunk(moth, kin, cols, options, halted)
    return evaluate_chunk(moth, kin, cols, options)


__all__ = [
    "EVALUATE_OPTIONS",
    "EVALUATE_OUTPUTS",
    "FORCE_OUTPUTS",
    "POWER_UNDEFINED",
    "STATUSES",
    "TASKS",
    "TRIM_OPTIONS",
    "TRIM_OUTPUTS",
    "check_options",
    "check_outputs",
    "evaluate_chunk",
    "output_columns",
    "run_chunk",
    "trim_chunk",
]
