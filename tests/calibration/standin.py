"""A stand-in term-force provider and coefficient set with the interface of
``mothbem.term_forces`` and ``mothbem.Aerodynamics``, for testing the calibration's linear
algebra independently of the kernel.

Each term is a simple two-dimensional blade element at r2 (airflow ``(phi' r2 + u, w)``, lift
across it, drag along it, rotational and added-mass terms normal to the chord): not the model,
but terms with the same kinds of time course, linear in their coefficients.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

import mothbem as mb

VALUES = {
    "C_L.sin_cos": 1.552,
    "C_L.sin2_cos": 1.725,
    "C_L.sin3": 0.0,
    "C_L.one": 0.0,
    "C_D.sin_cos": 0.0596,
    "C_D.sin3": 3.598,
    "C_D.one": 0.0,
    "C_R": 1.0,
    "added_mass.translational": 1.0,
    "added_mass.pitch": 1.0,
    "rotational_drag": 0.0,
}


@dataclass(frozen=True)
class FakeAerodynamics:
    values: dict = field(default_factory=lambda: dict(VALUES))

    @classmethod
    def manduca(cls) -> FakeAerodynamics:
        return cls()

    def coefficients(self) -> dict:
        return dict(self.values)

    def with_coefficients(self, mapping) -> FakeAerodynamics:
        unknown = set(mapping) - set(self.values)
        if unknown:
            raise mb.InputError(f"unknown coefficients {sorted(unknown)}")
        return FakeAerodynamics({**self.values, **{k: float(v) for k, v in mapping.items()}})


def _basis(name: str, a: np.ndarray) -> np.ndarray:
    s, c = np.sin(a), np.cos(a)
    return {
        "sin_cos": s * c,
        "sin2_cos": s * s * c,
        "sin3": s**3,
        "one": np.ones_like(a),
    }[name]


def fake_terms(
    moth,
    kinematics,
    *,
    aerodynamics=None,
    terms=None,
    n_samples=128,
    options=None,
    constants=None,
    k_L=1.0,
    k_D=1.0,
):
    """TermForces-like: names, t (N,), force and moment (n_terms, N, 3), both wings."""
    if isinstance(kinematics, mb.Kinematics):
        kin = kinematics.sample(n_samples)
    else:
        kin = kinematics
    names = list(VALUES) if terms is None else list(terms)
    for n in names:
        if n not in VALUES:
            raise mb.InputError(f"terms: unknown term {n!r}")
    rho = 1.184
    r2, c = moth.wing.r2, moth.wing.mean_chord
    area = moth.wing.area
    dphi, ddphi = kin("phi", 1), kin("phi", 2)
    alpha, dal, ddal = kin("alpha", 0), kin("alpha", 1), kin("alpha", 2)
    vx, vz = dphi * r2 + kin("u"), kin("w") + 0.3 * r2 * kin("theta", 1)
    speed = np.hypot(vx, vz) + 1e-12
    q = 0.5 * rho * area * speed**2
    ae = np.mod(alpha - np.arctan2(vz, vx), np.pi)
    ar = np.where(ae > np.pi / 2, np.pi - ae, ae)
    vhat = np.stack([vx, vz]) / speed
    lhat = np.stack([-vz, vx]) / speed * np.where(ae > np.pi / 2, -1.0, 1.0)
    nhat = np.stack([np.sin(alpha), np.cos(alpha)])
    chord = np.stack([np.cos(alpha), -np.sin(alpha)])
    hinge = np.array(moth.body.hinge)[:, None]
    out_f, out_m = [], []
    for n in names:
        head, _, tail = n.partition(".")
        if head == "C_L":
            f2, arm = q * _basis(tail, ar) * lhat, hinge + 0.25 * c * chord
        elif head == "C_D":
            f2, arm = q * _basis(tail, ar) * vhat, hinge + 0.25 * c * chord
        elif n == "C_R":
            f2, arm = rho * speed * c * area * dal * nhat, hinge
        elif n == "added_mass.translational":
            f2, arm = rho * r2 * c * area * ddphi * np.sin(alpha) * nhat, hinge
        elif n == "added_mass.pitch":
            f2, arm = 0.1 * rho * c * c * area * ddal * nhat, hinge - 0.1 * c * chord
        else:  # rotational drag: quadratic in the pitch rate
            f2, arm = 1.0 * rho * c**3 * area * np.abs(dal) * dal * nhat, hinge
        f = np.zeros((kin.n_samples, 3))
        f[:, 0], f[:, 2] = 2 * f2[0], 2 * f2[1]
        m = np.zeros((kin.n_samples, 3))
        m[:, 1] = 2 * (arm[1] * f2[0] - arm[0] * f2[1])
        out_f.append(f)
        out_m.append(m)
    return SimpleNamespace(
        names=tuple(names), t=kin.t, force=np.stack(out_f), moment=np.stack(out_m)
    )


def varied_kinematics(n: int, seed: int = 0) -> list:
    """``n`` wingstrokes around the example kinematics, each parameter's mean and amplitude
    changed by up to ~15 %."""
    base = mb.example_kinematics()
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        k = base
        for v in ("phi", "alpha", "chi", "beta"):
            k = k.with_mean_pp(
                v,
                mean=k.mean(v) * (1 + 0.1 * rng.standard_normal()),
                pp=k.pp(v) * (1 + 0.15 * rng.standard_normal()),
            )
        k = k.with_forward_speed(k.mean("u") * (1 + 0.3 * rng.standard_normal()))
        out.append(k.replace(n=k.n * (1 + 0.05 * rng.standard_normal()), name=f"ws{i}"))
    return out
