"""Exact local sensitivities of the wingstroke means (docs/model.md section 11).

:func:`sensitivity` differentiates the residuals, the mean forces and moments and the powers
with respect to the trim unknowns and the aerodynamic coefficients at one point, by the
kernel's forward mode (dual numbers, :func:`mothbem.model.evaluation.mean_jacobian`) and, for
the coefficients, the kernel's per-term forces: no step size, no truncation error.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mothbem._util.optional import optional_import
from mothbem._util.renamed import renamed
from mothbem._util.validate import finite_scalar
from mothbem.conventions.constants import Constants
from mothbem.equilibrium.bounds import DEFAULT_FIXED, PARAMETERS, parameter_directions
from mothbem.exceptions import InputError
from mothbem.geometry.morphology import Moth
from mothbem.kinematics.series import VARIABLES, Kinematics
from mothbem.model.aerodynamics import Aerodynamics
from mothbem.model.evaluation import (
    ModelOptions,
    mean_jacobian,
    resolve,
    term_forces,
    warn_undefined_power,
)
from mothbem.model.motion import BODY_STATES, state_directions
from mothbem.model.record import KinematicsRecord

Array = NDArray[np.float64]

#: The default parameters: the trim's twelve default unknowns.
DEFAULT_WRT: tuple[str, ...] = tuple(p for p in PARAMETERS if p not in DEFAULT_FIXED)

#: The outputs that are NaN (value and row) where induced power is undefined (no sweep,
#: ``phi_pp = 0``, or a stroke plane at or past vertical): induced power needs the actuator
#: disc's swept area, profile power the induced speed, and the total sums them.
POWER_OUTPUTS_UNDEFINED: tuple[str, ...] = ("P_profile", "P_induced", "P_total")

#: The outputs, in the rows of :attr:`Sensitivity.jacobian`: the trim residuals
#: ``eps1 = F_x/(m g)``, ``eps2 = F_z/(m g) + 1``, ``eps3 = M_y/(m g r2)`` (aerodynamic forces
#: only), the mean aerodynamic force (N) and moment (N m) of both wings in the body frame about
#: the COM, the wings' mean inertial force and the body's mean drag (N), and the mean powers (W).
OUTPUTS: tuple[str, ...] = (
    "eps1",
    "eps2",
    "eps3",
    "F_x",
    "F_y",
    "F_z",
    "M_x",
    "M_y",
    "M_z",
    "F_inertial_x",
    "F_inertial_y",
    "F_inertial_z",
    "F_body_x",
    "F_body_y",
    "F_body_z",
    "P_inertial",
    "P_profile",
    "P_induced",
    "P_parasite",
    "P_total",
)


ZERO_TOLERANCE = 1e-12
"""An output below this times the largest output of its kind has no elasticity
(:attr:`Sensitivity.elasticities`)."""


@dataclass(frozen=True, repr=False)
class Sensitivity:
    """Exact first derivatives of the wingstroke means at one point.

    The arrays are read-only copies.

    Attributes
    ----------
    names : tuple of str
        The parameters (columns), with :attr:`point` their values (Hz, rad, 1, or for the
        body states m/s, rad/s, rad).
    outputs : tuple of str
        The outputs (rows, :data:`OUTPUTS`), with :attr:`values` their values.
    jacobian : ndarray, shape (len(outputs), len(names))
        ``d output / d parameter``, in the outputs' and parameters' units. Where induced power
        is undefined (``settings["power_defined"]`` False) the values and rows of
        :data:`POWER_OUTPUTS_UNDEFINED` are NaN; every other entry is defined.
    settings : dict
        What the derivatives were taken at: ``condition``, ``n_samples``, ``k_L``, ``k_D``,
        and ``power_defined``.
    """

    names: tuple[str, ...]
    point: Array
    outputs: tuple[str, ...]
    values: Array
    jacobian: Array
    settings: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("point", "values", "jacobian"):
            a = np.array(getattr(self, name), dtype=float)
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    @property
    def elasticities(self) -> Array:
        """``(d y / d p) (p / y)``: the relative change of each output per relative change of
        each parameter. NaN where the output or the parameter is 0 (e.g. a mean of 0 rad),
        where a relative change means nothing. An output counts as 0 when it is below
        :data:`ZERO_TOLERANCE` times the largest of its kind (the forces, the moments, the
        powers, the residuals): the wings' mean inertial force, zero over a periodic
        wingstroke, comes out as rounding noise of a sum (about 1e-18 N beside forces of 1e-2
        N), whose relative change is noise too.
        """
        p = self.point[None, :]
        values = np.asarray(self.values, dtype=float)
        kind = np.array([o.split("_")[0].rstrip("0123456789") for o in self.outputs])
        floor = np.zeros(values.shape)
        for k in set(kind.tolist()):
            of = kind == k
            finite = np.abs(values[of][np.isfinite(values[of])])
            floor[of] = ZERO_TOLERANCE * (finite.max() if finite.size else 0.0)
        y = values[:, None]
        nonzero = (np.abs(values) > floor)[:, None]
        ok = (p != 0.0) & (y != 0.0) & nonzero & np.isfinite(self.jacobian)
        out = np.full(self.jacobian.shape, np.nan)
        np.divide(self.jacobian * p, y, out=out, where=ok)
        return out

    def table(self, kind: str = "jacobian") -> Any:
        """The derivatives (``kind="jacobian"``) or :attr:`elasticities` as a pandas DataFrame,
        one row per output and one column per parameter.

        Raises
        ------
        InputError
            ``kind`` is not ``"jacobian"`` or ``"elasticity"``.
        MissingDependencyError
            pandas is not installed.
        """
        if kind not in ("jacobian", "elasticity"):
            raise InputError(f"kind must be 'jacobian' or 'elasticity', got {kind!r}")
        data = self.jacobian if kind == "jacobian" else self.elasticities
        pd = optional_import("pandas", "SensitivityResult.to_pandas")
        return pd.DataFrame(data, index=list(self.outputs), columns=list(self.names))

    def __getitem__(self, key: tuple[str, str]) -> float:
        """``s["F_z", "phi_pp"]``: one derivative.

        Raises
        ------
        KeyError
            An unknown output or parameter.
        """
        out, name = key
        if out not in self.outputs or name not in self.names:
            raise KeyError(f"{key!r}: outputs {list(self.outputs)}, parameters {list(self.names)}")
        return float(self.jacobian[self.outputs.index(out), self.names.index(name)])

    def __repr__(self) -> str:
        rows = ("eps1", "eps2", "eps3")
        head = ", ".join(
            f"{r}: " + " ".join(f"{v:+.3g}" for v in self.jacobian[self.outputs.index(r)])
            for r in rows
        )
        return (
            f"Sensitivity({len(self.outputs)} outputs x {len(self.names)} parameters "
            f"{list(self.names)}; {head})"
        )


@renamed(kin="kinematics")
def sensitivity(
    moth: Moth,
    kinematics: Kinematics | KinematicsRecord,
    *,
    wrt: Sequence[str] | None = None,
    k_L: float | None = None,
    k_D: float | None = None,
    condition: str | float = "recorded",
    options: ModelOptions | None = None,
    constants: Constants | None = None,
    aerodynamics: Aerodynamics | None = None,
    n_samples: int | None = None,
) -> Sensitivity:
    """Exact derivatives of the residuals, mean forces, moments and powers (docs/model.md 11).

    Forward-mode differentiation through the kernel (dual numbers): the derivatives of the
    model as evaluated (``n_samples`` phases, the same switches), exact to rounding. With
    respect to a trim unknown they are as :func:`mothbem.trim` moves it: a mean shifts its
    series, a p-p scales its harmonics, ``n`` scales every rate.

    Parameters
    ----------
    moth : Moth
        The moth.
    kinematics : Kinematics or KinematicsRecord
        Fourier kinematics: the point; a record also brings what it carries (``kin=`` before
        0.2, with a DeprecationWarning).
    wrt : sequence of str, optional
        The parameters: trim unknowns (:data:`mothbem.equilibrium.bounds.PARAMETERS`) and the
        coefficients of the set (:meth:`Aerodynamics.coefficients`: the linear ones, and
        ``"wagner.scale"`` when its Wagner delay is on) and the body's states
        (:data:`mothbem.model.motion.BODY_STATES`: ``"u"``, ``"v"``, ``"w"`` in m/s, ``"p"``,
        ``"q"``, ``"r"`` in rad/s, ``"chi"`` and ``"roll"`` in rad, each from the
        kinematics' own motion, where ``v``, ``p``, ``q``, ``r`` and ``roll`` are 0); default
        :data:`DEFAULT_WRT`, the trim's twelve default unknowns.
    k_L : float, optional
        Trim factor on lift at the point; default 1 (or a record's).
    k_D : float, optional
        Trim factor on drag at the point; default 1 (or a record's).
    condition : "recorded" or float
        As for :func:`mothbem.trim`: the kinematics' own u(t), w(t), or a forward speed, m/s.
    options : ModelOptions, optional
        As for :func:`mothbem.evaluate` (or a record's).
    constants : Constants, optional
        As for :func:`mothbem.evaluate` (or a record's).
    aerodynamics : Aerodynamics, optional
        As for :func:`mothbem.evaluate` (or a record's).
    n_samples : int, optional
        As for :func:`mothbem.evaluate` (or a record's).

    Returns
    -------
    Sensitivity
        Where induced power is undefined (no sweep, ``phi_pp = 0``, or a stroke plane at or
        past vertical) the values and rows of :data:`POWER_OUTPUTS_UNDEFINED` are NaN, with an
        :class:`~mothbem.exceptions.UndefinedPowerWarning`, as :func:`mothbem.evaluate` reports
        them; the forces, moments, residuals and other powers and their rows are defined.

    Raises
    ------
    InputError
        Not a Moth or Kinematics; an unknown or repeated name in ``wrt`` (the message lists the
        known ones); a p-p of a constant series; a bad condition or model input.
    """
    kin, m, _ = resolve(
        kinematics,
        k_L=k_L,
        k_D=k_D,
        options=options,
        constants=constants,
        aerodynamics=aerodynamics,
        n_samples=n_samples,
    )  # fmt: skip  (a KinematicsRecord brings what it carries)
    k_L, k_D, n_samples = m["k_L"], m["k_D"], m["n_samples"]
    options, constants, aerodynamics = m["options"], m["constants"], m["aerodynamics"]
    if not isinstance(kin, Kinematics):
        raise InputError(f"kinematics must be a mothbem.Kinematics, got {type(kin).__name__}")
    k_L, k_D = (finite_scalar(k, v, positive=True) for k, v in (("k_L", k_L), ("k_D", k_D)))
    aero = aerodynamics or Aerodynamics.manduca()
    names = _names(wrt, aero)
    kin = kin.with_condition(condition)
    trim_names = [n for n in names if n in PARAMETERS]
    body_names = [n for n in names if n in BODY_STATES]
    coef_names = [n for n in names if n not in PARAMETERS and n not in BODY_STATES]
    table = np.array(kin.as_array(), dtype=float)
    pp = np.array([kin.pp(v) for v in VARIABLES[:5]])
    kw: dict[str, Any] = {
        "n_samples": n_samples,
        "options": options,
        "constants": constants,
        "aerodynamics": aerodynamics,
    }
    # (one direction at least: the pass also gives the values)
    directions = parameter_directions(table, pp, trim_names or ["k_L"])
    if body_names:
        directions = _joined(directions, len(trim_names), state_directions(body_names))
    jac = mean_jacobian(moth, table, kin.n, kin.beta_r, directions, k_L=k_L, k_D=k_D, **kw)
    d_means = np.asarray(jac["jacobian"])[:, : len(trim_names) + len(body_names)]
    if coef_names:
        cols = _coefficient_columns(moth, kin, coef_names, aero, k_L, k_D, kw)
        d_means = np.hstack([d_means, cols])
    order = [(trim_names + body_names + coef_names).index(n) for n in names]
    c = constants or Constants()
    weight = moth.body.mass * c.g
    values, rows = _with_residuals(np.asarray(jac["values"]), d_means[:, order], weight, moth)
    defined = bool(np.isfinite(values[OUTPUTS.index("P_induced")]))
    warn_undefined_power(defined, "sensitivity")
    point = np.array([_value(n, kin, k_L, k_D, aero) for n in names])
    settings = {
        "condition": condition,
        "n_samples": n_samples,
        "k_L": k_L,
        "k_D": k_D,
        "power_defined": defined,
    }
    return Sensitivity(tuple(names), point, OUTPUTS, values, rows, settings)


def _names(wrt: Sequence[str] | None, aero: Aerodynamics) -> list[str]:
    """The parameters, checked: known, not repeated."""
    if wrt is None:
        return list(DEFAULT_WRT)
    if isinstance(wrt, str):
        wrt = [wrt]
    if not isinstance(wrt, Sequence) or not all(isinstance(n, str) for n in wrt):
        raise InputError(f"wrt must be a sequence of parameter names (str), got {wrt!r}")
    names = list(wrt)
    known = list(PARAMETERS) + list(BODY_STATES) + list(aero.coefficients())
    unknown = [n for n in names if n not in known]
    if unknown:
        hint = ""
        if "wagner.scale" in unknown:
            hint = (
                " ('wagner.scale' needs the Wagner delay on: "
                "aerodynamics=Aerodynamics(wagner=True))"
            )
        raise InputError(f"wrt: unknown parameter(s) {unknown}{hint}; known: {known}")
    if len(set(names)) != len(names) or not names:
        raise InputError(f"wrt must name each parameter once (and at least one), got {names}")
    return names


def _coefficient_columns(
    moth: Moth,
    kin: Kinematics,
    names: list[str],
    aero: Aerodynamics,
    k_L: float,
    k_D: float,
    kw: dict[str, Any],
) -> Array:
    """(17, K) derivatives of the kernel's outputs in the coefficients: the term forces' and
    moments' means; nothing else depends on them.

    The model is linear in each linear coefficient, so its column is its term's mean. The
    Wagner factor ``W_i`` of sample ``i`` multiplies every lift term of that sample, so
    ``d F / d scale = mean_i(sum_{k lift} v_k F_ki (d ln W_i / d scale))``, the derivative
    the calibration uses.
    """
    terms = [n for n in names if n != "wagner.scale"]
    lift = [n for n in aero.coefficients() if n.startswith("C_L.")]
    if "wagner.scale" in names:
        terms += [n for n in lift if n not in terms]
    tf = term_forces(moth, kin, terms=terms, k_L=k_L, k_D=k_D, **kw)
    force, moment = np.asarray(tf.force), np.asarray(tf.moment)
    if "wagner.scale" in names:
        v = np.array([aero.coefficients()[n] for n in lift])
        slope = np.asarray(tf.wagner_dscale)[None, :, None] * v[:, None, None]
        idx = [terms.index(n) for n in lift]
        force = np.concatenate([force, (force[idx] * slope).sum(axis=0)[None]])
        moment = np.concatenate([moment, (moment[idx] * slope).sum(axis=0)[None]])
        terms.append("wagner.scale")
    pick = [terms.index(n) for n in names]
    out = np.zeros((17, len(names)))
    out[0:3] = force[pick].mean(axis=1).T
    out[3:6] = moment[pick].mean(axis=1).T
    return out


def _with_residuals(values: Array, d: Array, weight: float, moth: Moth) -> tuple[Array, Array]:
    """The kernel's 17 outputs and their rows with the three residuals put first."""
    r2 = moth.wing.r2
    scale = np.array([1.0 / weight, 1.0 / weight, 1.0 / (weight * r2)])
    res_v = np.array([values[0], values[2], values[4]]) * scale + np.array([0.0, 1.0, 0.0])
    res_d = d[[0, 2, 4]] * scale[:, None]
    return np.concatenate([res_v, values]), np.vstack([res_d, d])


def _joined(trim: dict[str, Any], k: int, body: dict[str, Array]) -> dict[str, Array]:
    """The first ``k`` trim directions (no body motion) followed by the body states'."""
    out = {key: np.concatenate([np.asarray(trim[key])[:k], body[key]]) for key in trim}
    out["dbody"] = np.concatenate([np.zeros((k, body["dbody"].shape[1])), body["dbody"]])
    return out


def _value(name: str, kin: Kinematics, k_L: float, k_D: float, aero: Aerodynamics) -> float:
    if name in BODY_STATES:
        return kin.mean(name) if name in ("u", "w", "chi") else 0.0
    if name in ("k_L", "k_D"):
        return k_L if name == "k_L" else k_D
    if name in ("n", "beta_r"):
        return float(getattr(kin, name))
    if name in PARAMETERS:
        var, kind = name.rsplit("_", 1)
        return kin.mean(var) if kind == "mean" else kin.pp(var)
    return float(aero.coefficients()[name])


__all__ = ["DEFAULT_WRT", "OUTPUTS", "POWER_OUTPUTS_UNDEFINED", "Sensitivity", "sensitivity"]
