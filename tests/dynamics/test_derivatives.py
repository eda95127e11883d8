"""The body derivatives against central differences through mb.evaluate and mean_jacobian, rigid
rotations at zero airspeed, and closed forms for a flapping paddle's translational damping."""

from __future__ import annotations

import math

import numpy as np
import pytest

import mothbem as mb
from mothbem.dynamics.derivatives import LATERAL, LONGITUDINAL, body_derivatives, sampled_loads
from mothbem.model.evaluation import PreparedModel, mean_jacobian


def _loads(moth, kin, **kw):
    """Mean F (aero + body drag + inertial) and M of mb.evaluate."""
    r = mb.evaluate(moth, kin, **kw)
    force = r.force_mean + r.body_drag.mean(axis=0) + r.inertial_force.mean(axis=0)
    return np.concatenate([force, r.moment_mean])


def _shifted(kin, rows, s):
    c = kin.coeffs
    return kin.replace(coeffs={r: c[r] + np.r_[sign * s, 0, 0, 0, 0, 0, 0] for r, sign in rows})


@pytest.mark.parametrize(
    ("state", "rows"),
    [("u", [("u", 1)]), ("w", [("w", 1)]), ("chi", [("chi", 1), ("beta", -1)])],
)
def test_exact_derivatives_match_central_differences(moth, state, rows):
    # the mean is not smooth at fine scales (a strip's lift changes sides, docs/model.md
    # section 11); at steps of 1e-6 and 2e-6 the differences have converged to each other
    kin = mb.example_kinematics()
    d = body_derivatives(moth, kin)
    fds = []
    for h in (1e-6, 2e-6):
        fds.append(
            (_loads(moth, _shifted(kin, rows, h)) - _loads(moth, _shifted(kin, rows, -h))) / (2 * h)
        )
    scale = np.abs(fds[0]).max()
    np.testing.assert_allclose(fds[0], fds[1], rtol=0, atol=1e-6 * scale)  # converged
    col = d.jacobian[:, d.states.index(state)]
    np.testing.assert_allclose(col, fds[0], rtol=0, atol=1e-6 * scale)
    assert d.methods[state] == "exact"


def test_pitch_rate_difference_matches_sampled_evaluation(moth):
    # q through the public API: mb.evaluate of SampledKinematics whose chi' and beta' carry q
    kin = mb.example_kinematics()
    d = body_derivatives(moth, kin)
    samp = kin.sample(512)

    def at(q):
        states = {}
        for i, v in enumerate(mb.VARIABLES):
            x, dx, ddx = samp.states[i]
            dx = dx + (q if v == "chi" else -q if v == "beta" else 0.0)
            states[v] = (x, dx, ddx)
        return _loads(moth, mb.SampledKinematics(samp.t, samp.period, samp.beta_r, states))

    fds = [(at(h) - at(-h)) / (2 * h) for h in (1e-4, 2e-4)]
    scale = np.abs(fds[0]).max()
    np.testing.assert_allclose(fds[0], fds[1], rtol=0, atol=1e-6 * scale)  # converged
    col = d.jacobian[:, d.states.index("q")]
    np.testing.assert_allclose(col, fds[0], rtol=0, atol=1e-6 * scale)
    assert d.methods["q"] == "exact"
    assert d.missing == () and d.states == LONGITUDINAL + LATERAL


def _body_loads(moth, kin, body):
    """Mean F (aero + body drag + inertial) and M at a body motion, from mean_jacobian's values."""
    directions = {
        "dcoeffs": np.zeros((1, 7, 7)),
        "dn": np.ones(1),
        "dbeta_r": np.zeros(1),
        "dk_L": np.zeros(1),
        "dk_D": np.zeros(1),
    }
    args = (moth, np.array(kin.as_array()), kin.n, kin.beta_r, directions)
    raw = np.asarray(mean_jacobian(*args, body=body, with_power=False)["values"])
    return np.concatenate([raw[0:3] + raw[6:9] + raw[9:12], raw[3:6]])


@pytest.mark.parametrize("state", LATERAL)
def test_lateral_derivatives_match_central_differences(moth, state):
    # the value path at v, p, r or roll = +-h (each wing in its own airflow) against the
    # forward mode's column; the longitudinal loads do not move (mirror symmetry)
    kin = mb.example_kinematics()
    d = body_derivatives(moth, kin)
    fds = [
        (_body_loads(moth, kin, {state: h}) - _body_loads(moth, kin, {state: -h})) / (2 * h)
        for h in (1e-6, 2e-6)
    ]
    scale = np.abs(d.jacobian).max()
    np.testing.assert_allclose(fds[0], fds[1], rtol=0, atol=1e-6 * scale)  # converged
    col = d.jacobian[:, d.states.index(state)]
    np.testing.assert_allclose(col, fds[0], rtol=0, atol=1e-6 * scale)
    assert np.all(col[[0, 2, 4]] == 0.0)  # F_x, F_z, M_y: exactly symmetric
    assert np.abs(col[[1, 3, 5]]).max() > 1e-3 * scale


def test_symmetric_motion_is_the_mirror_rule(moth):
    # no lateral motion through the both-wings path gives mb.evaluate's loads
    kin = mb.example_kinematics()
    both = _body_loads(moth, kin, {"v": 0.0, "roll": 0.0})
    lateral = _body_loads(moth, kin, {"v": 1e-300})
    expected = _loads(moth, kin)
    np.testing.assert_allclose(both, expected, rtol=0, atol=1e-12 * np.abs(expected).max())
    np.testing.assert_allclose(lateral, expected, rtol=0, atol=1e-12 * np.abs(expected).max())


def test_roll_at_zero_airspeed_is_a_rigid_rotation(moth):
    # no airflow, a constant body angle: rolling the body turns every force and moment about
    # x, dF/droll = x^ F = (0, -F_z, F_y), dM/droll = (0, -M_z, M_y), exactly
    kin = mb.example_kinematics()
    kin = kin.replace(coeffs={"u": 0.0, "w": 0.0, "chi": kin.mean("chi")})
    d = body_derivatives(moth, kin)
    f, m = d.force, d.moment
    col = d.jacobian[:, d.states.index("roll")]
    np.testing.assert_allclose(col[:3], [0.0, -f[2], f[1]], rtol=0, atol=1e-12 * np.abs(f).max())
    np.testing.assert_allclose(
        col[3:], [0.0, -m[2], m[1]], rtol=0, atol=1e-12 * np.abs(f).max() * moth.wing.length
    )


def test_sampled_loads_are_the_fourier_means(moth):
    # the path the simulation uses (instantaneous loads of sampled states) against mb.evaluate
    kin = mb.example_kinematics()
    kernel = PreparedModel(moth)
    loads = sampled_loads(
        kernel,
        kin.sample(512).states,
        kin.period,
        kin.beta_r,
        1.0,
        1.0,
        body_drag=True,
        inertial=True,
    )
    expected = _loads(moth, kin)
    np.testing.assert_allclose(
        loads.mean(axis=0), expected, rtol=0, atol=1e-12 * np.abs(expected).max()
    )


def test_attitude_at_zero_airspeed_is_a_rigid_rotation(moth):
    # with no airflow (u = w = 0) and beta_r = 0, turning the body and its stroke plane by d
    # turns every force and arm by Ry(d): dF/dchi = (F_z, 0, -F_x) and dM_y/dchi = 0 exactly
    kin = mb.example_kinematics().replace(coeffs={"u": 0.0, "w": 0.0}, beta_r=0.0)
    d = body_derivatives(moth, kin)
    f = d.force
    col = d.jacobian[:, d.states.index("chi")]
    scale = np.abs(f).max()
    np.testing.assert_allclose(col[:3], [f[2], 0.0, -f[0]], rtol=0, atol=1e-12 * scale)
    assert abs(col[4]) <= 1e-12 * scale * moth.wing.length


def test_flapping_paddle_translational_damping_closed_form():
    # A rectangular wing flapping in a horizontal stroke plane, phi = A cos(2 pi n t), held
    # vertical (alpha = 90 deg, so the flow meets it normally: no lift, C_D = 3.598) with the
    # spanwise flow removed. A forward speed u adds u cos(phi) to the normal flow r phi', so
    # dF_x/du per strip is -rho C_D c dr r |phi'| cos^2(phi); over a period |phi'| cos^2(phi)
    # averages to n (2A + sin 2A). Both wings: X_u = -2 rho C_D n (2A + sin 2A) sum(c r dr).
    # Z_u = 0 (the forces are horizontal) and M_u = 0 (the quarter chord on the axis, hinge
    # at the COM).
    wing = mb.Wing.rectangle(0.05, 0.02, n_strips=100)
    moth = mb.Moth(wing, mb.Body(mass=1e-3, wing_mass=0.0, length=0.04, hinge=(0.0, 0.0)))
    amp, n = 1.0, 25.0
    kin = mb.Kinematics(
        n,
        0.0,
        {
            "chi": 0.0,
            "beta": 0.0,
            "phi": [0, amp, 0, 0, 0, 0, 0],
            "theta": 0.0,
            "alpha": math.pi / 2,
            "u": 0.0,
            "w": 0.0,
        },
    )
    opts = mb.ModelOptions(spanwise_flow="removed")
    d = body_derivatives(moth, kin, options=opts, n_samples=4096, body_drag=False, controls=())
    c_d = 3.598
    rho = mb.Constants().rho
    x_u = -2 * rho * c_d * n * (2 * amp + math.sin(2 * amp)) * np.sum(wing.c * wing.r * wing.dr)
    # the kernel's N-sample mean of |sin| differs from the integral by O(1/N^2)
    assert d["F_x", "u"] == pytest.approx(x_u, rel=1e-5)
    assert abs(d["F_z", "u"]) <= 1e-9 * abs(x_u)
    assert abs(d["M_y", "u"]) <= 1e-9 * abs(x_u) * wing.length


def test_flapping_paddle_side_slip_damping_closed_form():
    # The paddle of the test above in a side-slip v: v adds -v sin(phi)... to the normal flow,
    # so dF_y/dv per strip is -rho C_D c dr r |phi'| sin^2(phi), whose period mean is
    # n (2A - sin 2A): both wings Y_v = -2 rho C_D n (2A - sin 2A) sum(c r dr). The forces are
    # horizontal and the stroke plane holds the COM, so L_v = dM_x/dv = 0.
    wing = mb.Wing.rectangle(0.05, 0.02, n_strips=100)
    moth = mb.Moth(wing, mb.Body(mass=1e-3, wing_mass=0.0, length=0.04, hinge=(0.0, 0.0)))
    amp, n = 1.0, 25.0
    coeffs = {"chi": 0.0, "beta": 0.0, "phi": [0, amp, 0, 0, 0, 0, 0], "theta": 0.0}
    kin = mb.Kinematics(n, 0.0, {**coeffs, "alpha": math.pi / 2, "u": 0.0, "w": 0.0})
    opts = mb.ModelOptions(spanwise_flow="removed")
    d = body_derivatives(moth, kin, options=opts, n_samples=4096, body_drag=False, controls=())
    rho = mb.Constants().rho
    y_v = -2 * rho * 3.598 * n * (2 * amp - math.sin(2 * amp)) * np.sum(wing.c * wing.r * wing.dr)
    assert d["F_y", "v"] == pytest.approx(y_v, rel=1e-5)
    assert abs(d["M_x", "v"]) <= 1e-9 * abs(y_v) * wing.length


def test_signs_of_the_hovering_hawkmoth(moth, hover_trim):
    # the signs the literature agrees on for a hovering flapper (Sun & Xiong 2005; Taha,
    # Hajj & Nayfeh 2014): horizontal damping, nose-up pitch from forward speed, vertical damping
    s = mb.stability(moth, hover_trim)
    assert s.derivatives["X_u"] < 0
    assert s.derivatives["M_u"] > 0
    assert s.derivatives["Z_w"] < 0


def test_bad_input(moth):
    kin = mb.example_kinematics()
    with pytest.raises(mb.InputError, match="kinematics"):
        body_derivatives(moth, kin.sample(16))
    with pytest.raises(mb.InputError, match="controls"):
        body_derivatives(moth, kin, controls=["chi_mean"])
    with pytest.raises(mb.InputError, match="Wagner"):
        body_derivatives(moth, kin, aerodynamics=mb.Aerodynamics(wagner=True))
