"""Mass and moments of inertia: the estimate against independent sums, the Body's own values,
and the moth file's round trip."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mothbem as mb
from mothbem.dynamics.inertia import ellipsoid_moments, moth_inertia, wing_moments
from mothbem.exceptions import NotEquilibriumWarning


def test_ellipsoid_against_a_grid_integral():
    # a solid ellipsoid's moments by a midpoint-rule volume integral, independent of the formula
    m, length, width = 1.5e-3, 0.045, 0.008
    a, b = length / 2, width / 2
    k = 120
    x = (np.arange(k) + 0.5) / k * 2 * a - a
    y = (np.arange(k) + 0.5) / k * 2 * b - b
    X, Y, Z = np.meshgrid(x, y, y, indexing="ij")
    inside = (X / a) ** 2 + (Y / b) ** 2 + (Z / b) ** 2 <= 1.0
    dm = m / inside.sum()
    ixx = dm * ((Y**2 + Z**2) * inside).sum()
    iyy = dm * ((X**2 + Z**2) * inside).sum()
    got = ellipsoid_moments(m, length, width)
    assert got[0] == pytest.approx(ixx, rel=5e-3)
    assert got[1] == pytest.approx(iyy, rel=5e-3)
    assert got[2] == got[1]


def test_wings_held_out_sideways_are_two_rods():
    # phi = theta = beta = chi = 0: each wing lies along y from the hinge at the COM, its mass
    # m_w spread over equal strips at r_i = (i + 1/2) dr: I_xx = I_zz = 2 m_w sum(r_i^2) / N
    # = 2 m_w R^2 (1/3 - 1/(12 N^2)), I_yy = 0
    n_strips, length, m_w = 50, 0.05, 4e-5
    wing = mb.Wing.rectangle(length, 0.02, n_strips=n_strips)
    moth = mb.Moth(wing, mb.Body(mass=1e-3, wing_mass=m_w, length=0.04))
    kin = mb.Kinematics(25.0, 0.0, dict.fromkeys(mb.VARIABLES, 0.0))
    tensor = wing_moments(moth, kin)
    rod = 2 * m_w * length**2 * (1 / 3 - 1 / (12 * n_strips**2))
    np.testing.assert_allclose(np.diag(tensor), [rod, 0.0, rod], rtol=1e-12, atol=1e-20)


def _rx(a):
    return np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])


def _ry(a):
    return np.array([[math.cos(a), 0, math.sin(a)], [0, 1, 0], [-math.sin(a), 0, math.cos(a)]])


def test_wing_tensor_equals_a_sum_over_point_masses(moth):
    """The example moth (hinge off the COM, every angle moving): the tensor against a plain
    loop over phases and strips of point masses ``m_s`` at ``h + r_s y``, with the rotations as
    matrices (wing_moments sums the strips through their moments M0, M1, M2 instead)."""
    kin, n = mb.example_kinematics(), 16
    w, b = moth.wing, moth.body
    m_strip = b.wing_mass * w.c * w.dr / w.area
    right = np.zeros((3, 3))
    for t in np.arange(n) * kin.period / n:
        phi, theta = kin("phi", t), kin("theta", t)
        y_s = np.array([-math.sin(phi) * math.cos(theta), math.cos(phi) * math.cos(theta),
                        math.sin(theta)])  # fmt: skip
        y = _rx(kin.beta_r) @ _ry(-kin("beta", t)) @ y_s
        h = _ry(kin("chi", t)) @ np.array([b.hinge[0], 0.0, b.hinge[1]])
        for m_s, r_s in zip(m_strip, w.r):
            p = h + r_s * y
            right += m_s * (p @ p * np.eye(3) - np.outer(p, p)) / n
    mirror = np.diag([1.0, -1.0, 1.0])
    both = right + mirror @ right @ mirror
    r0 = _ry(kin.mean("chi"))
    expected = r0.T @ both @ r0
    got = wing_moments(moth, kin, n_samples=n)
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())
    assert abs(got[0, 2]) > 1e-3 * got[0, 0]  # the cross term is there to be checked


def test_estimate_is_body_plus_wings_and_says_so(moth):
    kin = mb.example_kinematics()
    est = moth_inertia(moth, kin)
    assert est.estimated and est.mass == moth.body.mass
    body = ellipsoid_moments(moth.body.body_mass, moth.body.length, moth.body.width())
    for i in range(3):
        assert est.moments[i] == pytest.approx(body[i] + est.wings[i], rel=1e-14)
    assert "estimated" in repr(est)


def test_given_inertia_is_used(moth):
    body = mb.Body(
        mass=moth.body.mass,
        wing_mass=moth.body.wing_mass,
        length=moth.body.length,
        hinge=moth.body.hinge,
        inertia=(1e-7, 3e-7, 3.1e-7),
    )
    given = moth.replace(body=body)
    res = moth_inertia(given, mb.example_kinematics())
    assert not res.estimated and res.moments == (1e-7, 3e-7, 3.1e-7)
    with pytest.warns(NotEquilibriumWarning, match="not an equilibrium"):
        s = mb.stability(given, mb.example_kinematics().replace(coeffs={"u": 0.0, "w": 0.0}))
    assert s.inertia.I_yy == 3e-7 and not s.inertia.estimated


@pytest.mark.parametrize("bad", [(1.0, 2.0), (1.0, -2.0, 3.0), (1.0, math.nan, 1.0)])
def test_bad_inertia(bad):
    with pytest.raises(mb.InputError, match="inertia"):
        mb.Body(mass=1e-3, wing_mass=1e-5, length=0.04, inertia=bad)


def test_moth_file_round_trip_with_inertia(tmp_path, moth):
    body = mb.Body(
        mass=moth.body.mass,
        wing_mass=moth.body.wing_mass,
        length=moth.body.length,
        hinge=moth.body.hinge,
        inertia=(1.234e-7, 3.5e-7, 3.25e-7),
    )
    m = moth.replace(body=body, meta={})
    path = tmp_path / "moth.toml"
    mb.write_moth(m, path)
    back = mb.read_moth(path)
    assert back.body.inertia == body.inertia  # exact float representations
    # and in g and mm: 1 g mm^2 = 1e-9 kg m^2
    text = path.read_text()
    assert "inertia" in text
    hand = tmp_path / "hand.toml"
    hand.write_text(
        '[units]\nlength = "mm"\nmass = "g"\n[body]\nmass = 1.6\nwing_mass = 0.04\n'
        "length = 45.0\nhinge = [3.0, -1.0]\ninertia = [70.0, 190.0, 200.0]\n"
        "[wing.strips]\nr = [12.5, 37.5]\nc = [10.0, 10.0]\ne = [2.5, 2.5]\n"
    )
    got = mb.read_moth(hand).body.inertia
    np.testing.assert_allclose(got, [70e-9, 190e-9, 200e-9], rtol=1e-14)
    hand.write_text(hand.read_text().replace("inertia = [70.0, 190.0, 200.0]", "inertia = [70.0]"))
    with pytest.raises(mb.InputError, match="body.inertia"):
        mb.read_moth(hand)
