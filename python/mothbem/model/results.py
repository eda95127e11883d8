"""Result types of an evaluation: plain data, both wings, body-attached frame (x fwd, z down)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mothbem._util.optional import optional_import
from mothbem._util.renamed import deprecated
from mothbem.exceptions import InputError

Array = NDArray[np.float64]


COMPONENTS: tuple[str, ...] = ("translational", "rotational", "added_mass")


@dataclass(frozen=True)
class Component:
    """One aerodynamic force component (translational, rotational or added mass).

    Attributes
    ----------
    force : ndarray, shape (N, 3)
        Both wings, body frame; N and N m about the COM.
    moment : ndarray, shape (N, 3)
        Both wings, body frame; N and N m about the COM.
    force_mean : ndarray, shape (3,)
        Wingstroke means.
    moment_mean : ndarray, shape (3,)
        Wingstroke means.
    """

    force: Array
    moment: Array
    force_mean: Array
    moment_mean: Array


@dataclass(frozen=True)
class Power:
    """Aerodynamic and inertial power of both wings, wingstroke means (docs/model.md sections 6-7).

    Attributes
    ----------
    profile : float
        Profile power [33], W; NaN where the induced speed is undefined (``induced_defined``
        False: no sweep, or a stroke plane at or past vertical; an
        :class:`UndefinedPowerWarning` is issued then).
    induced : float
        Induced power [37], W; NaN where the induced speed is undefined.
    parasite : float
        Parasite power of the body [41], W.
    total : float
        Total aerodynamic power, W; NaN where the induced speed is undefined.
    mean_abs_inertial : float
        Wingstroke mean of |P_inr|, W (Table S5 reports it per total mass).
    mass : float
        The total mass m_t the per-kg figures divide by, kg.
    induced_speed : float
        V_ind [38] and the Rankine-Froude hover estimate V_ind0 [39], m/s.
    induced_speed_hover : float
        V_ind [38] and the Rankine-Froude hover estimate V_ind0 [39], m/s.
    reynolds : float
        Re = rho c_bar V_bar / mu [36] and C_D,pro = 7/sqrt(Re) [34].
    cd_profile : float
        Re = rho c_bar V_bar / mu [36] and C_D,pro = 7/sqrt(Re) [34].
    profile_lift : float
        Wingstroke-mean upward component of the profile-drag force, N (F_up in [37]).
    """

    profile: float
    induced: float
    parasite: float
    total: float
    mean_abs_inertial: float
    mass: float
    induced_defined: bool
    induced_speed: float
    induced_speed_hover: float
    reynolds: float
    cd_profile: float
    profile_lift: float

    @property
    def per_kg(self) -> dict[str, float]:
        """Each power divided by the total mass m_t, W/kg."""
        return {
            k: getattr(self, k) / self.mass
            for k in ("profile", "induced", "parasite", "total", "mean_abs_inertial")
        }

    def as_dict(self) -> dict[str, float]:
        """Powers in W and W/kg, for tables and JSON."""
        out = {
            k: getattr(self, k)
            for k in ("profile", "induced", "parasite", "total", "mean_abs_inertial")
        }
        out.update({f"{k}_per_kg": v for k, v in self.per_kg.items()})
        return out

    def __repr__(self) -> str:
        def f(x: float) -> str:
            return "undefined" if not np.isfinite(x) else f"{x * 1e3:.4g} mW"

        return (
            f"Power(profile={f(self.profile)}, induced={f(self.induced)}, "
            f"parasite={f(self.parasite)}, total={f(self.total)}, "
            f"mean|inertial|={f(self.mean_abs_inertial)})"
        )


@dataclass(frozen=True)
class EvaluationResult:
    """Forces, moments and power of both wings over one wingstroke.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Sample times over one period, s.
    force : ndarray, shape (N, 3)
        Total aerodynamic force (N) and moment about the COM (N m), body frame.
    moment : ndarray, shape (N, 3)
        Total aerodynamic force (N) and moment about the COM (N m), body frame.
    force_mean : ndarray, shape (3,)
        Their wingstroke means.
    moment_mean : ndarray, shape (3,)
        Their wingstroke means.
    components : dict of str to Component
        ``"translational"``, ``"rotational"``, ``"added_mass"``.
    inertial_force : ndarray, shape (N, 3)
        Force of the wings' inertia on the body, N (mean zero over a period).
    inertial_power : ndarray, shape (N,)
        Power the flight motor supplies to the wings' motion, W (mean zero over a period).
    mean_abs_inertial_power : float
        Wingstroke mean of |inertial_power|, W.
    profile_power : ndarray, shape (N,), or None
        Time series of the profile and parasite powers, W; None when evaluated with
        ``with_power=False``.
    parasite_power : ndarray, shape (N,), or None
        Time series of the profile and parasite powers, W; None when evaluated with
        ``with_power=False``.
    power : Power or None
        Wingstroke-mean powers; None when evaluated with ``with_power=False`` (``powers``, which
        raised instead, is a deprecated alias).
    alpha_e_r2 : ndarray, shape (N,)
        Angle of attack (rad) and airflow speed (m/s) at r = r2.
    speed_r2 : ndarray, shape (N,)
        Angle of attack (rad) and airflow speed (m/s) at r = r2.
    chi_e : ndarray, shape (N,)
        Body angle of attack, rad.
    body_drag : ndarray, shape (N, 3)
        Parasite drag force on the body, ``-1/2 rho C_D,b S_b |V_b| V_b`` at the COM, N (not in
        ``force``, which is the wings' aerodynamic force).
    weight : float
        m_t g, N; ``residuals`` are relative to it. NaN for a wing evaluated alone (no body),
        whose inertial force and power and body drag are NaN too.
    r2 : float
        The wing's radius of the second moment of area, m.
    """

    t: Array
    force: Array
    moment: Array
    force_mean: Array
    moment_mean: Array
    components: dict[str, Component]
    inertial_force: Array
    inertial_power: Array
    mean_abs_inertial_power: float
    profile_power: Array | None
    parasite_power: Array | None
    power: Power | None
    alpha_e_r2: Array
    speed_r2: Array
    chi_e: Array
    body_drag: Array
    weight: float
    r2: float
    k_L: float = 1.0
    k_D: float = 1.0
    meta: dict = field(default_factory=dict, compare=False)

    @property
    def n_samples(self) -> int:
        """Number of samples N."""
        return int(self.t.shape[0])

    @property
    def has_body(self) -> bool:
        """Whether the evaluation had a body (False for a wing evaluated alone)."""
        return bool(np.isfinite(self.weight))

    @property
    def powers(self) -> Power:
        """Deprecated (one name for one thing: use :attr:`power`, None when evaluated with
        ``with_power=False``).

        Raises
        ------
        InputError
            The evaluation was made without its powers.
        """
        deprecated("EvaluationResult.powers", "EvaluationResult.power", "EvaluationResult")
        if self.power is None:
            raise InputError("this evaluation was made with with_power=False: it has no power")
        return self.power

    @property
    def residuals(self) -> Array:
        """``(eps1, eps2, eps3) = (F_x/(m g), F_z/(m g) + 1, M_y/(m g r2))`` (docs/model.md,
        section 9).

        Raises
        ------
        InputError
            For a wing evaluated alone: the residuals need the body's weight.
        """
        if not self.has_body:
            from mothbem.exceptions import InputError

            raise InputError(
                "residuals need a body (its weight m g): this wing was evaluated alone; "
                "evaluate a Moth"
            )
        return residuals(self.force_mean, self.moment_mean, self.weight, self.r2)

    def to_pandas(self) -> Any:
        """The time series as a DataFrame indexed by ``t_s``: both wings' force (N) and moment
        about the COM (N m) in the body frame, each component's F_x, F_z and M_y, the inertial
        force and power, and the profile and parasite power (W) when computed.

        Raises
        ------
        ImportError
            pandas is not installed.
        """
        pd = _pandas()
        cols: dict[str, Array] = {}
        for i, ax in enumerate("xyz"):
            cols[f"F{ax}_N"] = self.force[:, i]
        for i, ax in enumerate("xyz"):
            cols[f"M{ax}_Nm"] = self.moment[:, i]
        for name, comp in self.components.items():
            cols[f"Fx_{name}_N"] = comp.force[:, 0]
            cols[f"Fz_{name}_N"] = comp.force[:, 2]
            cols[f"My_{name}_Nm"] = comp.moment[:, 1]
        cols["Fx_inertial_N"] = self.inertial_force[:, 0]
        cols["Fz_inertial_N"] = self.inertial_force[:, 2]
        cols["P_inertial_W"] = self.inertial_power
        if self.profile_power is not None:
            cols["P_profile_W"] = self.profile_power
        if self.parasite_power is not None:
            cols["P_parasite_W"] = self.parasite_power
        return pd.DataFrame(cols, index=pd.Index(self.t, name="t_s"))

    def __repr__(self) -> str:
        if not self.has_body:
            f = self.force_mean
            return (
                f"EvaluationResult(N={self.n_samples}, wing alone, force_mean=({f[0]:+.4g}, "
                f"{f[1]:+.4g}, {f[2]:+.4g}) N)"
            )
        f = self.force_mean / self.weight
        e = self.residuals
        return (
            f"EvaluationResult(N={self.n_samples}, force_mean/mg=({f[0]:+.4f}, {f[1]:+.4f}, "
            f"{f[2]:+.4f}), My/(mg r2)={e[2]:+.4f}, {self.power!r})"
        )


def _pandas() -> Any:
    """pandas, an optional dependency (``pip install "mothbem[pandas]"``)."""
    return optional_import("pandas", "to_pandas()")


def residuals(force_mean: Array, moment_mean: Array, weight: float, r2: float) -> Array:
    """Trim residuals (docs/model.md, section 9) from mean force(s) and moment(s), (..., 3)."""
    f = np.asarray(force_mean, dtype=float)
    m = np.asarray(moment_mean, dtype=float)
    out = np.empty(f.shape if f.shape == m.shape else np.broadcast_shapes(f.shape, m.shape))
    np.divide(f[..., 0], weight, out=out[..., 0])
    np.divide(f[..., 2], weight, out=out[..., 1])
    out[..., 1] += 1.0
    np.divide(m[..., 1], weight * r2, out=out[..., 2])
    return out


@dataclass(frozen=True)
class BatchMeans:
    """Wingstroke means of a batch of B evaluations of one moth.

    Attributes
    ----------
    force_mean : ndarray, shape (B, 3)
        Mean aerodynamic force (N) and moment (N m), both wings, body frame.
    moment_mean : ndarray, shape (B, 3)
        Mean aerodynamic force (N) and moment (N m), both wings, body frame.
    power : dict of str to ndarray (B,), or None
        ``profile``, ``induced``, ``parasite``, ``total`` and ``mean_abs_inertial`` (W) when
        asked for (``with_power=True``); NaN where undefined, with a warning.
    residuals : ndarray, shape (B, 3)
        Trim residuals (eps1, eps2, eps3), aerodynamic forces only.
    inertial_force_mean : ndarray, shape (B, 3)
        Mean inertial force of the wings (zero to round-off) and mean parasite drag on the
        body, N, for residuals that include them.
    body_drag_mean : ndarray, shape (B, 3)
        Mean inertial force of the wings (zero to round-off) and mean parasite drag on the
        body, N, for residuals that include them.
    """

    force_mean: Array
    moment_mean: Array
    residuals: Array
    inertial_force_mean: Array
    body_drag_mean: Array
    power: dict[str, Array] | None = None

    def __len__(self) -> int:
        return int(self.force_mean.shape[0])

    def __array__(self, dtype=None, copy=None) -> Array:
        """(B, 6): mean force then mean moment."""
        out = np.hstack([self.force_mean, self.moment_mean])
        return out if dtype is None else out.astype(dtype)

    def to_pandas(self) -> Any:
        """One row per batch item: mean force (N) and moment (N m), the residuals eps1..eps3,
        the mean inertial force and body drag, and the powers (W) when computed.

        Raises
        ------
        ImportError
            pandas is not installed.
        """
        pd = _pandas()
        cols: dict[str, Array] = {}
        for i, ax in enumerate("xyz"):
            cols[f"F{ax}_mean_N"] = self.force_mean[:, i]
        for i, ax in enumerate("xyz"):
            cols[f"M{ax}_mean_Nm"] = self.moment_mean[:, i]
        for i in range(3):
            cols[f"eps{i + 1}"] = self.residuals[:, i]
        cols["Fx_inertial_mean_N"] = self.inertial_force_mean[:, 0]
        cols["Fz_inertial_mean_N"] = self.inertial_force_mean[:, 2]
        cols["Fx_body_drag_mean_N"] = self.body_drag_mean[:, 0]
        cols["Fz_body_drag_mean_N"] = self.body_drag_mean[:, 2]
        for k, v in (self.power or {}).items():
            cols[f"P_{k}_W"] = v
        return pd.DataFrame(cols)

    def __repr__(self) -> str:
        cost = (self.residuals**2).sum(axis=1)
        return f"BatchMeans(B={len(self)}, min cost={cost.min():.3g}, max cost={cost.max():.3g})"


@dataclass(frozen=True, repr=False)
class KernelMeans:
    """The kernel's wingstroke means of a batch of B parameter sets, as
    :meth:`~mothbem.model.prepared.PreparedModel.means` returns them (no residuals: the caller
    knows which forces it balances).

    Attributes
    ----------
    force_mean : ndarray, shape (B, 3)
        Mean aerodynamic force of both wings, body frame, N.
    moment_mean : ndarray, shape (B, 3)
        Mean aerodynamic moment about the COM, body frame, N m.
    inertial_force_mean : ndarray, shape (B, 3)
        Mean inertial force of the wings (zero to round-off), N.
    body_drag_mean : ndarray, shape (B, 3)
        Mean parasite drag on the body, N.
    profile_power : ndarray, shape (B,)
        Profile power [33], W; NaN without ``with_power`` or where the induced speed is
        undefined.
    induced_power : ndarray, shape (B,)
        Induced power [37], W; NaN as ``profile_power``.
    parasite_power : ndarray, shape (B,)
        Parasite power of the body [41], W.
    total_power : ndarray, shape (B,)
        Total aerodynamic power, W; NaN as ``profile_power``.
    mean_abs_inertial_power : ndarray, shape (B,)
        Wingstroke mean of |P_inr|, W.
    induced_defined : ndarray of bool, shape (B,)
        Whether the induced speed is defined (a sweep, and a stroke plane short of vertical).
    """

    force_mean: Array
    moment_mean: Array
    inertial_force_mean: Array
    body_drag_mean: Array
    profile_power: Array
    induced_power: Array
    parasite_power: Array
    total_power: Array
    mean_abs_inertial_power: Array
    induced_defined: NDArray[np.bool_]

    def __len__(self) -> int:
        return int(self.force_mean.shape[0])

    def __repr__(self) -> str:
        powers = "with powers" if np.isfinite(self.total_power).any() else "forces only"
        return f"KernelMeans({len(self)} items, {powers})"


@dataclass(frozen=True)
class StripForces:
    """Per-strip forces of the right wing over one wingstroke, body frame (docs/model.md section 4).

    The left wing's are their mirror images in the sagittal plane (y negated); summing a
    component over the strips and doubling its x and z gives the both-wing component of
    :class:`EvaluationResult`.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Sample times, s.
    r : ndarray, shape (S,)
        Strip radii, m.
    lift : ndarray, shape (N, S, 3)
        Translational lift (perpendicular to the strip's airflow) and drag (along it), N.
    drag : ndarray, shape (N, S, 3)
        Translational lift (perpendicular to the strip's airflow) and drag (along it), N.
    rotational : ndarray, shape (N, S, 3)
        Rotational [13] and added-mass [15] forces, N.
    added_mass : ndarray, shape (N, S, 3)
        Rotational [13] and added-mass [15] forces, N.
    alpha_e : ndarray, shape (N, S)
        Angle of attack of each strip, rad.
    """

    t: Array
    r: Array
    lift: Array
    drag: Array
    rotational: Array
    added_mass: Array
    alpha_e: Array

    @property
    def translational(self) -> Array:
        """Lift plus drag, (N, S, 3) N."""
        return self.lift + self.drag

    def __repr__(self) -> str:
        return f"StripForces(N={self.t.shape[0]}, strips={self.r.shape[0]}, right wing, body frame)"


@dataclass(frozen=True)
class TermForces:
    """The aerodynamic force and moment split by linear coefficient (docs/model.md section 4.8).

    Term ``k`` is the force (moment) of both wings, body frame, about the COM, with coefficient
    ``names[k]`` at 1 and every other at 0, the trim factors and (when on) the Wagner factor
    applied. The model is linear in every one of them, so the force of the coefficient values
    ``v`` is ``sum_k v_k force[k]`` (:meth:`combine`): for the set's own values
    (``values``) it is ``evaluate(...).force``, to rounding. Nonlinear coefficients (the Wagner
    scale) are not terms.

    Attributes
    ----------
    names : tuple of str
        Flat coefficient names (:meth:`mothbem.Aerodynamics.coefficients`).
    t : ndarray, shape (N,)
        Sample times, s.
    force : ndarray, shape (n_terms, N, 3)
        Term forces (N) and moments (N m).
    moment : ndarray, shape (n_terms, N, 3)
        Term forces (N) and moments (N m).
    values : ndarray, shape (n_terms,)
        The coefficient values of the set the terms were computed for.
    aerodynamics : Aerodynamics
        That set.
    wagner_dscale : ndarray, shape (N,) or None
        With the Wagner delay on, ``d ln W_i / d scale`` of each sample's Wagner factor (it
        multiplies every lift term ``"C_L.*"`` of that sample): the exact derivative of the lift
        terms in the nonlinear coefficient ``"wagner.scale"``; zeros when the delay is off.
    """

    names: tuple[str, ...]
    t: Array
    force: Array
    moment: Array
    values: Array
    aerodynamics: Any = None
    wagner_dscale: Array | None = None

    @property
    def force_mean(self) -> Array:
        """Wingstroke means of the term forces, (n_terms, 3) N."""
        return self.force.mean(axis=1)

    @property
    def moment_mean(self) -> Array:
        """Wingstroke means of the term moments, (n_terms, 3) N m."""
        return self.moment.mean(axis=1)

    def combine(self, values: Any = None) -> tuple[Array, Array]:
        """Force and moment ``sum_k values_k term_k``, each (N, 3); default the set's values.

        ``values`` is an array of ``len(names)`` values or a mapping of names to values (names
        not given keep the set's value).

        Raises
        ------
        InputError
            If a name is not a term or the array has the wrong length.
        """
        from mothbem.exceptions import InputError

        if values is None:
            v = self.values
        elif isinstance(values, dict):
            unknown = sorted(set(values) - set(self.names))
            if unknown:
                raise InputError(f"values has unknown term(s) {unknown}; terms: {list(self.names)}")
            v = np.array([values.get(k, x) for k, x in zip(self.names, self.values, strict=True)])
        else:
            v = np.asarray(values, dtype=float)
            if v.shape != (len(self.names),):
                raise InputError(f"values must have shape ({len(self.names)},), got {v.shape}")
        return np.tensordot(v, self.force, axes=1), np.tensordot(v, self.moment, axes=1)

    def __repr__(self) -> str:
        return f"TermForces({len(self.names)} terms, N={self.t.shape[0]}, both wings, body frame)"


__all__ = [
    "KernelMeans",
    "COMPONENTS",
    "Component",
    "Power",
    "EvaluationResult",
    "residuals",
    "BatchMeans",
    "StripForces",
    "TermForces",
]
