"""The constants' defaults are the kernel's, and they are the documented values."""

from __future__ import annotations

import dataclasses
import math
import pickle

import numpy as np
import pytest

import mothbem as mb
from mothbem import _core
from mothbem.conventions import constants


def test_defaults_are_the_documented_values() -> None:
    # SI section K.1 (air at 25 deg C), g, [47] body density of water, [38] k = 1.2.
    expected = {"rho": 1.184, "mu": 1.849e-5, "g": 9.81, "rho_body": 1000.0, "k_induced": 1.2}
    assert _core.DEFAULT_CONSTANTS == expected
    assert (constants.RHO_AIR, constants.MU_AIR, constants.G) == (1.184, 1.849e-5, 9.81)
    assert (constants.RHO_BODY, constants.K_INDUCED) == (1000.0, 1.2)
    assert dataclasses.asdict(mb.Constants()) == expected


def test_body_width_is_the_kernels() -> None:
    body = mb.Body(mass=1e-3, wing_mass=2e-5, length=0.04)
    # By hand: m_b = 1e-3 - 4e-5 = 9.6e-4 kg; w_b^2 = 6 m_b / (pi l_b rho_b) = 5.76e-3 / (40 pi).
    w = math.sqrt(5.76e-3 / (40.0 * math.pi))
    assert body.width() == pytest.approx(w, rel=1e-15)
    assert body.width(250.0) == pytest.approx(2.0 * w, rel=1e-15)
    assert _core.body_width(9.6e-4, 0.04, 1000.0) == body.width()
    with pytest.raises(mb.InputError, match=r"rho_body must be > 0"):
        body.width(0.0)
    with pytest.raises(ValueError, match=r"length must be > 0, got -1"):
        _core.body_width(1e-3, -1.0, 1000.0)


def test_r2_is_the_kernels() -> None:
    n, big_r = 40, 0.05
    wing = mb.Wing.rectangle(big_r, 0.01, n_strips=n)
    # Midpoint strips of a rectangle: r2^2 = R^2 (1/3 - 1/(12 n^2)).
    assert wing.r2 == pytest.approx(big_r * math.sqrt(1 / 3 - 1 / (12 * n * n)), rel=1e-14)
    assert wing.r2 == wing.strip_table.r2
    assert wing.strip_table.area == pytest.approx(big_r * 0.01, rel=1e-14)
    assert wing.strip_table.length == pytest.approx(big_r, rel=1e-15)
    again = pickle.loads(pickle.dumps(wing))
    assert again == wing and again.r2 == wing.r2
    assert not again.r.flags.writeable


def test_each_constant_reaches_the_kernel() -> None:
    """Each keyword of the one conversion lands in its field: checked through numbers that
    depend on one constant each, computed here by hand."""
    moth = mb.Moth(
        wing=mb.Wing.rectangle(0.05, 0.02, n_strips=10),
        body=mb.Body(mass=1e-3, wing_mass=2e-5, length=0.04),
    )
    coeffs = {v: 0.0 for v in mb.VARIABLES}
    coeffs.update(alpha=1.2, phi=[0.3, 1.0, 0, 0, 0, 0, 0], u=1.0)
    kin = mb.Kinematics(n=25.0, beta_r=0.0, coeffs=coeffs)
    c = mb.Constants(rho=1.0, mu=2e-5, g=10.0, rho_body=500.0, k_induced=1.5)
    res = mb.evaluate(moth, kin, n_samples=64, constants=c)
    ref = mb.evaluate(moth, kin, n_samples=64)
    # Body drag at chi = 0, u = 1, w = 0: -1/2 rho C_D (pi/4 l_b w_b) u^2 with C_D = 0.1 [43].
    w_b = math.sqrt(6 * 9.6e-4 / (math.pi * 0.04 * 500.0))
    fx = -0.5 * 1.0 * 0.1 * (math.pi / 4 * 0.04 * w_b)
    np.testing.assert_allclose(res.body_drag[:, 0], fx, rtol=1e-13)
    # Translational force is proportional to rho; weight is m g.
    np.testing.assert_allclose(
        res.components["translational"].force_mean,
        ref.components["translational"].force_mean / 1.184,
        rtol=1e-12,
    )
    assert res.weight == pytest.approx(1e-2, rel=1e-15)
    # Re = rho c_bar V / mu: the same mean speed at r2.
    assert res.power.reynolds == pytest.approx(
        ref.power.reynolds / 1.184 * 1.849e-5 / 2e-5, rel=1e-12
    )
    # Induced speed [38]-[39] from the hover speed, k and the body speed 1 m/s.
    v0 = res.power.induced_speed_hover
    assert v0 == pytest.approx(
        ref.power.induced_speed_hover * math.sqrt(10 / 9.81 * 1.184), rel=1e-12
    )
    v = math.sqrt(-0.5 + math.sqrt((1.5 * v0) ** 4 + 0.25))
    assert res.power.induced_speed == pytest.approx(v, rel=1e-12)
