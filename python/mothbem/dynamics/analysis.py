"""``mb.stability``: the linear flight dynamics about one point (docs/dynamics.md).

The point's wingstroke-mean loads and their derivatives come from
:func:`mothbem.dynamics.derivatives.body_derivatives`; the rigid-body model and the modes from
:mod:`mothbem.dynamics.linear`: the longitudinal block (u, w, q, chi) and the lateral (v, p, r,
roll), which decouple about a symmetric equilibrium.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mothbem._util.validate import finite_scalar, positive_int
from mothbem.conventions.constants import Constants
from mothbem.dynamics.derivatives import LATERAL, LONGITUDINAL, BodyDerivatives, body_derivatives
from mothbem.dynamics.inertia import Inertia, moth_inertia
from mothbem.dynamics.linear import (
    Mode,
    controllability_rank,
    lateral_matrix,
    modes_of,
    system_matrix,
)
from mothbem.exceptions import InputError, NotEquilibriumWarning
from mothbem.geometry.morphology import Moth
from mothbem.kinematics.series import Kinematics, check_condition
from mothbem.model.aerodynamics import Aerodynamics
from mothbem.model.evaluation import DEFAULT_N_SAMPLES, ModelOptions

Array = NDArray[np.float64]

#: The dimensional derivatives: load letter x state. X, Y, Z: force along x, y, z (N per unit
#: of the state); L, M, N: rolling, pitching, yawing moment (N m per unit). The longitudinal
#: loads with the longitudinal states, the lateral with the lateral (the cross derivatives
#: vanish by the mirror symmetry of a symmetric equilibrium).
_LETTERS = (("X", 0), ("Z", 2), ("M", 4))
_LATERAL_LETTERS = (("Y", 1), ("L", 3), ("N", 5))

#: Units of the state each derivative is taken in.
_STATE_UNITS = {
    "u": "m/s",
    "w": "m/s",
    "q": "rad/s",
    "chi": "rad",
    "v": "m/s",
    "p": "rad/s",
    "r": "rad/s",
    "roll": "rad",
}


@dataclass(frozen=True)
class Reference:
    """The scales of the non-dimensional derivatives (docs/dynamics.md section 5).

    Attributes
    ----------
    speed : float
        ``U = 2 phi_pp n r2``, the wing's mean flapping speed at the radius of gyration, m/s.
    length : float
        ``c_bar``, the mean chord, m.
    time : float
        ``c_bar / U``, s.
    area : float
        ``S_t = 2 S``, both wings' area, m^2.
    rho : float
        Air density, kg m^-3.
    """

    speed: float
    length: float
    time: float
    area: float
    rho: float

    @property
    def force(self) -> float:
        """``1/2 rho U^2 S_t``, N."""
        return 0.5 * self.rho * self.speed**2 * self.area

    def state_scale(self, state: str) -> float:
        """What divides the state to make it non-dimensional."""
        rate, angle = 1.0 / self.time, 1.0
        return {"u": self.speed, "w": self.speed, "v": self.speed, "chi": angle, "roll": angle}.get(
            state, rate
        )

    def load_scale(self, letter: str) -> float:
        """What divides a force (X, Y, Z) or moment (L, M, N)."""
        return self.force * (self.length if letter in ("L", "M", "N") else 1.0)


@dataclass(frozen=True, repr=False)
class Stability:
    """The linear flight dynamics about one point (frozen; arrays read-only).

    Attributes
    ----------
    states : tuple of str
        The analysed states: longitudinal ``("u", "w", "q", "chi")`` (m/s, m/s, rad/s, rad),
        then lateral ``("v", "p", "r", "roll")`` (m/s, rad/s, rad/s, rad).
    lateral_states : tuple of str
        ``("v", "p", "r", "roll")``; :attr:`lateral_note` says how they were analysed.
    derivatives : dict of str to float
        Dimensional stability derivatives ``X_u``, ``X_w``, ``X_q``, ``X_chi``, ``Z_u``, ...,
        ``M_chi`` and ``Y_v``, ``Y_p``, ..., ``N_roll`` (N or N m per unit of the state; L, M,
        N the rolling, pitching and yawing moments).
    nondimensional : dict of str to float
        The same in the normalisation of :attr:`reference`.
    methods : dict of str to str
        Per state: ``"exact"`` or the central difference used.
    A : ndarray, shape (8, 8)
        The system matrix (gravity and inertia included): the longitudinal block, then the
        lateral (they decouple about a symmetric equilibrium).
    eigenvalues : ndarray (complex)
        The eigenvalues of ``A``, 1/s.
    eigenvectors : ndarray (complex)
        The eigenvectors of ``A``: column ``i`` goes with ``eigenvalues[i]``.
    modes : tuple of Mode
        The natural modes.
    inertia : Inertia
        Mass and moments of inertia (and whether estimated).
    control : dict of str to dict
        Per kinematic parameter, ``{"X": ..., "Z": ..., "M": ...}``: the mean loads' derivatives
        (N or N m per Hz or rad), exact.
    B : ndarray, shape (8, n_controls)
        The input matrix of the controls (columns in :attr:`control`'s order); its lateral
        rows are zero: the controls are symmetric kinematic changes.
    controllable : int
        Rank of the controllability matrix ``[B, AB, ..., A^7 B]`` over all the states (at
        most 4: symmetric controls reach only the longitudinal modes).
    residuals : ndarray, shape (3,)
        ``(F_x/(m g), F_z/(m g) + 1, M_y/(m g r2))`` of the loads the model counts.
    equilibrium : bool
        Every ``|residual| <= tol``.
    reference : Reference
    wingbeat_period : float
        ``1 / n``, s.
    settings : dict
        ``k_L``, ``k_D``, ``n_samples``, ``body_drag``, ``inertial``, ``condition``, ``tol``.
    """

    states: tuple[str, ...]
    lateral_states: tuple[str, ...]
    lateral_note: str
    derivatives: dict[str, float]
    nondimensional: dict[str, float]
    methods: dict[str, str]
    A: Array
    eigenvalues: NDArray[np.complex128]
    eigenvectors: NDArray[np.complex128]
    modes: tuple[Mode, ...]
    inertia: Inertia
    control: dict[str, dict[str, float]]
    B: Array
    controllable: int
    residuals: Array
    equilibrium: bool
    reference: Reference
    wingbeat_period: float
    settings: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("A", "eigenvalues", "eigenvectors", "B", "residuals"):
            a = np.array(getattr(self, name))
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    @property
    def stable(self) -> bool:
        """Every eigenvalue has ``Re < 0``."""
        return bool(np.all(self.eigenvalues.real < 0.0))

    def mode(self, name: str) -> Mode:
        """The mode called ``name``.

        Raises
        ------
        KeyError
            No such mode (the message lists them).
        """
        for m in self.modes:
            if m.name == name:
                return m
        raise KeyError(f"{name!r}: modes are {[m.name for m in self.modes]}")

    def table(self, kind: str = "modes") -> Any:
        """A pandas DataFrame: ``"modes"`` (one row per mode), ``"derivatives"`` (dimensional,
        non-dimensional, unit, method) or ``"control"`` (one row per kinematic parameter).

        Raises
        ------
        InputError
            Another ``kind``.
        """
        import pandas as pd

        if kind == "modes":
            rows = [_mode_row(m) for m in self.modes]
            return pd.DataFrame(rows).set_index("mode")
        if kind == "derivatives":
            rows = []
            for key, value in self.derivatives.items():
                letter, state = key.split("_", 1)
                unit = ("N m" if letter in "LMN" else "N") + f" per {_STATE_UNITS[state]}"
                rows.append(
                    {
                        "derivative": key,
                        "value": value,
                        "unit": unit,
                        "nondimensional": self.nondimensional[key],
                        "method": self.methods[state],
                    }
                )
            return pd.DataFrame(rows).set_index("derivative")
        if kind == "control":
            return pd.DataFrame(self.control).T.rename_axis("parameter")
        raise InputError(f"kind must be 'modes', 'derivatives' or 'control', got {kind!r}")

    def to_pandas(self) -> Any:
        """The modes as a DataFrame (:meth:`table` ``"modes"``)."""
        return self.table("modes")

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready: modes, derivatives, A, eigenvalues, inertia, control, residuals."""
        return {
            "states": list(self.states),
            "lateral": {"states": list(self.lateral_states), "note": self.lateral_note},
            "modes": [_mode_row(m) for m in self.modes],
            "derivatives": dict(self.derivatives),
            "nondimensional": dict(self.nondimensional),
            "methods": dict(self.methods),
            "A": self.A.tolist(),
            "eigenvalues": [[float(v.real), float(v.imag)] for v in self.eigenvalues],
            "inertia": {
                "mass": self.inertia.mass,
                "moments": list(self.inertia.moments),
                "estimated": self.inertia.estimated,
            },
            "control": self.control,
            "controllable": self.controllable,
            "residuals": self.residuals.tolist(),
            "equilibrium": self.equilibrium,
            "reference": {
                "speed": self.reference.speed,
                "length": self.reference.length,
                "time": self.reference.time,
                "area": self.reference.area,
            },
            "wingbeat_period": self.wingbeat_period,
            "settings": {k: v for k, v in self.settings.items()},
        }

    def plot(self, path: Any = None) -> Any:
        """Eigenvalues in the complex plane (modes named) and the mode shapes.

        Parameters
        ----------
        path : path-like, optional
            Save the figure there (format from the suffix).

        Returns
        -------
        matplotlib Figure
        """
        from mothbem.dynamics.plots import plot_stability

        return plot_stability(self, path)

    def __repr__(self) -> str:
        head = "equilibrium" if self.equilibrium else "NOT an equilibrium"
        est = "estimated" if self.inertia.estimated else "given"
        lines = [
            f"Stability({head}, {'stable' if self.stable else 'unstable'}, "
            f"I_yy={self.inertia.I_yy:.4g} kg m^2 ({est}), controllable rank "
            f"{self.controllable}/{len(self.states)})"
        ]
        lines += ["  " + m.describe() for m in self.modes]
        return "\n".join(lines)


def _mode_row(m: Mode) -> dict[str, Any]:
    row: dict[str, Any] = {
        "mode": m.name,
        "kind": m.kind,
        "real_1_s": m.eigenvalue.real,
        "imag_1_s": m.eigenvalue.imag,
        "period_s": m.period,
        "period_wingbeats": m.in_wingbeats(m.period),
        "time_to_half_s": m.time_to_half,
        "time_to_half_wingbeats": m.in_wingbeats(m.time_to_half),
        "time_to_double_s": m.time_to_double,
        "time_to_double_wingbeats": m.in_wingbeats(m.time_to_double),
    }
    for s, v in m.shape.items():
        row[f"shape_{s}_abs"] = abs(v)
        row[f"shape_{s}_phase_deg"] = math.degrees(math.atan2(v.imag, v.real))
    return row


def _from_trim(trim: Any) -> tuple[Kinematics, dict[str, Any]]:
    """The best point of a TrimResult and its model settings (those its saved kinematics file
    carries: :meth:`TrimResult.kinematics_record`)."""
    record = trim.kinematics_record()
    kw: dict[str, Any] = {"k_L": record.k_L, "k_D": record.k_D}
    for key in ("aerodynamics", "options", "constants", "n_samples"):
        if getattr(record, key) is not None:
            kw[key] = getattr(record, key)
    kw |= {"body_drag": record.body_drag, "inertial": record.inertial}
    return record.kinematics, kw


_MODEL_KEYS = ("k_L", "k_D", "aerodynamics", "options", "constants", "body_drag", "inertial")


def _check_model(kw: Mapping[str, Any]) -> None:
    """The model arguments of a point, checked (InputError naming the one at fault)."""
    for key in ("k_L", "k_D"):
        finite_scalar(key, kw[key], positive=True)
    positive_int("n_samples", kw["n_samples"])
    for key, cls in (("aerodynamics", Aerodynamics), ("options", ModelOptions)):
        if kw[key] is not None and not isinstance(kw[key], cls):
            raise InputError(
                f"{key} must be a mothbem.{cls.__name__}, got {type(kw[key]).__name__}"
            )
    if kw["constants"] is not None and not isinstance(kw["constants"], Constants):
        raise InputError(
            f"constants must be a mothbem.Constants, got {type(kw['constants']).__name__}"
        )


def prepare_point(
    moth: Any, kinematics: Any, condition: Any, given: Mapping[str, Any]
) -> tuple[Kinematics, dict[str, Any]]:
    """The point and its model settings: the defaults, a TrimResult's, then those ``given``
    (None: not given), and the flight condition applied.

    Raises
    ------
    InputError
        Not a Moth; not a Kinematics, KinematicsRecord or TrimResult; a bad condition or model
        argument (named).
    """
    from mothbem.equilibrium.result import TrimResult
    from mothbem.model.record import KinematicsRecord

    if not isinstance(moth, Moth):
        raise InputError(f"moth must be a mothbem.Moth, got {type(moth).__name__}")
    kw: dict[str, Any] = {"k_L": 1.0, "k_D": 1.0, "n_samples": DEFAULT_N_SAMPLES}
    kw.update({"body_drag": True, "inertial": True})
    kw.update({"aerodynamics": None, "options": None, "constants": None})
    if isinstance(kinematics, TrimResult):
        kinematics, from_trim = _from_trim(kinematics)
        kw.update(from_trim)
    elif isinstance(kinematics, KinematicsRecord):  # a saved trim: what it ran with
        record, kinematics = kinematics, kinematics.kinematics
        kw.update({k: v for k, v in record.model.items() if k in kw and v is not None})
    if not isinstance(kinematics, Kinematics):
        raise InputError(
            "kinematics must be a mothbem.Kinematics, KinematicsRecord or TrimResult, got "
            f"{type(kinematics).__name__}"
        )
    keys = (*_MODEL_KEYS, "n_samples")
    kw.update({k: v for k, v in given.items() if k in keys and v is not None})
    _check_model(kw)
    if condition is not None:
        kinematics = kinematics.with_condition(check_condition(condition))
    return kinematics, kw


def stability(
    moth: Moth,
    kinematics: Kinematics | Any,
    *,
    condition: str | float | None = None,
    k_L: float | None = None,
    k_D: float | None = None,
    aerodynamics: Aerodynamics | None = None,
    options: ModelOptions | None = None,
    constants: Constants | None = None,
    n_samples: int | None = None,
    body_drag: bool | None = None,
    inertial: bool | None = None,
    tol: float = 0.01,
    warn: bool = True,
) -> Stability:
    """The linear flight dynamics of ``moth`` about a point (docs/dynamics.md).

    Parameters
    ----------
    moth : Moth
        Its ``body.inertia`` is used when given, else estimated (:func:`moth_inertia`).
    kinematics : Kinematics or TrimResult
        The point; a :class:`~mothbem.TrimResult` gives its best point with its ``k_L``,
        ``k_D``, model options, constants, coefficient set, samples and body-drag and inertial
        switches (any of them given here overrides it).
    condition : "recorded" or float, optional
        As for :func:`mothbem.trim` (default: the kinematics as given).
    k_L : float, optional
        Trim factor on lift (default 1, or the trim's).
    k_D : float, optional
        Trim factor on drag (default 1, or the trim's).
    aerodynamics : Aerodynamics, optional
        The coefficient set (default the SI's, or the trim's).
    options : ModelOptions, optional
        Model switches.
    constants : Constants, optional
        Air density, viscosity, g.
    n_samples : int, optional
        Samples per wingstroke (default :data:`~mothbem.DEFAULT_N_SAMPLES`).
    body_drag : bool, optional
        Count the body's drag (default True, or the trim's).
    inertial : bool, optional
        Count the wings' inertial force (default True, or the trim's).
    tol : float
        A residual above it makes the point not an equilibrium (as the trim's ``tol``).
    warn : bool
        Warn when the point is not an equilibrium (default True; a sweep says it once for
        all its cases, and every result says it in :attr:`Stability.equilibrium`).

    Returns
    -------
    Stability

    Warns
    -----
    NotEquilibriumWarning
        The point is not an equilibrium (its residuals are given), unless ``warn`` is False.

    Raises
    ------
    InputError
        Not a Moth, Kinematics or TrimResult; a bad condition; the model's own checks.
    """
    given: dict[str, Any] = {"k_L": k_L, "k_D": k_D, "aerodynamics": aerodynamics}
    given.update(options=options, constants=constants, n_samples=n_samples)
    given.update(body_drag=body_drag, inertial=inertial)
    tol = finite_scalar("tol", tol, positive=True)
    kinematics, kw = prepare_point(moth, kinematics, condition, given)
    d = body_derivatives(moth, kinematics, **kw)
    c = kw.get("constants") or Constants()
    inertia = moth_inertia(moth, kinematics, c)
    result = _assemble(moth, kinematics, d, inertia, c, tol, {**kw, "condition": condition})
    if warn and not result.equilibrium:
        warnings.warn(
            "stability: the point is not an equilibrium (residuals eps = "
            + ", ".join(f"{e:+.3g}" for e in result.residuals)
            + f", tol {tol}); the linearisation is still defined but the moth accelerates "
            "there: trim first (mb.trim, or stability(moth, trim_result))",
            NotEquilibriumWarning,
            stacklevel=2,
        )
    return result


def _assemble(
    moth: Moth,
    kinematics: Kinematics,
    d: BodyDerivatives,
    inertia: Inertia,
    c: Constants,
    tol: float,
    kw: Mapping[str, Any],
) -> Stability:
    """The Stability of a point's derivatives and inertia."""
    weight = moth.body.mass * c.g
    r2 = moth.wing.r2
    residuals = np.array(
        [d.force[0] / weight, d.force[2] / weight + 1.0, d.moment[1] / (weight * r2)]
    )
    equilibrium = bool(np.all(np.abs(residuals) <= tol))
    ref = Reference(
        speed=2.0 * kinematics.pp("phi") * kinematics.n * r2,
        length=moth.wing.mean_chord,
        time=moth.wing.mean_chord / (2.0 * kinematics.pp("phi") * kinematics.n * r2),
        area=2.0 * moth.wing.area,
        rho=c.rho,
    )
    dims: dict[str, float] = {}
    nondim: dict[str, float] = {}
    groups = [(_LETTERS, LONGITUDINAL)]
    if LATERAL[0] in d.states:
        groups.append((_LATERAL_LETTERS, LATERAL))
    for letters, states in groups:
        for letter, row in letters:
            for state in states:
                key = f"{letter}_{state}"
                dims[key] = float(d.jacobian[row, d.states.index(state)])
                nondim[key] = dims[key] * ref.state_scale(state) / ref.load_scale(letter)
    blocks = [system_matrix(d.jacobian, inertia.mass, inertia.I_yy)]
    if len(groups) == 2:
        lat = d.jacobian[:, [d.states.index(x) for x in LATERAL]]
        j = inertia.tensor(kinematics.mean("chi"))[np.ix_([0, 2], [0, 2])]
        blocks.append(lateral_matrix(lat, inertia.mass, j, kinematics.mean("u")))
    states = tuple(x for _, group in groups for x in group)
    a, values, vectors, modes = _decompose(blocks, groups, ref, kinematics.period)
    scales = np.array([ref.state_scale(x) for x in states])
    b = np.zeros((len(states), len(d.controls)))
    b[0] = d.control_jacobian[0] / inertia.mass
    b[1] = d.control_jacobian[2] / inertia.mass
    b[2] = d.control_jacobian[4] / inertia.I_yy
    control = {
        name: {
            "X": float(d.control_jacobian[0, j]),
            "Z": float(d.control_jacobian[2, j]),
            "M": float(d.control_jacobian[4, j]),
        }
        for j, name in enumerate(d.controls)
    }
    settings = {**d.settings, "condition": kw.get("condition"), "tol": tol}
    note = d.missing_reason or (
        "analysed: each wing in its own airflow (docs/dynamics.md section 4); the lateral "
        "rows of B are zero, as the controls are symmetric"
    )
    return Stability(
        states=states,
        lateral_states=LATERAL,
        lateral_note=note,
        derivatives=dims,
        nondimensional=nondim,
        methods=dict(d.methods),
        A=a,
        eigenvalues=values,
        eigenvectors=vectors,
        modes=modes,
        inertia=inertia,
        control=control,
        B=b,
        controllable=controllability_rank(a, b, scales),
        residuals=residuals,
        equilibrium=equilibrium,
        reference=ref,
        wingbeat_period=kinematics.period,
        settings=settings,
    )


def _decompose(
    blocks: list[Array], groups: list[Any], ref: Reference, period: float
) -> tuple[Array, NDArray[np.complex128], NDArray[np.complex128], tuple[Mode, ...]]:
    """The block-diagonal A, and its eigenvalues, eigenvectors and modes block by block (the
    blocks decouple exactly, so each mode lives in one)."""
    size = sum(x.shape[0] for x in blocks)
    a = np.zeros((size, size))
    vectors = np.zeros((size, size), dtype=complex)
    values: list[complex] = []
    modes: list[Mode] = []
    at = 0
    for block, (_, states) in zip(blocks, groups):
        k = block.shape[0]
        a[at : at + k, at : at + k] = block
        lam, vec = np.linalg.eig(block)
        vectors[at : at + k, at : at + k] = vec
        values.extend(complex(x) for x in lam)
        scales = np.array([ref.state_scale(x) for x in states])
        group = "lateral" if states == LATERAL else ""
        modes.extend(modes_of(lam, vec, states, scales, period, group))
        at += k
    return a, np.array(values), vectors, tuple(modes)


__all__ = ["Reference", "Stability", "stability"]
