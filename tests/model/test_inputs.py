"""Bad input is refused before any work, with a ValueError that names the parameter."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mothbem as mb
from mothbem import _core
from tests.model.helpers import kernel_model


def good_kin(**over) -> mb.Kinematics:
    coeffs = {v: 0.0 for v in mb.VARIABLES}
    coeffs.update(alpha=1.2, phi=[0.3, 1.0, 0, 0, 0, 0, 0], u=1.0)
    coeffs.update(over)
    return mb.Kinematics(n=25.0, beta_r=0.0, coeffs=coeffs)


def good_moth() -> mb.Moth:
    return mb.Moth(
        wing=mb.Wing.rectangle(0.05, 0.02, n_strips=10),
        body=mb.Body(mass=1e-3, wing_mass=2e-5, length=0.04),
    )


R = (np.arange(4) + 0.5) * 0.01


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(r=R, c=[0.01, np.nan, 0.01, 0.01], e=[0.0] * 4), r"c must be finite; entry 1 is nan"),
        (dict(r=R, c=[0.01, -0.01, 0.01, 0.01], e=[0.0] * 4), r"c must be >= 0; entry 1"),
        (dict(r=R, c=[0.01] * 3, e=[0.0] * 4), r"c has 3 strips but r has 4"),
        (dict(r=R, c=[0.0] * 4, e=[0.0] * 4), r"wing area is zero"),
        (dict(r=R, c=[0.01] * 4, e=[0.0, np.inf, 0, 0]), r"e must be finite"),
        (dict(r=[0.01, 0.02, 0.04], c=[0.01] * 3, e=[0.0] * 3), r"not equally spaced"),
        (dict(r=-R, c=[0.01] * 4, e=[0.0] * 4), r"r must be > 0"),
        (dict(r=[], c=[], e=[]), r"r needs at least 1"),
    ],
)
def test_wing_errors(kwargs, match) -> None:
    with pytest.raises(ValueError, match=match):
        mb.Wing.from_strips(**kwargs)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(mass=0.0, wing_mass=0.0, length=0.04), r"mass must be > 0, got 0.0"),
        (dict(mass=-1e-3, wing_mass=0.0, length=0.04), r"mass must be > 0"),
        (dict(mass=1e-3, wing_mass=6e-4, length=0.04), r"m_t - 2 m_w must be > 0"),
        (dict(mass=1e-3, wing_mass=-1e-5, length=0.04), r"wing_mass must be >= 0"),
        (dict(mass=1e-3, wing_mass=0.0, length=0.0), r"length must be > 0"),
        (dict(mass=np.nan, wing_mass=0.0, length=0.04), r"mass must be finite"),
        (dict(mass=1e-3, wing_mass=0.0, length=0.04, hinge=(0.0, np.nan)), r"hinge must be finite"),
        (dict(mass=1e-3, wing_mass=0.0, length=0.04, hinge=(0.0,)), r"hinge must have shape \(2\)"),
    ],
)
def test_body_errors(kwargs, match) -> None:
    with pytest.raises(ValueError, match=match):
        mb.Body(**kwargs)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(n=0.0), r"n must be > 0, got 0.0"),
        (dict(n=-3.0), r"n must be > 0"),
        (dict(n=np.inf), r"n must be finite"),
        (dict(beta_r=np.nan), r"beta_r must be finite"),
    ],
)
def test_kinematics_scalar_errors(kwargs, match) -> None:
    base = dict(n=25.0, beta_r=0.0, coeffs=good_kin().coeffs)
    base.update(kwargs)
    with pytest.raises(ValueError, match=match):
        mb.Kinematics(**base)


def test_kinematics_coefficient_errors() -> None:
    c = good_kin().coeffs
    with pytest.raises(ValueError, match=r"coeffs\['phi'\] must have shape \(7\)"):
        mb.Kinematics(n=25.0, beta_r=0.0, coeffs={**c, "phi": [0.1, 0.2]})
    with pytest.raises(ValueError, match=r"coeffs\['alpha'\] must be finite; entry 4"):
        mb.Kinematics(n=25.0, beta_r=0.0, coeffs={**c, "alpha": [1, 0, 0, 0, np.nan, 0, 0]})
    with pytest.raises(ValueError, match=r"missing \['w'\]"):
        mb.Kinematics(n=25.0, beta_r=0.0, coeffs={k: v for k, v in c.items() if k != "w"})
    with pytest.raises(ValueError, match=r"unknown parameter\(s\) \['psi'\]"):
        mb.Kinematics(n=25.0, beta_r=0.0, coeffs={**c, "psi": 0.0})


def test_evaluate_errors() -> None:
    moth, kin = good_moth(), good_kin()
    with pytest.raises(ValueError, match=r"k_L must be finite"):
        mb.evaluate(moth, kin, k_L=np.nan)
    with pytest.raises(ValueError, match=r"n_samples must be >= 1, got 0"):
        mb.evaluate(moth, kin, n_samples=0)
    with pytest.raises(ValueError, match=r"kinematics must be a mothbem.Kinematics"):
        mb.evaluate(moth, {"phi": 1.0})
    with pytest.raises(ValueError, match=r"moth must be a mothbem.Moth"):
        mb.evaluate("moth", kin)
    with pytest.raises(ValueError, match=r"pitch_rate must be one of"):
        mb.ModelOptions(pitch_rate="fast")


def test_batch_errors() -> None:
    moth, kin = good_moth(), good_kin()
    with pytest.raises(ValueError, match=r"empty batch"):
        mb.evaluate_batch(moth, [])
    with pytest.raises(ValueError, match=r"k_L has shape \(3,\); expected a scalar or \(2,\)"):
        mb.evaluate_batch(moth, [kin, kin], k_L=[1.0, 1.0, 1.0])
    with pytest.raises(ValueError, match=r"k_D must be finite; entry 1"):
        mb.evaluate_batch(moth, [kin, kin], k_D=[1.0, np.nan])
    coeffs = np.stack([kin.as_array()] * 2)
    with pytest.raises(ValueError, match=r"n must be > 0; entry 1 is -1.0"):
        mb.evaluate_batch(moth, coeffs=coeffs, n=[20.0, -1.0], beta_r=0.0)
    bad = coeffs.copy()
    bad[1, 2, 0] = np.inf
    with pytest.raises(ValueError, match=r"coeffs must be finite; entry \(1, 2, 0\)"):
        mb.evaluate_batch(moth, coeffs=bad, n=20.0, beta_r=0.0)
    with pytest.raises(ValueError, match=r"kinematics\[1\] must be a mothbem.Kinematics"):
        mb.evaluate_batch(moth, [kin, "x"])


def test_sampled_kinematics_errors() -> None:
    t = np.arange(8) * 0.01 / 8
    states = {v: 0.0 for v in mb.VARIABLES}
    with pytest.raises(ValueError, match=r"states\['phi'\]\[1\] has shape \(3,\), expected \(8,\)"):
        mb.SampledKinematics(t, 0.01, 0.0, {**states, "phi": (0.0, np.zeros(3))})
    with pytest.raises(ValueError, match=r"states\['chi'\]\[0\] must be finite"):
        mb.SampledKinematics(t, 0.01, 0.0, {**states, "chi": np.full(8, np.nan)})
    with pytest.raises(ValueError, match=r"period must be > 0"):
        mb.SampledKinematics(t, 0.0, 0.0, states)


def test_the_kernel_validates_too() -> None:
    """The Rust layer refuses bad arrays itself (no panic reaches Python) when bypassing the
    Python checks."""
    r = np.array([0.005, 0.015])
    coeffs = np.ascontiguousarray(good_kin().as_array())
    with pytest.raises(ValueError, match=r"c must be >= 0; entry 1"):
        _core.StripTable(r, np.array([0.01, -0.01]), np.zeros(2), np.full(2, 0.01))
    with pytest.raises(ValueError, match=r"c has 1 strips but r has 2"):
        _core.StripTable(r, np.array([0.01]), np.zeros(2), np.full(2, 0.01))
    table = _core.StripTable(r, np.full(2, 0.01), np.zeros(2), np.full(2, 0.01))
    model = kernel_model(table)
    with pytest.raises(ValueError, match=r"n must be > 0"):
        _core.evaluate_fourier(model, coeffs, 0.0, 0.0, 1.0, 1.0, 16)
    with pytest.raises(ValueError, match=r"batch item 1: coeffs\[\"phi\"\] must be finite"):
        bad = np.stack([coeffs, coeffs])
        bad[1, 2, 3] = np.nan
        _core.evaluate_batch(
            model, bad, np.full(2, 25.0), np.zeros(2), np.ones(2), np.ones(2), 16, True
        )
    with pytest.raises(ValueError, match=r"mass must be > 0"):
        kernel_model(table, mass=0.0)
    with pytest.raises(ValueError, match=r"rho must be > 0, got -1"):
        kernel_model(table, rho=-1.0)
    with pytest.raises(ValueError, match=r"spanwise_flow must be 'kept' or 'removed'"):
        kernel_model(table, spanwise_flow="sideways")


def test_constants_errors() -> None:
    with pytest.raises(ValueError, match=r"rho must be > 0"):
        mb.Constants(rho=0.0)
    with pytest.raises(ValueError, match=r"rho must be > 0"):
        mb.evaluate(good_moth(), good_kin(), rho=-1.0)
    assert math.isclose(mb.Constants().mu, 1.849e-5)


@pytest.mark.parametrize("bad", ["moth.toml", 3, {"rho": 1.0}])
def test_options_and_constants_must_be_their_types(bad) -> None:
    with pytest.raises(mb.InputError, match=r"constants must be a mothbem.Constants, got"):
        mb.evaluate(good_moth(), good_kin(), constants=bad)
    with pytest.raises(mb.InputError, match=r"options must be a mothbem.ModelOptions, got"):
        mb.evaluate_batch(good_moth(), [good_kin()], options=bad)
