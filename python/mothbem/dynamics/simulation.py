"""``mb.simulate``: wingbeat-resolved flight of a rigid moth (docs/dynamics.md 6).

The body's equations of motion in the source's body frame (x forward along the horizontal, z
down; :mod:`mothbem.dynamics.linear`) are integrated with the kernel's **instantaneous** loads
at the body's current state: the wings' aerodynamic force and moment, the body's drag and the
wings' inertial force. The wings move relative to the body as the kinematics prescribe: the
stroke plane relative to the body, ``beta + chi``, and ``phi``, ``theta``, ``alpha`` follow the
series; the body's pitch ``chi`` and rate ``q`` and its speeds ``u``, ``w`` are the state (the
kinematics' own ``chi(t)``, ``u(t)``, ``w(t)`` give only the start). The body's angular
acceleration is left out of the wings' kinematic input (as the model leaves the body's
acceleration out of its added mass).

With a lateral state in the perturbation the flight has six degrees of freedom: the states
``(u, w, q, chi, v, p, r, roll)``, the kernel's loads with each wing in its own airflow
(:func:`~mothbem.dynamics.derivatives.sampled_loads` with ``body``), and the equations of
:mod:`mothbem.dynamics.linear` in a frame that turns with the body's yaw: ``m (du/dt - r v) =
X``, ``m (dv/dt + r u) = Y``, ``m dw/dt = Z + m g``, ``I_yy dq/dt = M``, ``J (dp/dt, dr/dt) =
(L, N)``, ``dchi/dt = q``, ``droll/dt = p`` (the gyroscopic terms, of second order in the rates,
left out, as the linear model leaves them).

Two integrators:

- ``"collocation"`` (default): per wingbeat, the trapezoidal rule on the kernel's ``n_samples``
  phases, solved by fixed-point iteration from the previous wingbeat's trajectory; each
  iteration is one kernel call for the whole wingbeat. Over a wingbeat the trapezoidal rule on
  the periodic forcing is the sample mean the averaged model uses, so the two agree by
  construction to the averaging theorem's order.
- ``"solve_ivp"``: scipy's adaptive Runge-Kutta (``RK45``) with one kernel call per stage:
  independent of the first, and slower (the check in the tests and docs).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mothbem._util.validate import finite_scalar, positive_int
from mothbem.conventions.constants import Constants
from mothbem.dynamics.derivatives import (
    CONTROLS,
    LATERAL,
    LONGITUDINAL,
    sampled_loads,
)
from mothbem.dynamics.inertia import Inertia, moth_inertia
from mothbem.exceptions import InputError, MothbemError
from mothbem.geometry.morphology import Moth
from mothbem.kinematics.series import VARIABLES, Kinematics
from mothbem.model.aerodynamics import Aerodynamics
from mothbem.model.evaluation import ModelOptions, PreparedModel

Array = NDArray[np.float64]

_ROW = {v: i for i, v in enumerate(VARIABLES)}

#: Default divergence bounds: a speed change (m/s), a pitch-rate (rad/s) and pitch change (rad).
DEFAULT_BOUNDS: dict[str, float] = {"speed": 5.0, "q": 200.0, "chi": math.pi / 2.0}

#: The collocation's fixed-point tolerance (of the non-dimensional state) and iteration limit.
_TOL, _MAX_ITER = 1e-8, 60


@dataclass(frozen=True, repr=False)
class Simulation:
    """A simulated flight (frozen; arrays read-only).

    Attributes
    ----------
    t : ndarray, shape (M,)
        Times, s.
    states : tuple of str
        ``("u", "w", "q", "chi")``, and ``("v", "p", "r", "roll")`` after them when lateral.
    state : ndarray, shape (M, len(states))
        The state at ``t`` (m/s, m/s, rad/s, rad, m/s, rad/s, rad/s, rad).
    position : ndarray, shape (M, 3)
        The COM in the earth frame (x forward, y right, z down; origin at the start, the
        heading integrated from the yaw rate), m.
    wingbeat_t : ndarray, shape (K,)
        Start of each completed wingbeat, s.
    wingbeat_mean : ndarray, shape (K, len(states))
        The state's mean over each wingbeat.
    status : str
        ``"ok"``, or ``"diverged"`` when the state left :attr:`bounds` (the arrays stop there;
        never NaN).
    message : str
        What happened.
    bounds : dict of str to float
        The divergence bounds: change of speed (m/s), pitch rate (rad/s), change of pitch (rad).
    inertia : Inertia
    settings : dict
        Integrator, samples, wingbeats asked for, perturbation, kernel calls.
    """

    t: Array
    states: tuple[str, ...]
    state: Array
    position: Array
    wingbeat_t: Array
    wingbeat_mean: Array
    status: str
    message: str
    bounds: dict[str, float]
    inertia: Inertia
    settings: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("t", "state", "position", "wingbeat_t", "wingbeat_mean"):
            a = np.array(getattr(self, name), dtype=float)
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    @property
    def wingbeats(self) -> int:
        """Completed wingbeats."""
        return int(self.wingbeat_t.shape[0])

    def to_pandas(self) -> Any:
        """The time series: ``t_s``, ``u_m_s``, ``w_m_s``, ``q_rad_s``, ``chi_rad`` (and
        ``v_m_s``, ``p_rad_s``, ``r_rad_s``, ``roll_rad`` when lateral), ``x_m``, ``z_m`` (and
        ``y_m``) (earth frame)."""
        import pandas as pd

        cols = dict(zip(_COLUMNS, self.state.T))
        cols["x_m"] = self.position[:, 0]
        if len(self.states) > 4:
            cols["y_m"] = self.position[:, 1]
        cols["z_m"] = self.position[:, 2]
        return pd.DataFrame(cols, index=pd.Index(self.t, name="t_s"))

    def wingbeat_table(self) -> Any:
        """The per-wingbeat means, indexed by the wingbeat's start ``t_s``."""
        import pandas as pd

        return pd.DataFrame(
            dict(zip(_COLUMNS, self.wingbeat_mean.T)),
            index=pd.Index(self.wingbeat_t, name="t_s"),
        )

    def plot(self, path: Any = None) -> Any:
        """The state over time (resolved, grey; wingbeat means, dots) and the flight path.

        Returns
        -------
        matplotlib Figure
        """
        from mothbem.dynamics.plots import plot_simulation

        return plot_simulation(self, path)

    def __repr__(self) -> str:
        end = self.wingbeat_mean[-1] if self.wingbeats else self.state[-1]
        return (
            f"Simulation({self.status}, {self.wingbeats} wingbeats, {self.t[-1]:.4g} s, "
            f"{self.settings.get('integrator')}; last wingbeat mean u={end[0]:+.4g} m/s, "
            f"w={end[1]:+.4g} m/s, q={end[2]:+.4g} rad/s, chi={math.degrees(end[3]):.4g} deg)"
        )


_COLUMNS = ("u_m_s", "w_m_s", "q_rad_s", "chi_rad", "v_m_s", "p_rad_s", "r_rad_s", "roll_rad")


@dataclass
class _Flight:
    """What the integrators share: the kernel, the masses and the kinematic input."""

    kernel: PreparedModel
    k_L: float
    k_D: float
    mass: float
    I_yy: float
    g: float
    body_drag: bool
    inertial: bool
    calls: int = 0
    #: The lateral block of the inertia tensor, ``[[J_xx, J_xz], [J_xz, J_zz]]`` (kg m^2);
    #: None for a longitudinal flight.
    lateral: Array | None = None

    def base_states(self, kin: Kinematics, t: Array) -> Array:
        """The kinematic input at phases ``t`` (s from the wingbeat's start), body rows later:
        ``beta`` holds ``beta + chi`` (the stroke plane relative to the body)."""
        out = np.zeros((7, 3, t.shape[0]))
        for v in ("phi", "theta", "alpha"):
            for d in range(3):
                out[_ROW[v], d] = kin(v, t, d)
        for d in range(3):
            out[_ROW["beta"], d] = kin("beta", t, d) + kin("chi", t, d)
        return out

    @property
    def states(self) -> tuple[str, ...]:
        return LONGITUDINAL if self.lateral is None else LONGITUDINAL + LATERAL

    def rates(self, base: Array, x: Array, kin: Kinematics) -> Array:
        """``dx/dt`` (n, k) of the states ``x`` (n, k) at the base input's phases."""
        s = base.copy()
        u, w, q, chi = x[:, :4].T
        s[_ROW["chi"], 0], s[_ROW["chi"], 1] = chi, q
        s[_ROW["beta"], 0] -= chi
        s[_ROW["beta"], 1] -= q
        s[_ROW["u"], 0], s[_ROW["w"], 0] = u, w
        args = (kin.period, kin.beta_r, self.k_L, self.k_D)
        switches: dict[str, Any] = {"body_drag": self.body_drag, "inertial": self.inertial}
        self.calls += 1
        if self.lateral is None:
            loads = sampled_loads(self.kernel, s, *args, **switches)
            return np.column_stack(
                [
                    loads[:, 0] / self.mass,
                    loads[:, 2] / self.mass + self.g,
                    loads[:, 4] / self.I_yy,
                    q,
                ]
            )
        v, p, r, roll = x[:, 4:].T
        body = np.column_stack([v, p, np.zeros_like(p), r, roll])
        loads = sampled_loads(self.kernel, s, *args, **switches, body=body)
        pr = np.linalg.solve(self.lateral, loads[:, [3, 5]].T).T
        return np.column_stack(
            [
                loads[:, 0] / self.mass + r * v,
                loads[:, 2] / self.mass + self.g,
                loads[:, 4] / self.I_yy,
                q,
                loads[:, 1] / self.mass - r * u,
                pr[:, 0],
                pr[:, 1],
                p,
            ]
        )


def _controlled(base: Kinematics, changes: Mapping[str, float]) -> Kinematics:
    """``base`` with the controller's changes (offsets of :data:`CONTROLS`) applied."""
    if not isinstance(changes, Mapping):
        raise InputError(
            f"controller must return a mapping of kinematic changes, got {type(changes).__name__}"
        )
    unknown = [k for k in changes if k not in CONTROLS]
    if unknown:
        raise InputError(f"controller returned unknown parameter(s) {unknown}; known: {CONTROLS}")
    kin = base
    for name, delta in changes.items():
        delta = float(delta)
        if not math.isfinite(delta):
            raise InputError(f"controller returned a non-finite change of {name}: {delta!r}")
        if name == "n":
            kin = kin.replace(n=base.n + delta)
        elif name == "beta_r":
            kin = kin.replace(beta_r=base.beta_r + delta)
        else:
            var, kind = name.rsplit("_", 1)
            if kind == "mean":
                kin = kin.with_mean_pp(var, mean=base.mean(var) + delta)
            else:
                kin = kin.with_mean_pp(var, pp=base.pp(var) + delta)
    return kin


def _collocate(
    flight: _Flight,
    kin: Kinematics,
    x0: Array,
    guess: Array | None,
    n: int,
    scales: Array,
    a: Array,
) -> Array:
    """One wingbeat by the trapezoidal rule at ``n`` phases (``n + 1`` points, the last the
    next wingbeat's start). Returns (n + 1, 4).

    The equations ``x_i - x_{i-1} - h/2 (f_{i-1} + f_i) = 0`` are solved by simplified Newton
    iterations with the averaged system matrix ``a`` in place of the instantaneous Jacobian:
    each iteration is one kernel call for the whole wingbeat and a sweep of the linear
    recurrence ``(I - h/2 a) d_i = (I + h/2 a) d_{i-1} - G_i``.
    """
    h = kin.period / n
    t = np.arange(n + 1, dtype=np.float64) * h
    base = flight.base_states(kin, t)
    k = x0.shape[0]
    eye = np.eye(k)
    p = np.linalg.inv(eye - 0.5 * h * a)
    q = p @ (eye + 0.5 * h * a)
    x = np.repeat(x0[None, :], n + 1, axis=0) if guess is None else guess + (x0 - guess[0])
    change = math.inf
    for _ in range(_MAX_ITER):
        f = flight.rates(base, x, kin)
        g = x[1:] - x[:-1] - 0.5 * h * (f[1:] + f[:-1])
        pg = g @ p.T
        d = np.zeros((n + 1, k))
        for i in range(1, n + 1):
            d[i] = q @ d[i - 1] - pg[i - 1]
        x = x + d
        change = float(np.max(np.abs(d) / scales))
        if change < _TOL or not np.all(np.isfinite(x)):
            return x
    raise MothbemError(
        f"simulate: the collocation did not converge within a wingbeat (last change {change:.3g});"
        " use integrator='solve_ivp'"
    )


def _periodic_offset(flight: _Flight, kin: Kinematics, x_ref: Array, n: int) -> Array:
    """Where the periodic orbit about the mean state ``x_ref`` starts a wingbeat, to first
    order: the zero-mean part of the rates at the frozen state, integrated twice (the pitch
    from the rate) with zero mean. Starting there, the wingbeat means start at ``x_ref``."""
    h = kin.period / n
    base = flight.base_states(kin, np.arange(n, dtype=np.float64) * h)
    f = flight.rates(base, np.tile(x_ref, (n, 1)), kin)
    f0 = f - f.mean(axis=0)
    k = x_ref.shape[0]
    v = np.concatenate([np.zeros((1, k)), np.cumsum(0.5 * h * (f0[1:] + f0[:-1]), axis=0)])
    v -= v.mean(axis=0)
    out = v[0].copy()
    # the attitudes from their rates: chi from q, and roll from p
    for angle, rate in ((3, 2), (7, 5))[: 1 if k == 4 else 2]:
        a = np.concatenate([[0.0], np.cumsum(0.5 * h * (v[1:, rate] + v[:-1, rate]))])
        out[angle] = a[0] - a.mean()
    return out


def _ivp_wingbeat(flight: _Flight, kin: Kinematics, x0: Array, n: int, rtol: float) -> Array:
    """One wingbeat by scipy's RK45, one kernel call per stage; the state at ``n + 1`` phases."""
    from scipy.integrate import solve_ivp

    def rhs(t: float, x: Array) -> Array:
        base = flight.base_states(kin, np.array([t]))
        return flight.rates(base, x[None, :], kin)[0]

    t_eval = np.arange(n + 1) * kin.period / n
    sol = solve_ivp(
        rhs,
        (0.0, kin.period),
        x0,
        method="RK45",
        t_eval=t_eval,
        rtol=rtol,
        atol=rtol * 1e-3,
        max_step=kin.period / 16,
    )
    if sol.status != 0 or sol.y.shape[1] != n + 1:
        return np.full((n + 1, x0.shape[0]), np.nan)
    return np.asarray(sol.y.T)


def _outside(x: Array, x_ref: Array, bounds: Mapping[str, float]) -> str | None:
    """Which bound the states ``x`` (n, 4) leave, or None."""
    if not np.all(np.isfinite(x)):
        return "the state became non-finite"
    dx = x - x_ref
    speed = np.sqrt(dx[:, 0] ** 2 + dx[:, 1] ** 2 + (dx[:, 4] ** 2 if x.shape[1] > 4 else 0.0))
    if speed.max() > bounds["speed"]:
        return f"the speed changed by more than {bounds['speed']} m/s"
    lateral = x.shape[1] > 4
    rates = {2: "pitch", 5: "roll", 6: "yaw"} if lateral else {2: "pitch"}
    for col, name in rates.items():
        if np.abs(x[:, col]).max() > bounds["q"]:
            return f"the {name} rate exceeded {bounds['q']} rad/s"
    for col, name in ({3: "pitch", 7: "roll"} if lateral else {3: "pitch"}).items():
        if np.abs(dx[:, col]).max() > bounds["chi"]:
            return f"the {name} attitude changed by more than {math.degrees(bounds['chi']):.0f} deg"
    return None


def simulate(
    moth: Moth,
    kinematics: Kinematics | Any,
    *,
    wingbeats: int,
    perturbation: Mapping[str, float] | None = None,
    controller: Callable[[dict[str, float]], Mapping[str, float]] | None = None,
    condition: str | float | None = None,
    k_L: float | None = None,
    k_D: float | None = None,
    aerodynamics: Aerodynamics | None = None,
    options: ModelOptions | None = None,
    constants: Constants | None = None,
    n_samples: int = 128,
    body_drag: bool | None = None,
    inertial: bool | None = None,
    integrator: str = "collocation",
    rtol: float = 1e-6,
    bounds: Mapping[str, float] | None = None,
    start: str = "periodic",
) -> Simulation:
    """Wingbeat-resolved flight from the point's mean state (module docstring): longitudinal,
    or with six degrees of freedom when ``perturbation`` names a lateral state.

    Parameters
    ----------
    moth : Moth
    kinematics : Kinematics or TrimResult
        The wing kinematics relative to the body, and the start: the means of ``u``, ``w``,
        ``chi`` (pitch rate 0). A TrimResult gives its best point and settings, as for
        :func:`mothbem.stability`.
    wingbeats : int
        Wingbeats to simulate (>= 1).
    perturbation : mapping of str to float, optional
        Offsets of the start state, SI: ``{"u": 0.05, "q": 0.5}`` (m/s, m/s, rad/s, rad); a
        lateral state (``"v"``, ``"p"``, ``"r"``, ``"roll"``: m/s, rad/s, rad/s, rad), even at
        0, makes the flight six-degree-of-freedom.
    controller : callable, optional
        Called after each wingbeat with its mean state (``{"u": ..., "w": ..., "q": ...,
        "chi": ..., "wingbeat": k}``, and the lateral states when simulated); returns
        changes of the kinematic parameters (:data:`~mothbem.dynamics.derivatives.CONTROLS`,
        offsets from the start kinematics, Hz or rad) for the next wingbeat.
    condition : "recorded" or float, optional
        As for :func:`mothbem.stability`.
    k_L : float, optional
        Trim factor on lift (default 1, or the trim's).
    k_D : float, optional
        Trim factor on drag (default 1, or the trim's).
    aerodynamics : Aerodynamics, optional
        Coefficient set (without the Wagner delay).
    options : ModelOptions, optional
        Model switches.
    constants : Constants, optional
        Air density, viscosity, g.
    n_samples : int
        Phases per wingbeat (the collocation's points; the output's resolution).
    body_drag : bool, optional
        Count the body's drag (default True, or the trim's).
    inertial : bool, optional
        Count the wings' inertial force (default True, or the trim's).
    integrator : {"collocation", "solve_ivp"}
        See the module docstring.
    rtol : float
        Relative tolerance of ``"solve_ivp"``.
    bounds : mapping, optional
        Divergence bounds, :data:`DEFAULT_BOUNDS` keys (``speed``, ``q``, ``chi``; in a
        six-degree-of-freedom flight ``q`` bounds every rate and ``chi`` every attitude).
    start : {"periodic", "mean"}
        ``"periodic"``: start where the periodic orbit about the mean state starts a wingbeat
        (to first order), so the unperturbed wingbeat means start at the mean state;
        ``"mean"``: start at the mean state itself (the wingbeat's own oscillation then adds a
        disturbance of its own).

    Returns
    -------
    Simulation
        ``status`` ``"diverged"`` (arrays up to the last wingbeat inside the bounds) when the
        state leaves the bounds.

    Raises
    ------
    InputError
        Bad arguments (an unknown state in ``perturbation``, a controller's bad change, ...).
    """
    from mothbem.dynamics.analysis import prepare_point

    given: dict[str, Any] = {"k_L": k_L, "k_D": k_D, "aerodynamics": aerodynamics}
    given.update(options=options, constants=constants, body_drag=body_drag, inertial=inertial)
    kin, kw = prepare_point(moth, kinematics, condition, given)
    _check(wingbeats, integrator, start)
    n_samples = positive_int("n_samples", n_samples, minimum=8)
    rtol = finite_scalar("rtol", rtol, positive=True)
    if bounds is not None and not isinstance(bounds, Mapping):
        raise InputError(f"bounds must be a mapping of state -> bound, got {type(bounds).__name__}")
    bnd = {**DEFAULT_BOUNDS, **(bounds or {})}
    for key, value in bnd.items():
        finite_scalar(f"bounds[{key!r}]", value, positive=True)
    c = kw["constants"] or Constants()
    inertia = moth_inertia(moth, kin, c)
    delta, lateral = _perturbation(perturbation)
    flight = _flight(moth, kw, c, inertia)
    x_ref = np.array([kin.mean("u"), kin.mean("w"), 0.0, kin.mean("chi")])
    u_ref = 2.0 * kin.pp("phi") * kin.n * moth.wing.r2
    rate = u_ref / moth.wing.mean_chord
    scales = np.array([u_ref, u_ref, rate, 1.0])
    if lateral:
        flight.lateral = inertia.tensor(kin.mean("chi"))[np.ix_([0, 2], [0, 2])]
        x_ref = np.concatenate([x_ref, np.zeros(4)])
        scales = np.concatenate([scales, [u_ref, rate, rate, 1.0]])
    else:
        delta = delta[:4]
    offset = _periodic_offset(flight, kin, x_ref, n_samples) if start == "periodic" else 0.0
    x0 = x_ref + offset + delta
    a = None
    if integrator == "collocation":
        a = _averaged_matrix(moth, kin, kw, inertia, n_samples, lateral)
    run = _Run(flight, kin, n_samples, scales, a, rtol, x_ref, bnd)
    status, message = run.fly(x0, wingbeats, controller)
    settings = {
        "integrator": integrator,
        "n_samples": n_samples,
        "wingbeats": wingbeats,
        "perturbation": dict(perturbation or {}),
        "start": start,
        **{k: kw[k] for k in ("k_L", "k_D", "body_drag", "inertial")},
    }
    return run.result(status, message, inertia, settings)


@dataclass
class _Run:
    """The wingbeat loop and what it collects."""

    flight: _Flight
    kin: Kinematics
    n: int
    scales: Array
    a: Array | None
    rtol: float
    x_ref: Array
    bounds: Mapping[str, float]
    ts: list[Array] = field(default_factory=list)
    xs: list[Array] = field(default_factory=list)
    means: list[Array] = field(default_factory=list)
    starts: list[float] = field(default_factory=list)

    def fly(
        self,
        x0: Array,
        wingbeats: int,
        controller: Callable[[dict[str, float]], Mapping[str, float]] | None,
    ) -> tuple[str, str]:
        """Integrate wingbeat after wingbeat; the status and message."""
        self.ts, self.xs = [np.zeros(1)], [x0[None, :]]
        t0, guess, current = 0.0, None, self.kin
        for k in range(wingbeats):
            start = self.xs[-1][-1]
            if self.a is not None:
                x = _collocate(self.flight, current, start, guess, self.n, self.scales, self.a)
            else:
                x = _ivp_wingbeat(self.flight, current, start, self.n, self.rtol)
            why = _outside(x, self.x_ref, self.bounds)
            if why is not None:
                return "diverged", f"diverged in wingbeat {k + 1} at t = {t0:.4g} s: {why}"
            guess = x
            self.ts.append(t0 + np.arange(1, self.n + 1) * current.period / self.n)
            self.xs.append(x[1:])
            self.starts.append(t0)
            self.means.append(x[:-1].mean(axis=0))
            t0 += current.period
            if controller is not None and k + 1 < wingbeats:
                mean = dict(zip(self.flight.states, map(float, self.means[-1])), wingbeat=k)
                current = _controlled(self.kin, controller(mean))
        return "ok", f"{wingbeats} wingbeats"

    def result(
        self, status: str, message: str, inertia: Inertia, settings: dict[str, Any]
    ) -> Simulation:
        """The Simulation of what was flown."""
        t, state = np.concatenate(self.ts), np.concatenate(self.xs)
        k = len(self.flight.states)
        means = np.array(self.means).reshape(-1, k)
        settings = {**settings, "kernel_calls": self.flight.calls}
        return Simulation(
            t,
            self.flight.states,
            state,
            _positions(t, state),
            np.array(self.starts),
            means,
            status,
            message,
            dict(self.bounds),
            inertia,
            settings,
        )


def _check(wingbeats: Any, integrator: Any, start: Any) -> None:
    """The simulation's own arguments, checked (InputError naming the one at fault)."""
    if isinstance(wingbeats, bool) or not isinstance(wingbeats, (int, np.integer)) or wingbeats < 1:
        raise InputError(f"wingbeats must be an integer >= 1, got {wingbeats!r}")
    if integrator not in ("collocation", "solve_ivp"):
        raise InputError(f"integrator must be 'collocation' or 'solve_ivp', got {integrator!r}")
    if start not in ("periodic", "mean"):
        raise InputError(f"start must be 'periodic' or 'mean', got {start!r}")


def _flight(moth: Moth, kw: Mapping[str, Any], c: Constants, inertia: Inertia) -> _Flight:
    """The kernel and the masses of a simulation."""
    kernel = PreparedModel(
        moth, n_samples=64, options=kw["options"], constants=c, aerodynamics=kw["aerodynamics"]
    )
    return _Flight(
        kernel,
        kw["k_L"],
        kw["k_D"],
        inertia.mass,
        inertia.I_yy,
        c.g,
        kw["body_drag"],
        kw["inertial"],
    )


def _averaged_matrix(
    moth: Moth, kin: Kinematics, kw: Mapping[str, Any], inertia: Inertia, n: int, lateral: bool
) -> Array:
    """The averaged system matrix at the start (the collocation's Newton preconditioner)."""
    from mothbem.dynamics.derivatives import body_derivatives
    from mothbem.dynamics.linear import lateral_matrix, system_matrix

    keys = ("k_L", "k_D", "aerodynamics", "options", "constants", "body_drag", "inertial")
    d = body_derivatives(
        moth, kin, n_samples=n, controls=(), lateral=lateral, **{k: kw[k] for k in keys}
    )
    a = system_matrix(d.jacobian, inertia.mass, inertia.I_yy)
    if not lateral:
        return a
    j = inertia.tensor(kin.mean("chi"))[np.ix_([0, 2], [0, 2])]
    out = np.zeros((8, 8))
    out[:4, :4] = a
    out[4:, 4:] = lateral_matrix(d.jacobian[:, 4:], inertia.mass, j, kin.mean("u"))
    return out


def _perturbation(perturbation: Mapping[str, float] | None) -> tuple[Array, bool]:
    """The start's offsets (8,) and whether a lateral state was named."""
    out = np.zeros(8)
    states = LONGITUDINAL + LATERAL
    if perturbation is None:
        return out, False
    if not isinstance(perturbation, Mapping):
        raise InputError(
            f"perturbation must be a mapping of state to offset, got {type(perturbation).__name__}"
        )
    for key, value in perturbation.items():
        if key not in states:
            raise InputError(
                f"perturbation: unknown state {key!r}; the simulated states are {list(states)}"
            )
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise InputError(f"perturbation[{key!r}] must be a number, got {value!r}") from None
        if not math.isfinite(v):
            raise InputError(f"perturbation[{key!r}] must be finite, got {value!r}")
        out[states.index(key)] = v
    return out, any(key in LATERAL for key in perturbation)


def _positions(t: Array, state: Array) -> Array:
    """The COM's path in the earth frame: the trapezoidal integral of ``(u, v, w)`` turned by
    the heading, itself the integral of the yaw rate (0 for a longitudinal flight)."""
    dt = np.diff(t)[:, None]
    if state.shape[1] > 4:
        r = state[:, 6]
        heading = np.concatenate([[0.0], np.cumsum(0.5 * dt[:, 0] * (r[1:] + r[:-1]))])
        u, side = state[:, 0], state[:, 4]
        c, s = np.cos(heading), np.sin(heading)
        v = np.column_stack([c * u - s * side, s * u + c * side, state[:, 1]])
    else:
        v = np.column_stack([state[:, 0], np.zeros(len(t)), state[:, 1]])
    steps = 0.5 * dt * (v[1:] + v[:-1])
    return np.vstack([np.zeros((1, 3)), np.cumsum(steps, axis=0)])


__all__ = ["DEFAULT_BOUNDS", "Simulation", "simulate"]
