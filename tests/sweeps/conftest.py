from __future__ import annotations

import pytest

import mothbem as mb


@pytest.fixture(scope="session")
def base():
    return mb.example_moth(), mb.example_kinematics()


@pytest.fixture(scope="session")
def donor(base):
    moth, kin = base
    body = mb.Body(mass=2.0e-3, wing_mass=5.0e-5, length=0.05, hinge=(0.01, -0.003))
    wing = moth.wing.scaled(length=moth.wing.length * 1.2, area=moth.wing.area * 1.3)
    return moth.replace(body=body, wing=wing, name="donor"), kin.replace(n=31.0, beta_r=0.05)
