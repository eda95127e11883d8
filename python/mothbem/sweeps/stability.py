"""``task="stability"``: the linear flight dynamics of each case (:func:`mothbem.stability`).

Each case is built as for the other tasks (:mod:`mothbem.sweeps.cases`) and analysed by
:func:`mothbem.stability` with the sweep's model options; with ``trim=`` it is trimmed first
(:func:`mothbem.trim` with the same model, the case's ``k_L``/``k_D`` as start values) and the
trim's best point analysed.

The columns are the same for every sweep (:data:`STABILITY_OUTPUTS`): one group of columns a
mode for :data:`MAX_MODES` modes, however many a case has. A case has one mode a real
eigenvalue or complex-conjugate pair (an oscillatory mode is given by its eigenvalue with
``Im > 0``), so at most one a state; ``n_modes`` says how many it has. The modes are sorted
by ``Re(lambda)`` falling (mode 1 the least stable: the case is stable exactly when
``lambda_1_re < 0``), ties by ``Im(lambda)`` falling. The fill, documented here and in
docs/sweeps.md, is the only NaN: a mode index past ``n_modes`` has kind and name ``"none"``
and NaN numbers; a mode's period is NaN unless it is oscillatory, its time to half NaN unless
it decays and its time to double NaN unless it grows (as :class:`mothbem.dynamics.Mode` has
None). Any other number that is not finite makes the case ``failed``, naming the columns.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Mapping
from typing import Any

import numpy as np

from mothbem._util.validate import finite_scalar
from mothbem.dynamics.analysis import Stability, prepare_point, stability
from mothbem.dynamics.derivatives import LATERAL, LONGITUDINAL
from mothbem.dynamics.linear import Mode
from mothbem.equilibrium.bounds import PARAMETERS, start_vector
from mothbem.equilibrium.search import check_trim_options, trim
from mothbem.exceptions import InputError
from mothbem.geometry.morphology import Moth
from mothbem.kinematics.series import Kinematics
from mothbem.sweeps.cases import (
    case_aerodynamics,
    case_kinematics,
    case_moth,
    error_message,
    halt_callback,
)
from mothbem.sweeps.grid import Columns, n_cases

#: The most modes a case can have: one a state of the rigid-body model (the longitudinal
#: u, w, q, chi and the lateral v, p, r, roll, both analysed).
MAX_MODES: int = len(LONGITUDINAL) + len(LATERAL)

#: The columns of one mode, ``{i}`` its index (1 to :data:`MAX_MODES`): the eigenvalue's real
#: and imaginary parts (1/s), the kind (``oscillatory``, ``subsidence``, ``divergence``;
#: ``none`` past ``n_modes``), the name (``"fast subsidence"``, ...), the period and the
#: times to half and to double, in s and in wingbeats.
MODE_COLUMNS: tuple[str, ...] = (
    "lambda_{i}_re",
    "lambda_{i}_im",
    "mode_{i}_kind",
    "mode_{i}_name",
    "mode_{i}_period_s",
    "mode_{i}_period_wingbeats",
    "mode_{i}_time_to_half_s",
    "mode_{i}_time_to_half_wingbeats",
    "mode_{i}_time_to_double_s",
    "mode_{i}_time_to_double_wingbeats",
)

#: The text columns of a mode (the others are float).
_TEXT = ("mode_{i}_kind", "mode_{i}_name")

#: The columns of ``task="stability"`` before the modes': whether the point is a trim's zero
#: (``trimmed``; False when not trimmed first), whether it is an equilibrium (every
#: ``|eps| <= tol``), the residuals ``eps1..3`` of the loads the dynamics counts and their
#: largest magnitude, ``stable`` (every ``Re(lambda) < 0``), ``n_modes``, the states analysed
#: (``"u,w,q,chi"``), the controllability rank, the pitch moment of inertia (kg m^2) and the
#: fourteen parameters of the point analysed (``point_n``, ..., ``point_k_D``: the case's, or
#: the trim's best point).
POINT_OUTPUTS: tuple[str, ...] = (
    "trimmed",
    "equilibrium",
    "eps1",
    "eps2",
    "eps3",
    "max_abs_eps",
    "stable",
    "n_modes",
    "states",
    "controllable",
    "I_yy",
    *(f"point_{p}" for p in PARAMETERS),
)

#: Every output column of ``task="stability"`` but ``status`` and ``message``.
STABILITY_OUTPUTS: tuple[str, ...] = (
    *POINT_OUTPUTS,
    *(c.format(i=i) for i in range(1, MAX_MODES + 1) for c in MODE_COLUMNS),
)

#: The model options of ``task="stability"`` (besides ``donor`` and ``trim``): as for
#: :func:`mothbem.stability` (``k_L``/``k_D`` the start values of a trim first).
STABILITY_MODEL: tuple[str, ...] = (
    "k_L",
    "k_D",
    "aerodynamics",
    "options",
    "constants",
    "n_samples",
    "body_drag",
    "inertial",
)

#: Options of ``task="stability"`` (besides ``donor``).
STABILITY_OPTIONS: tuple[str, ...] = (*STABILITY_MODEL, "condition", "tol", "trim")

#: :func:`mothbem.trim` keywords that ``trim=`` may not hold: the sweep sets them (the model
#: and ``condition``/``tol`` from its own options, so the trim and the analysis share them).
_SET_BY_SWEEP = (
    *STABILITY_MODEL,
    "condition",
    "tol",
    "moth",
    "kinematics",
    "callback",
    "progress",
    "n_workers",
)

#: The trim's model switches where the sweep's options do not set them: those of
#: :func:`mothbem.stability` (the body's drag and the wings' inertial force counted), so that
#: the trim finds the equilibrium of the model that is analysed.
TRIM_MODEL: dict[str, bool] = {"body_drag": True, "inertial": True}

#: The message part of a case that is not an equilibrium (its status is kept).
NOT_EQUILIBRIUM = "not an equilibrium"


def trim_settings(value: Any) -> dict[str, Any] | None:
    """The ``trim=`` option as :func:`mothbem.trim` keywords: None (or False) for no trim, True
    for the trim's defaults, or a mapping of its search settings.

    Raises
    ------
    InputError
        Not a bool or mapping, or a mapping that sets what the sweep sets (named).
    """
    if value is None or value is False:
        return None
    if value is True:
        return {}
    if not isinstance(value, Mapping):
        raise InputError(
            f"trim must be True, False or a mapping of mb.trim's settings, got {value!r:.80}"
        )
    clash = sorted(k for k in value if k in _SET_BY_SWEEP)
    if clash:
        raise InputError(
            f"trim: {clash} are set by the sweep (give the model as the sweep's own options: "
            "the trim and the analysis share it)"
        )
    return dict(value)


def check_stability_options(
    moth: Moth, kinematics: Kinematics, options: Mapping[str, Any]
) -> dict[str, Any]:
    """The options of ``task="stability"`` checked on the base moth and kinematics, by the
    checks :func:`mothbem.stability` (and, with ``trim=``, :func:`mothbem.trim`) make; ``trim``
    normalised by :func:`trim_settings`.

    Raises
    ------
    InputError
        A value either function refuses (named), or a bad ``trim``.
    """
    out = dict(options)
    out["trim"] = trim_settings(out.get("trim"))
    out["tol"] = finite_scalar("tol", out.get("tol", 0.01), positive=True)
    for key in ("body_drag", "inertial"):
        if key in out and not isinstance(out[key], (bool, np.bool_)):
            raise InputError(f"{key} must be True or False, got {out[key]!r}")
    given = {k: out.get(k) for k in STABILITY_MODEL}
    prepare_point(moth, kinematics, out.get("condition"), given)
    if out["trim"] is not None:
        model = {**TRIM_MODEL, **{k: v for k, v in given.items() if v is not None}}
        condition = out.get("condition") or "recorded"
        check_trim_options(
            moth,
            kinematics,
            **model,
            condition=condition,
            tol=out["tol"],
            n_workers=1,
            **out["trim"],
        )
    return out


def _empty(size: int) -> Columns:
    out: Columns = {c: np.full(size, np.nan) for c in STABILITY_OUTPUTS}
    for c in ("trimmed", "equilibrium", "stable"):
        out[c] = np.zeros(size, dtype=bool)
    for c in ("n_modes", "controllable"):
        out[c] = np.zeros(size, dtype=np.int64)
    out["states"] = np.full(size, "", dtype=object)
    for i in range(1, MAX_MODES + 1):
        for c in _TEXT:
            out[c.format(i=i)] = np.full(size, "none", dtype=object)
    out["status"] = np.full(size, "ok", dtype=object)
    out["message"] = np.full(size, "", dtype=object)
    return out


def _none(x: float | None) -> float:
    return math.nan if x is None else float(x)


def sorted_modes(modes: tuple[Mode, ...]) -> list[Mode]:
    """The modes in the sweep's order: ``Re(lambda)`` falling, then ``Im(lambda)`` falling."""
    return sorted(modes, key=lambda m: (-m.eigenvalue.real, -m.eigenvalue.imag))


def _fill(out: Columns, j: int, s: Stability, params: Any, trimmed: bool) -> None:
    """The columns of case ``j`` from its analysis ``s`` at the point ``params``."""
    out["trimmed"][j] = trimmed
    out["equilibrium"][j] = s.equilibrium
    out["eps1"][j], out["eps2"][j], out["eps3"][j] = s.residuals
    out["max_abs_eps"][j] = float(np.abs(s.residuals).max())
    out["stable"][j] = s.stable
    out["n_modes"][j] = len(s.modes)
    out["states"][j] = ",".join(s.states)
    out["controllable"][j] = s.controllable
    out["I_yy"][j] = s.inertia.I_yy
    for p, v in zip(PARAMETERS, params):
        out[f"point_{p}"][j] = v
    for i, m in enumerate(sorted_modes(s.modes), start=1):
        out[f"lambda_{i}_re"][j] = m.eigenvalue.real
        out[f"lambda_{i}_im"][j] = m.eigenvalue.imag
        out[f"mode_{i}_kind"][j] = m.kind
        out[f"mode_{i}_name"][j] = m.name
        for what, t in (
            ("period", m.period),
            ("time_to_half", m.time_to_half),
            ("time_to_double", m.time_to_double),
        ):
            out[f"mode_{i}_{what}_s"][j] = _none(t)
            out[f"mode_{i}_{what}_wingbeats"][j] = _none(m.in_wingbeats(t))
    if not s.equilibrium:
        eps = ", ".join(f"{e:+.3g}" for e in s.residuals)
        out["message"][j] = f"{NOT_EQUILIBRIUM} (eps = {eps}, tol {s.settings['tol']:g})"


def _analyse_one(
    out: Columns,
    j: int,
    base: tuple[Moth, Kinematics],
    case: Mapping[str, Any],
    opts: Mapping[str, Any],
    halted: threading.Event | None,
) -> None:
    """Case ``j``: built, trimmed first when asked, analysed; its columns filled."""
    m, k = case_moth(*base, case, opts.get("donor"))
    aero = case_aerodynamics(opts.get("aerodynamics"), case)
    k0, kl, kd = case_kinematics(k, case, opts.get("k_L", 1.0), opts.get("k_D", 1.0))
    model = {x: opts[x] for x in STABILITY_MODEL[2:] if opts.get(x) is not None}
    model["aerodynamics"] = aero
    tol = opts.get("tol", 0.01)
    if opts.get("trim") is None:
        if halted is not None and halted.is_set():
            raise KeyboardInterrupt
        s = stability(
            m, k0, condition=opts.get("condition"), k_L=kl, k_D=kd, tol=tol, warn=False, **model
        )
        _fill(out, j, s, start_vector(k0, kl, kd), trimmed=False)
        return
    res = trim(
        m,
        k0,
        k_L=kl,
        k_D=kd,
        condition=opts.get("condition") or "recorded",
        tol=tol,
        progress=False,
        callback=halt_callback(halted),
        n_workers=1,
        **{**TRIM_MODEL, **model},
        **opts["trim"],
    )
    if res.interrupted:
        raise KeyboardInterrupt
    s = stability(m, res, tol=tol, warn=False)
    best = res.best
    _fill(out, j, s, [best.params[p] for p in PARAMETERS], trimmed=bool(res.trimmed))
    if not res.trimmed:
        out["status"][j] = "not trimmed"
        note = f"no zero: {res.stop_reason}, max |eps| = {best.max_residual:.3g}; analysed its best"
        out["message"][j] = f"{note}; {out['message'][j]}" if out["message"][j] else note


def _fail(out: Columns, j: int, message: str) -> None:
    """Case ``j`` failed: its numbers back to the fill, ``message`` says why."""
    for c in STABILITY_OUTPUTS:
        if out[c].dtype == object:
            out[c][j] = "none" if c.startswith("mode_") else ""
        elif out[c].dtype == bool:
            out[c][j] = False
        elif out[c].dtype.kind == "i":
            out[c][j] = 0
        else:
            out[c][j] = math.nan
    out["status"][j] = "failed"
    out["message"][j] = message


def check_stability_outputs(out: Columns) -> None:
    """Fail the cases with a number that is not finite where the fill (the module docstring)
    does not put NaN, naming the columns."""
    live = np.flatnonzero(out["status"] != "failed")
    always = ["eps1", "eps2", "eps3", "I_yy", *(f"point_{p}" for p in PARAMETERS)]
    for j in map(int, live):
        bad = [c for c in always if not math.isfinite(out[c][j])]
        for i in range(1, int(out["n_modes"][j]) + 1):
            kind = out[f"mode_{i}_kind"][j]
            cols = [f"lambda_{i}_re", f"lambda_{i}_im"]
            cols += [f"mode_{i}_period_s"] if kind == "oscillatory" else []
            cols += [f"mode_{i}_time_to_half_s"] if out[f"lambda_{i}_re"][j] < 0 else []
            cols += [f"mode_{i}_time_to_double_s"] if out[f"lambda_{i}_re"][j] > 0 else []
            bad += [c for c in cols if not math.isfinite(out[c][j])]
        if bad:
            _fail(out, j, f"non-finite output: {', '.join(bad)}")


def stability_chunk(
    moth: Moth,
    kin: Kinematics,
    cols: Columns,
    options: Mapping[str, Any],
    halted: threading.Event | None = None,
) -> Columns:
    """Analyse the cases ``cols`` one after the other (each trimmed first with ``trim=``);
    once ``halted`` is set, the running case stops as on Ctrl-C.

    Parameters
    ----------
    moth : Moth
        The sweep's base.
    kin : Kinematics
        The sweep's base.
    cols : dict of str to ndarray
        The cases (:func:`mothbem.sweeps.grid.make_cases`).
    options : mapping
        ``donor`` and :data:`STABILITY_OPTIONS`, checked (:func:`check_stability_options`).
    halted : threading.Event, optional
        Set: stop (local threads, on a second Ctrl-C).

    Returns
    -------
    dict of str to ndarray
        :data:`STABILITY_OUTPUTS`, ``status`` and ``message``.

    Raises
    ------
    KeyboardInterrupt
        On Ctrl-C (also when a trim stops on it); any other error of a case is that case's
        ``failed`` row.
    """
    size = n_cases(cols)
    out = _empty(size)
    for j in range(size):
        case = {k: cols[k][j] for k in cols}
        try:
            _analyse_one(out, j, (moth, kin), case, options, halted)
        except Exception as exc:
            _fail(out, j, error_message(exc))
    check_stability_outputs(out)
    return out


__all__ = [
    "MAX_MODES",
    "MODE_COLUMNS",
    "NOT_EQUILIBRIUM",
    "POINT_OUTPUTS",
    "STABILITY_MODEL",
    "STABILITY_OPTIONS",
    "STABILITY_OUTPUTS",
    "TRIM_MODEL",
    "check_stability_options",
    "check_stability_outputs",
    "sorted_modes",
    "stability_chunk",
    "trim_settings",
]
