"""The wingstroke-mean force and moment on the body and their derivatives in the body's states.

:func:`body_derivatives` is the ONE place the flight dynamics asks the model for its
derivatives (docs/dynamics.md section 3). Every derivative is exact: the kernel's forward mode
(:func:`mothbem.model.evaluation.mean_jacobian`) along the body's states of
:data:`mothbem.model.motion.BODY_STATES`. The longitudinal ones (``u``, ``w``, ``q``,
``chi``) and the controls take the kernel's mirror rule (the left wing the mirror image of the
right); the lateral ones (``v``, ``p``, ``r``, ``roll``) a second pass in which each wing sees
its own airflow (docs/model.md section 12).

A body attitude change turns the wings with the body: ``chi`` up by ``d`` moves the stroke
plane's angle ``beta`` (measured from the horizontal) down by ``d``, so ``beta + chi``, the
stroke plane relative to the body, is kept; a body pitch rate ``q`` likewise adds ``q`` to
``chi'`` and ``-q`` to ``beta'``; a roll turns the body, the wings and their loads about the
frame's x axis.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mothbem import _core
from mothbem.conventions.constants import Constants
from mothbem.equilibrium.bounds import parameter_directions
from mothbem.exceptions import InputError, MothbemError
from mothbem.geometry.morphology import Moth
from mothbem.kinematics.series import VARIABLES, Kinematics
from mothbem.model.aerodynamics import Aerodynamics
from mothbem.model.evaluation import DEFAULT_N_SAMPLES, ModelOptions, PreparedModel
from mothbem.model.motion import state_directions

Array = NDArray[np.float64]

#: The longitudinal states: forward and vertical speed (m/s, body frame of the source, x
#: forward, z down), pitch rate (rad/s, nose up > 0) and pitch attitude chi (rad).
LONGITUDINAL: tuple[str, ...] = ("u", "w", "q", "chi")
#: The lateral states: side-slip speed (m/s, y to the right wing), roll rate, yaw rate
#: (rad/s) and roll attitude (rad, right wing down > 0).
LATERAL: tuple[str, ...] = ("v", "p", "r", "roll")
#: The rows of the derivatives: force (N) and moment about the COM (N m), body frame.
LOADS: tuple[str, ...] = ("F_x", "F_y", "F_z", "M_x", "M_y", "M_z")
#: The kinematic parameters the trim can vary that act as controls (the body angle's mean is
#: the state chi; the trim factors are the model's, not the moth's).
CONTROLS: tuple[str, ...] = (
    "n",
    "beta_r",
    "beta_mean",
    "phi_mean",
    "phi_pp",
    "alpha_mean",
    "alpha_pp",
    "theta_mean",
    "theta_pp",
)
#: Why the lateral derivatives are missing when ``lateral=False`` is asked for.
LATERAL_MISSING = "the lateral states (v, p, r, roll) were not asked for (lateral=False)"

_ROW = {v: i for i, v in enumerate(VARIABLES)}


@dataclass(frozen=True, repr=False)
class BodyDerivatives:
    """Wingstroke-mean loads on the body and their derivatives in the body's states.

    Attributes
    ----------
    force : ndarray, shape (3,)
        Mean force on the body (the wings' aerodynamic force, plus the body's drag and the
        wings' inertial force as ``settings`` says), N, body frame (x forward, z down).
    moment : ndarray, shape (3,)
        Mean moment about the COM (the wings' aerodynamic moment), N m.
    states : tuple of str
        The states differentiated (columns of :attr:`jacobian`).
    jacobian : ndarray, shape (6, len(states))
        ``d (F_x, F_y, F_z, M_x, M_y, M_z) / d state``, SI units.
    methods : dict of str to str
        For each state: ``"exact"`` (forward mode through the kernel) or
        ``"central difference (h=...)"``.
    missing : tuple of str
        States whose derivatives the kernel cannot give yet, with :attr:`missing_reason`.
    controls : tuple of str
        The kinematic parameters of :attr:`control_jacobian` (columns), all exact.
    control_jacobian : ndarray, shape (6, len(controls))
        ``d loads / d control`` (Hz, rad).
    settings : dict
        ``k_L``, ``k_D``, ``n_samples``, ``body_drag``, ``inertial``.
    """

    force: Array
    moment: Array
    states: tuple[str, ...]
    jacobian: Array
    methods: dict[str, str]
    missing: tuple[str, ...]
    missing_reason: str
    controls: tuple[str, ...]
    control_jacobian: Array
    settings: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("force", "moment", "jacobian", "control_jacobian"):
            a = np.array(getattr(self, name), dtype=float)
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    def __getitem__(self, key: tuple[str, str]) -> float:
        """``d["F_x", "u"]``: one derivative (a state or a control).

        Raises
        ------
        KeyError
            An unknown load, or a state or control not differentiated.
        """
        load, x = key
        if load not in LOADS:
            raise KeyError(f"{load!r}: loads are {list(LOADS)}")
        i = LOADS.index(load)
        if x in self.states:
            return float(self.jacobian[i, self.states.index(x)])
        if x in self.controls:
            return float(self.control_jacobian[i, self.controls.index(x)])
        raise KeyError(f"{x!r}: states {list(self.states)}, controls {list(self.controls)}")

    def __repr__(self) -> str:
        exact = [s for s, m in self.methods.items() if m == "exact"]
        diff = [s for s, m in self.methods.items() if m != "exact"]
        return (
            f"BodyDerivatives(states {list(self.states)}: exact {exact}, differences {diff}; "
            f"missing {list(self.missing)}; {len(self.controls)} controls)"
        )


def _model_kwargs(
    n_samples: int,
    options: ModelOptions | None,
    constants: Constants | None,
    aerodynamics: Aerodynamics | None,
) -> dict[str, Any]:
    return {
        "n_samples": n_samples,
        "options": options,
        "constants": constants,
        "aerodynamics": aerodynamics,
    }


def _state_directions(table: Array, pp: Array, controls: Sequence[str]) -> dict[str, Array]:
    """Directions of the longitudinal states (u, w, q, chi) and then the controls."""
    d = parameter_directions(table, pp, list(controls) or ["n"])
    k = len(controls)
    state = state_directions(LONGITUDINAL)
    out = {key: np.concatenate([state[key], np.asarray(d[key])[:k]]) for key in d}
    out["dbody"] = np.concatenate([state["dbody"], np.zeros((k, state["dbody"].shape[1]))])
    return out


def _loads(raw: Array, body_drag: bool, inertial: bool, still: bool = False) -> Array:
    """The six loads of a kernel output (values (17,) or jacobian rows (17, P)).

    ``still``: the body does not move through the air (``u = w = 0`` at every sample), where
    the body's angle of attack is undefined and the kernel's derivative of the body drag is
    NaN; there the drag and its derivatives are 0 (``|F_b| <= 1/2 rho max(C_D,b) S_b |V_b|^2``).
    """
    drag = raw[9:12]
    if body_drag and still:
        drag = np.where(np.isfinite(drag), drag, 0.0)
    force = raw[0:3] + (drag if body_drag else 0.0) + (raw[6:9] if inertial else 0.0)
    return np.concatenate([force, raw[3:6]])


def _still(table: Array) -> bool:
    """The body's speed through the air is zero throughout (u and w series all zero)."""
    return not np.any(table[[_ROW["u"], _ROW["w"]]])


def sampled_loads(
    model: PreparedModel,
    states: Array,
    period: float,
    beta_r: float,
    k_L: float,
    k_D: float,
    *,
    body_drag: bool,
    inertial: bool,
    body: Array | None = None,
) -> Array:
    """The loads (F, M) at each of the sampled states ``(7, 3, N)``: shape (N, 6).

    The kernel's instantaneous force and moment (all three components), plus the body's drag
    and the wings' inertial force as asked. With ``body`` (N, 5: ``v``, ``p``, ``q``, ``r``,
    ``roll``; :data:`mothbem.model.motion.BODY_MOTION`) the body moves so at each sample and
    each wing sees its own airflow (docs/model.md section 12); without, the mirror rule's fast
    path.
    """
    states = np.ascontiguousarray(states)
    if body is None:
        raw = _core.evaluate_states(model.model, states, period, beta_r, k_L, k_D, False)
        ser = raw["series"]
        aero = ser["force_translational"] + ser["force_rotational"] + ser["force_added_mass"]
        moment = ser["moment_translational"] + ser["moment_rotational"] + ser["moment_added_mass"]
        drag, inertia = ser["body_drag"], ser["inertial_force"]
    else:
        body = np.ascontiguousarray(body, dtype=float)
        lateral = _core.sample_loads(model.model, states, period, beta_r, k_L, k_D, body)
        loads = np.asarray(lateral["loads"])
        aero, moment, inertia, drag = (loads[:, k : k + 3] for k in (0, 3, 6, 9))
    force = np.array(aero, dtype=float)
    if body_drag:
        force += drag
    if inertial:
        force += inertia
    return np.hstack([force, moment])


def body_derivatives(
    moth: Moth,
    kinematics: Kinematics,
    *,
    k_L: float = 1.0,
    k_D: float = 1.0,
    aerodynamics: Aerodynamics | None = None,
    options: ModelOptions | None = None,
    constants: Constants | None = None,
    n_samples: int = DEFAULT_N_SAMPLES,
    body_drag: bool = True,
    inertial: bool = True,
    controls: Sequence[str] | None = None,
    lateral: bool = True,
    q_step: float | None = None,
) -> BodyDerivatives:
    """Mean loads on the body and their derivatives in its states (the module docstring).

    Parameters
    ----------
    moth : Moth
    kinematics : Kinematics
        The point: the body's mean ``u``, ``w``, ``chi`` are the state; its pitch rate is 0.
    k_L : float
        Trim factor on the lift coefficient.
    k_D : float
        Trim factor on the drag coefficient.
    aerodynamics : Aerodynamics, optional
        The coefficient set (default the SI's).
    options : ModelOptions, optional
        The model switches.
    constants : Constants, optional
        Air density, viscosity, g.
    n_samples : int
        Samples per wingstroke.
    body_drag : bool
        Count the body's drag in the force.
    inertial : bool
        Count the wings' inertial force (its mean is zero, and so are its derivatives in the
        speeds; kept for the trim's choice).
    controls : sequence of str, optional
        Kinematic parameters for :attr:`BodyDerivatives.control_jacobian` (default
        :data:`CONTROLS`; a p-p of a constant series is left out).
    lateral : bool
        Also the lateral states ``v``, ``p``, ``r``, ``roll`` (a second kernel pass, each
        wing in its own airflow); without, they are :attr:`BodyDerivatives.missing`.
    q_step : float, optional
        Deprecated and ignored: the pitch rate's derivative is exact now (it was a central
        difference of this step before 0.3).

    Returns
    -------
    BodyDerivatives

    Raises
    ------
    InputError
        Not a Kinematics; an unknown control; the model's own checks.
    """
    _check_point(kinematics, q_step, aerodynamics)
    kernel = PreparedModel(moth, **_model_kwargs(n_samples, options, constants, aerodynamics))
    table = np.array(kinematics.as_array(), dtype=float)
    pp = np.array([kinematics.pp(v) for v in VARIABLES[:5]])
    names = _control_names(controls, pp)
    still = _still(table)

    def derivatives(directions: dict[str, Array]) -> tuple[Array, Array]:
        """The loads and their derivatives along ``directions`` (one kernel pass)."""
        jac = kernel.jacobian(
            table, kinematics.n, kinematics.beta_r, directions, k_L=k_L, k_D=k_D,
            with_power=False,
        )  # fmt: skip
        return (
            _loads(np.asarray(jac["values"]), body_drag, inertial, still),
            _loads(np.asarray(jac["jacobian"]), body_drag, inertial, still),
        )

    values, rows = derivatives(_state_directions(table, pp, names))
    n_long = len(LONGITUDINAL)
    columns, states = [rows[:, :n_long]], LONGITUDINAL
    if lateral:
        columns.append(derivatives(state_directions(LATERAL))[1])
        states = LONGITUDINAL + LATERAL
    jacobian = np.hstack(columns)
    _check_finite(kinematics, values, rows, jacobian)
    return BodyDerivatives(
        force=values[:3],
        moment=values[3:],
        states=states,
        jacobian=jacobian,
        methods=dict.fromkeys(states, "exact"),
        missing=() if lateral else LATERAL,
        missing_reason="" if lateral else LATERAL_MISSING,
        controls=tuple(names),
        control_jacobian=rows[:, n_long:],
        settings={
            "k_L": float(k_L),
            "k_D": float(k_D),
            "n_samples": kernel.n_samples,
            "body_drag": bool(body_drag),
            "inertial": bool(inertial),
        },
    )


def _check_point(kinematics: Any, q_step: Any, aerodynamics: Any) -> None:
    """:func:`body_derivatives`' checks of its point, before any work."""
    if not isinstance(kinematics, Kinematics):
        raise InputError(
            f"kinematics must be a mothbem.Kinematics, got {type(kinematics).__name__}"
        )
    if q_step is not None:
        warnings.warn(
            "body_derivatives(q_step=) is deprecated and ignored: the pitch rate's derivative "
            "is exact (the kernel's forward mode)",
            DeprecationWarning,
            stacklevel=3,
        )
    if aerodynamics is not None and getattr(aerodynamics, "wagner", False):
        raise InputError(
            "aerodynamics: the Wagner delay depends on the whole wingstroke's samples; the "
            "flight dynamics needs instantaneous loads (use a set without it)"
        )


def _control_names(controls: Sequence[str] | None, pp: Array) -> list[str]:
    """The controls asked for (default :data:`CONTROLS`), less the p-p of a constant series."""
    names = list(CONTROLS if controls is None else controls)
    unknown = [c for c in names if c not in CONTROLS]
    if unknown:
        raise InputError(f"controls: unknown {unknown}; known: {list(CONTROLS)}")
    return [c for c in names if not (c.endswith("_pp") and pp[_ROW[c[:-3]]] == 0.0)]


def _check_finite(kinematics: Kinematics, *arrays: Array) -> None:
    """A kernel result with a non-finite entry is the kernel's fault: say where."""
    if not all(np.all(np.isfinite(a)) for a in arrays):
        raise MothbemError(
            "body_derivatives: the kernel gave non-finite loads or derivatives at this point "
            f"(u = {kinematics.mean('u')!r} m/s, w = {kinematics.mean('w')!r} m/s); "
            "please report it"
        )


__all__ = [
    "CONTROLS",
    "LATERAL",
    "LATERAL_MISSING",
    "LOADS",
    "LONGITUDINAL",
    "BodyDerivatives",
    "body_derivatives",
    "sampled_loads",
]
