"""Checks of the test oracle (:mod:`reference_model`) itself against analytic results.

These tests do not use mothbem at all: they establish that the slow numpy oracle is right, so
that :mod:`test_reference_agreement` can trust it.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from tests.oracle import reference_model as rm

RHO = 1.184
OPTION_COMBOS = [
    dict(added_mass=a, pitch_rate=p, spanwise_flow=s)
    for a, p, s in itertools.product(
        ("potential_flow", "as_printed"), ("planar", "exact"), ("kept", "removed")
    )
]
OPTION_IDS = ["-".join(o.values()) for o in OPTION_COMBOS]


def const_coeffs(**means):
    """Coefficients of constant kinematics, with the given means (others zero)."""
    co = {k: [0.0] * 7 for k in rm.NAMES}
    for k, v in means.items():
        co[k][0] = float(v)
    return co


def rect_wing(ns=20, R=0.04, c=0.01, e=0.003):
    dr = R / ns
    r = (np.arange(ns) + 0.5) * dr
    return r, np.full(ns, c), np.full(ns, e), np.full(ns, dr)


BODY = dict(mass=1.2e-3, wing_mass=0.05e-3, body_length=0.03, hinge_xz=(0.0, 0.0))


# --------------------------------------------------------------------------- rotations


def test_rotation_properties():
    rng = np.random.default_rng(1)
    for _ in range(50):
        a, b = rng.uniform(-4, 4, 2)
        for Rf in (rm.Rx, rm.Ry, rm.Rz):
            Q = Rf(a)
            np.testing.assert_allclose(Q.T @ Q, np.eye(3), atol=1e-14)
            assert np.isclose(np.linalg.det(Q), 1.0)
            np.testing.assert_allclose(Rf(a) @ Rf(b), Rf(a + b), atol=1e-14)
            np.testing.assert_allclose(Q.T, Rf(-a), atol=1e-15)


def test_wing_rotation_tip_direction_and_stroke_plane():
    rng = np.random.default_rng(2)
    for _ in range(50):
        beta, phi, theta = rng.uniform(-1.5, 1.5, 3)
        R = rm.wing_rotation(0.0, (beta, 0, 0), (phi, 0, 0), (theta, 0, 0))[0]
        tip_s = np.array([-np.sin(phi) * np.cos(theta), np.cos(phi) * np.cos(theta), np.sin(theta)])
        np.testing.assert_allclose(R @ rm.YHAT, rm.Ry(-beta) @ tip_s, atol=1e-14)
        # x_s in b is (cos beta, 0, sin beta): forward and down
        np.testing.assert_allclose(
            rm.Ry(-beta) @ np.array([1.0, 0, 0]), [np.cos(beta), 0, np.sin(beta)], atol=1e-15
        )


def test_rotation_derivatives_match_finite_differences():
    co = rm.example_coeffs()
    n, beta_r = 30.0, 0.07

    def Rt(t):
        s = {
            k: tuple(float(v) for v in rm.fourier_eval(co[k], n, t))
            for k in ("beta", "phi", "theta")
        }
        return rm.wing_rotation(beta_r, s["beta"], s["phi"], s["theta"])

    h = 1e-6
    for t0 in np.linspace(0, 1 / n, 7):
        R0, dR0, ddR0 = Rt(t0)
        Rp, Rm = Rt(t0 + h), Rt(t0 - h)
        np.testing.assert_allclose((Rp[0] - Rm[0]) / (2 * h), dR0, atol=1e-7 * np.abs(dR0).max())
        np.testing.assert_allclose((Rp[1] - Rm[1]) / (2 * h), ddR0, atol=1e-6 * np.abs(ddR0).max())
        np.testing.assert_allclose(
            (Rp[0] - 2 * R0 + Rm[0]) / h**2, ddR0, atol=1e-3 * np.abs(ddR0).max()
        )


def test_omega_matches_model_closed_form():
    """Omega from R^T dR equals docs/model.md's closed form (derived independently)."""
    rng = np.random.default_rng(3)
    for _ in range(50):
        beta_r = rng.uniform(-0.2, 0.2)
        beta, phi, theta = (tuple(rng.uniform(-1, 1, 3)) for _ in range(3))
        R, dR, _ = rm.wing_rotation(beta_r, beta, phi, theta)
        Om = rm.vee(R.T @ dR)
        np.testing.assert_allclose(R.T @ dR + (R.T @ dR).T, 0, atol=1e-13)
        closed = R.T @ (-beta[1] * (rm.Rx(beta_r) @ rm.YHAT)) + np.array(
            [theta[1], phi[1] * np.sin(theta[0]), phi[1] * np.cos(theta[0])]
        )
        np.testing.assert_allclose(Om, closed, atol=1e-13)


def test_exact_pitch_rate_matches_closed_form_and_its_derivative():
    co = rm.example_coeffs()
    n, beta_r = 20.0, -0.08

    def st_at(t):
        return {k: tuple(float(v) for v in rm.fourier_eval(co[k], n, t)) for k in rm.NAMES}

    def closed(t):
        s = st_at(t)
        R = rm.wing_rotation(beta_r, s["beta"], s["phi"], s["theta"])[0]
        yw_b = R @ rm.YHAT
        return (
            s["alpha"][1]
            + s["phi"][1] * np.sin(s["theta"][0])
            - s["beta"][1] * (rm.Rx(beta_r) @ rm.YHAT) @ yw_b
        )

    h = 1e-6
    for t0 in np.linspace(0, 1 / n, 9):
        rate, drate = rm.pitch_rates("exact", beta_r, st_at(t0))
        assert rate == pytest.approx(closed(t0), rel=1e-12, abs=1e-12)
        fd = (closed(t0 + h) - closed(t0 - h)) / (2 * h)
        assert drate == pytest.approx(fd, rel=1e-6, abs=1e-6 * abs(drate) + 1e-3)


def test_exact_pitch_rate_reduces_to_planar():
    """With phi = theta = beta_r = 0 the exact and planar rates coincide."""
    st = {k: (0.0, 0.0, 0.0) for k in rm.NAMES}
    st["alpha"] = (1.1, 3.0, -40.0)
    st["beta"] = (0.6, 0.7, 5.0)
    assert rm.pitch_rates("exact", 0.0, st) == pytest.approx(rm.pitch_rates("planar", 0.0, st))


def test_fourier_derivatives():
    co = rm.example_coeffs()["phi"]
    n, h = 40.0, 1e-7
    t = np.linspace(0, 0.05, 11)
    x, dx, ddx = rm.fourier_eval(co, n, t)
    xp, dxp, _ = rm.fourier_eval(co, n, t + h)
    xm, dxm, _ = rm.fourier_eval(co, n, t - h)
    np.testing.assert_allclose((xp - xm) / (2 * h), dx, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose((dxp - dxm) / (2 * h), ddx, rtol=1e-6, atol=1e-3)
    assert np.allclose(rm.fourier_eval(co, n, 0.0)[0], co[0] + co[1] + co[2] + co[3])


# --------------------------------------------------------------------------- strip forces


def test_translational_lift_perpendicular_drag_parallel():
    rng = np.random.default_rng(4)
    V = rng.normal(size=(200, 3))
    al = 0.9
    b, n = rm.chord_vec(al)[0], rm.normal_vec(al)[0]
    c = np.full(200, 0.01)
    dr = np.full(200, 1e-3)
    dF, ae = rm.strip_translational(V, b, n, c, dr, RHO, 1.3, 0.8)
    speed = np.linalg.norm(V, axis=1)
    Vhat = V / speed[:, None]
    ar = np.where(ae <= np.pi / 2, ae, np.pi - ae)
    q = 0.5 * RHO * speed**2 * c * dr
    drag = np.sum(dF * Vhat, axis=1)
    lift_vec = dF - drag[:, None] * Vhat
    np.testing.assert_allclose(drag, q * rm.drag_coefficient(ar, 0.8), rtol=1e-12)
    np.testing.assert_allclose(
        np.linalg.norm(lift_vec, axis=1), q * np.abs(rm.lift_coefficient(ar, 1.3)), rtol=1e-10
    )
    # lift lies in the plane of V and n, on the side of n that V points to
    np.testing.assert_allclose(
        np.einsum("ij,ij->i", lift_vec, np.cross(Vhat, n)), 0, atol=1e-12 * q.max()
    )
    assert np.all(np.sign(lift_vec @ n) * np.sign(Vhat @ n) >= 0)
    # alpha_e is the angle between -b and V
    np.testing.assert_allclose(np.cos(ae), -(Vhat @ b), atol=1e-14)


def test_zero_airflow_and_zero_chord_give_zero_force():
    V = np.zeros((3, 3))
    V[2] = [1.0, 0, 0]
    b, n = rm.chord_vec(1.0)[0], rm.normal_vec(1.0)[0]
    c = np.array([0.01, 0.01, 0.0])
    dF, _ = rm.strip_translational(V, b, n, c, np.full(3, 1e-3), RHO, 1, 1)
    assert np.all(np.isfinite(dF)) and np.all(dF == 0)
    dFr = rm.strip_rotational(V, n, c, np.array([0.002, 0.002, 0.0]), np.full(3, 1e-3), RHO, 5.0)
    assert np.all(dFr == 0)


# --------------------------------------------------------------------------- whole model


@pytest.mark.parametrize("opts", OPTION_COMBOS, ids=OPTION_IDS)
def test_flat_plate_translating(opts):
    """No flapping, fixed alpha, forward speed U: lift/drag = 1/2 rho C U^2 (2S)."""
    r, c, e, dr = rect_wing(c=0.012, e=0.005)
    U, al, kL, kD, chi = 2.5, 0.5, 1.3, 0.7, 0.3
    co = const_coeffs(alpha=al, u=U, chi=chi)
    body = dict(BODY, hinge_xz=(0.004, -0.003))
    res = rm.reference_evaluate(
        r,
        c,
        e,
        dr,
        states=rm.fourier_states(co, 25.0, 8),
        period=0.04,
        beta_r=0.0,
        k_L=kL,
        k_D=kD,
        **body,
        **opts,
    )
    S = np.sum(c * dr)
    q = 0.5 * RHO * U**2 * S
    F_R = q * np.array([-rm.drag_coefficient(al, kD), 0.0, -rm.lift_coefficient(al, kL)])
    np.testing.assert_allclose(res["force"], np.tile(2 * F_R, (8, 1)), rtol=1e-12, atol=1e-16)
    assert np.all(res["force_rotational"] == 0) and np.all(res["force_added_mass"] == 0)
    # moment: uniform strips, so the r-part cancels in y and x, z cancel between wings
    l1 = rm.Ry(chi) @ np.array([0.004, 0.0, -0.003])
    d = 0.005 - 0.012 / 4
    M_R = np.cross(l1 + d * rm.chord_vec(al)[0], F_R)
    np.testing.assert_allclose(
        res["moment"], np.tile([0, 2 * M_R[1], 0], (8, 1)), rtol=1e-12, atol=1e-14 * abs(M_R[1])
    )
    # inertial: nothing moves
    assert np.all(res["inertial_force"] == 0) and np.all(res["inertial_power"] == 0)


def test_flat_plate_powers():
    """Profile, induced and parasite power of the translating plate, by hand."""
    r, c, e, dr = rect_wing()
    U, W_, chi, beta = 2.0, 0.2, 0.3, 0.5
    co = const_coeffs(alpha=0.7, u=U, w=W_, chi=chi, beta=beta)
    res = rm.reference_evaluate(
        r, c, e, dr, states=rm.fourier_states(co, 25.0, 8), period=0.04, beta_r=0.0, **BODY
    )
    # phi_pp == 0: induced / profile undefined
    assert np.isnan(res["V_ind"]) and np.isnan(res["P_induced"]) and np.isnan(res["P_profile"])
    assert np.isnan(res["P_total"]) and np.isfinite(res["Re"])
    # parasite power by hand
    m_b = BODY["mass"] - 2 * BODY["wing_mass"]
    wb = np.sqrt(6 * m_b / (np.pi * BODY["body_length"] * 1000.0))
    chi_e = chi + np.arctan2(W_, U)
    Vb = np.hypot(U, W_)
    P_par = 0.5 * RHO * (0.977 * chi_e**2 + 0.1) * (np.pi / 4 * 0.03 * wb * np.cos(chi_e)) * Vb**3
    assert res["P_parasite"] == pytest.approx(P_par, rel=1e-13)
    # Re: |V| is the body speed everywhere
    S = np.sum(c * dr)
    Rspan = r[-1] + dr[-1] / 2
    assert res["Re"] == pytest.approx(RHO * (S / Rspan) * Vb / 1.849e-5, rel=1e-13)


def test_profile_and_induced_power_hand_calculation():
    """A plate translating with beta = 0 (R = I), a tiny sweep defines phi_pp."""
    r, c, e, dr = rect_wing()
    U = 2.0
    N = 16
    co = const_coeffs(alpha=0.7, u=U)
    states = rm.fourier_states(co, 25.0, N)
    # set phi samples by hand: amplitude only in the value (derivatives zero), so V is unchanged
    phi_pp = 1.0e-9
    states["phi"] = (np.where(np.arange(N) == 0, phi_pp, 0.0), np.zeros(N), np.zeros(N))
    res = rm.reference_evaluate(r, c, e, dr, states=states, period=0.04, beta_r=0.0, **BODY)
    mg = BODY["mass"] * 9.81
    S = np.sum(c * dr)
    Rspan = r[-1] + dr[-1] / 2
    V0 = np.sqrt(mg / (2 * RHO * phi_pp * Rspan**2))
    Vi = np.sqrt(-(U**2) / 2 + np.sqrt((1.2 * V0) ** 4 + U**4 / 4))
    assert res["V_ind0"] == pytest.approx(V0, rel=1e-12)
    assert res["V_ind"] == pytest.approx(Vi, rel=1e-12)
    Re = RHO * (S / Rspan) * U / 1.849e-5
    CD = 7 / np.sqrt(Re)
    # R is not exactly I at sample 0 (phi = 1e-9), negligible; V_r = (-U, 0, V_ind)
    Vr = np.hypot(U, Vi)
    P_pro = 2 * 0.5 * RHO * CD * Vr**3 * S
    Fz = 2 * 0.5 * RHO * CD * Vr * S * Vi  # downward
    assert res["P_profile"] == pytest.approx(P_pro, rel=1e-9)
    assert res["P_induced"] == pytest.approx(Vi * (mg + Fz), rel=1e-9)
    assert res["P_total"] == pytest.approx(
        res["P_profile"] + res["P_induced"] + res["P_parasite"], rel=1e-14
    )


def test_hover_induced_speed_is_k_times_rankine_froude():
    r, c, e, dr = rm.example_wing(20)
    co = rm.example_coeffs()
    co["u"] = [0.0] * 7
    co["w"] = [0.0] * 7
    res = rm.reference_evaluate(
        r,
        c,
        e,
        dr,
        states=rm.fourier_states(co, 25.0, 32),
        period=0.04,
        beta_r=0.0,
        **rm.example_body(),
    )
    assert res["V_ind"] == pytest.approx(1.2 * res["V_ind0"], rel=1e-13)
    assert res["P_parasite"] == 0.0


def test_undefined_induced_when_stroke_plane_vertical_or_beyond():
    r, c, e, dr = rm.example_wing(10)
    co = rm.example_coeffs()
    co["beta"] = [np.pi / 2 + 0.1] + [0.0] * 6
    res = rm.reference_evaluate(
        r,
        c,
        e,
        dr,
        states=rm.fourier_states(co, 25.0, 16),
        period=0.04,
        beta_r=0.0,
        **rm.example_body(),
    )
    assert np.isnan(res["V_ind"]) and np.isnan(res["P_profile"])
    assert np.all(np.isnan(res["profile_power"]))
    assert np.isfinite(res["P_parasite"])


@pytest.mark.parametrize("spanwise", ["kept", "removed"])
def test_pure_spanwise_flow(spanwise):
    """phi = pi/2, beta = 0: forward flight blows straight along the span.

    Kept: alpha_e = 90 deg, all drag (C_D = 3.598 k_D) along the flow. Removed: no force.
    """
    r, c, e, dr = rect_wing()
    U = 3.0
    co = const_coeffs(alpha=0.4, u=U, phi=np.pi / 2)
    res = rm.reference_evaluate(
        r,
        c,
        e,
        dr,
        states=rm.fourier_states(co, 25.0, 4),
        period=0.04,
        beta_r=0.0,
        k_D=1.5,
        **BODY,
        spanwise_flow=spanwise,
    )
    S = np.sum(c * dr)
    if spanwise == "kept":
        expect = np.array([-2 * 0.5 * RHO * U**2 * S * 3.598 * 1.5, 0, 0])
        np.testing.assert_allclose(
            res["force"], np.tile(expect, (4, 1)), rtol=1e-12, atol=1e-12 * abs(expect[0])
        )
    else:
        np.testing.assert_allclose(res["force"], 0, atol=1e-18)


@pytest.mark.parametrize("pitch", ["planar", "exact"])
@pytest.mark.parametrize("added", ["potential_flow", "as_printed"])
def test_pure_pitching_in_uniform_stream(pitch, added):
    """Only alpha varies (beta = phi = theta = 0): |V| = U on every strip, alpha_h' = alpha'.

    F_rot = rho pi U alpha' sum((0.75c - e) c dr) n; F_adm = (pi rho/4) alpha'' sum(h c^2 dr) (-n)
    (potential flow) or (pi rho / 4) alpha'' sum(c^3/4 dr) (-n) (as printed).
    """
    ns = 25
    R = 0.04
    dr = np.full(ns, R / ns)
    r = (np.arange(ns) + 0.5) * dr
    c = 0.015 * (1 - 0.5 * r / R)
    e = 0.2 * c + 0.001
    U, n, N = 1.7, 30.0, 12
    co = const_coeffs(u=U)
    co["alpha"] = [1.2, 0.2, 0.05, 0.0, -0.5, 0.0, 0.02]
    states = rm.fourier_states(co, n, N)
    res = rm.reference_evaluate(
        r,
        c,
        e,
        dr,
        states=states,
        period=1 / n,
        beta_r=0.0,
        **BODY,
        pitch_rate=pitch,
        added_mass=added,
    )
    al, dal, ddal = states["alpha"]
    sc_rot = np.abs(res["force_rotational"]).max()
    sc_adm = np.abs(res["force_added_mass"]).max()
    for i in range(N):
        nv = rm.normal_vec(al[i])[0]
        Frot = RHO * np.pi * U * dal[i] * np.sum((0.75 * c - e) * c * dr) * nv
        if added == "potential_flow":
            Fadm = np.pi * RHO / 4 * ddal[i] * np.sum((e - c / 2) * c**2 * dr) * (-nv)
        else:
            Fadm = np.pi * RHO / 4 * ddal[i] * np.sum(c**3 / 4 * dr) * (-nv)
        np.testing.assert_allclose(
            res["force_rotational"][i], 2 * Frot, rtol=1e-12, atol=1e-12 * sc_rot
        )
        np.testing.assert_allclose(
            res["force_added_mass"][i], 2 * Fadm, rtol=1e-12, atol=1e-12 * sc_adm
        )


def test_pure_sweep_in_still_air():
    """beta = theta = beta_r = 0, constant alpha, no body motion: V = r phi' x_w.

    Translational force per wing, in w: 1/2 rho phi'^2 sum(r^2 c dr) (C_D Vhat + C_L Lhat) with
    alpha_e = alpha (downstroke, phi' < 0) or pi - alpha (upstroke); added mass
    (pi rho/4) phi'' sin(alpha) sum(r c^2 dr) (-n). Inertial power 2 m_w r2^2 phi' phi''.
    """
    r, c, e, dr = rm.example_wing(30)
    n, N, al = 25.0, 16, 0.8
    co = const_coeffs(alpha=al)
    co["phi"] = [0.3, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    states = rm.fourier_states(co, n, N)
    body = dict(rm.example_body(), hinge_xz=(0.0, 0.0))
    res = rm.reference_evaluate(r, c, e, dr, states=states, period=1 / n, beta_r=0.0, **body)
    phi, dphi, ddphi = states["phi"]
    I2 = np.sum(r**2 * c * dr)
    S = np.sum(c * dr)
    b, nv = rm.chord_vec(al)[0], rm.normal_vec(al)[0]
    for i in range(1, N):
        if i == N // 2:
            continue  # phi' = 0 at the reversals
        Vhat = np.array([np.sign(dphi[i]), 0.0, 0.0])
        ae = np.arccos(-(b @ Vhat))
        ar = min(ae, np.pi - ae)
        nperp = nv - (Vhat @ nv) * Vhat
        Lhat = np.sign(Vhat @ nv) * nperp / np.linalg.norm(nperp)
        Fw = (
            0.5
            * RHO
            * dphi[i] ** 2
            * I2
            * (rm.drag_coefficient(ar) * Vhat + rm.lift_coefficient(ar) * Lhat)
        )
        Fb = rm.Rz(phi[i]) @ Fw
        expect = np.array([2 * Fb[0], 0.0, 2 * Fb[2]])
        np.testing.assert_allclose(
            res["force_translational"][i], expect, atol=1e-12 * np.abs(expect).max()
        )
        Fadm = np.pi * RHO / 4 * ddphi[i] * np.sin(al) * np.sum(r * c**2 * dr) * (-nv)
        Fb = rm.Rz(phi[i]) @ Fadm
        np.testing.assert_allclose(
            res["force_added_mass"][i], [2 * Fb[0], 0, 2 * Fb[2]], atol=1e-12 * np.abs(Fb).max()
        )
    # the rotational force vanishes (alpha_h' = 0)
    assert np.all(res["force_rotational"] == 0)
    # inertial power and force
    m_w = body["wing_mass"]
    r2sq = I2 / S
    np.testing.assert_allclose(
        res["inertial_power"], 2 * m_w * r2sq * dphi * ddphi, rtol=1e-12, atol=1e-15
    )
    r1 = np.sum(r * c * dr) / S
    acc = np.stack(
        [
            -np.cos(phi) * ddphi + np.sin(phi) * dphi**2,
            -np.sin(phi) * ddphi - np.cos(phi) * dphi**2,
            0 * phi,
        ],
        axis=1,
    )
    expect = -m_w * r1 * acc
    expect = np.stack([2 * expect[:, 0], 0 * phi, 0 * phi], axis=1)
    np.testing.assert_allclose(res["inertial_force"], expect, atol=1e-12 * np.abs(expect).max())


@pytest.mark.parametrize("opts", OPTION_COMBOS, ids=OPTION_IDS)
def test_mirror_rule_equals_explicit_left_wing(opts):
    """Totals from the mirror rule equal an independent body-frame evaluation of the right
    wing plus the left wing built explicitly as its reflection."""
    r, c, e, dr = rm.example_wing(16)
    co = rm.example_coeffs()
    states = rm.fourier_states(co, 35.0, 16)
    body = rm.example_body()
    res = rm.reference_evaluate(
        r, c, e, dr, states=states, period=1 / 35.0, beta_r=0.06, k_L=1.2, k_D=0.9, **body, **opts
    )
    kw = dict(hinge_xz=body["hinge_xz"], states=states, beta_r=0.06, k_L=1.2, k_D=0.9, **opts)
    right = rm.single_wing_body_frame(r, c, e, dr, mirror=False, **kw)
    left = rm.single_wing_body_frame(r, c, e, dr, mirror=True, **kw)
    for k in right:
        tot = right[k] + left[k]
        np.testing.assert_allclose(res[k], tot, atol=1e-12 * np.abs(tot).max())
        # the explicit left wing is the mirror image of the right wing
        if k.startswith("force"):
            np.testing.assert_allclose(
                left[k], right[k] * [1, -1, 1], atol=1e-12 * np.abs(tot).max()
            )
        else:
            np.testing.assert_allclose(
                left[k], right[k] * [-1, 1, -1], atol=1e-12 * np.abs(tot).max()
            )
    # both-wing totals: no side force, no roll or yaw moment
    assert np.all(res["force"][:, 1] == 0) and np.all(res["moment"][:, [0, 2]] == 0)


def test_totals_have_the_mirror_structure():
    """Both-wing totals are (2 F_x, 0, 2 F_z) and (0, 2 M_y, 0) of the right wing's values."""
    r, c, e, dr = rm.example_wing(12)
    co = rm.example_coeffs()
    n, N, beta_r = 25.0, 8, 0.04
    states = rm.fourier_states(co, n, N)
    body = rm.example_body()
    res = rm.reference_evaluate(r, c, e, dr, states=states, period=1 / n, beta_r=beta_r, **body)
    right = rm.single_wing_body_frame(
        r, c, e, dr, hinge_xz=body["hinge_xz"], states=states, beta_r=beta_r
    )
    for k in ("force_translational", "force_rotational", "force_added_mass"):
        np.testing.assert_allclose(res[k], right[k] * [2, 0, 2], atol=1e-12 * np.abs(res[k]).max())
    for k in ("moment_translational", "moment_rotational", "moment_added_mass"):
        np.testing.assert_allclose(res[k], right[k] * [0, 2, 0], atol=1e-12 * np.abs(res[k]).max())


def test_inertial_force_and_power_average_to_zero():
    r, c, e, dr = rm.example_wing(20)
    co = rm.example_coeffs()
    res = rm.reference_evaluate(
        r,
        c,
        e,
        dr,
        states=rm.fourier_states(co, 40.0, 128),
        period=1 / 40.0,
        beta_r=0.08,
        **rm.example_body(),
    )
    Fi = res["inertial_force"]
    assert np.abs(Fi.mean(axis=0)).max() < 1e-10 * np.abs(Fi).max()
    assert abs(res["inertial_power"].mean()) < 1e-10 * res["mean_abs_inertial_power"]
    assert res["mean_abs_inertial_power"] > 0


def test_inertial_power_is_rate_of_kinetic_energy():
    """P_inr = d/dt (1/2 sum dm |v|^2), checked by differencing the kinetic energy."""
    r, c, e, dr = rm.example_wing(20)
    co = rm.example_coeffs()
    n, beta_r = 30.0, 0.05
    m_w = rm.example_body()["wing_mass"]
    dm = m_w / np.sum(c * dr) * c * dr

    def ke(t):
        s = {
            k: tuple(float(v) for v in rm.fourier_eval(co[k], n, t))
            for k in ("beta", "phi", "theta")
        }
        _, dR, _ = rm.wing_rotation(beta_r, s["beta"], s["phi"], s["theta"])
        v = r[:, None] * (dR @ rm.YHAT)[None, :]
        return 2 * 0.5 * np.sum(dm * np.sum(v * v, axis=1))

    N = 16
    res = rm.reference_evaluate(
        r,
        c,
        e,
        dr,
        states=rm.fourier_states(co, n, N),
        period=1 / n,
        beta_r=beta_r,
        **rm.example_body(),
    )
    h = 1e-7
    t = np.arange(N) / (n * N)
    fd = np.array([(ke(ti + h) - ke(ti - h)) / (2 * h) for ti in t])
    np.testing.assert_allclose(res["inertial_power"], fd, atol=1e-6 * np.abs(fd).max())


def test_trim_factors_scale_only_translational_force():
    r, c, e, dr = rm.example_wing(10)
    states = rm.fourier_states(rm.example_coeffs(), 25.0, 8)
    kw = dict(states=states, period=0.04, beta_r=0.0, **rm.example_body())
    a = rm.reference_evaluate(r, c, e, dr, k_L=1.0, k_D=1.0, **kw)
    bL = rm.reference_evaluate(r, c, e, dr, k_L=2.0, k_D=0.0, **kw)
    bD = rm.reference_evaluate(r, c, e, dr, k_L=0.0, k_D=2.0, **kw)
    np.testing.assert_allclose(
        bL["force_translational"] + bD["force_translational"],
        2 * a["force_translational"],
        atol=1e-14 * np.abs(a["force_translational"]).max(),
    )
    np.testing.assert_array_equal(a["force_rotational"], bL["force_rotational"])
    np.testing.assert_array_equal(a["force_added_mass"], bD["force_added_mass"])


def test_power_airflow_switch_only_matters_without_spanwise_flow():
    """``power_airflow`` changes only the power terms, and only when spanwise flow is removed."""
    r, c, e, dr = rm.example_wing(12)
    states = rm.fourier_states(rm.example_coeffs(), 25.0, 16)
    kw = dict(states=states, period=0.04, beta_r=0.03, **rm.example_body())
    for sw in ("kept", "removed"):
        full = rm.reference_evaluate(r, c, e, dr, spanwise_flow=sw, power_airflow="full", **kw)
        model = rm.reference_evaluate(r, c, e, dr, spanwise_flow=sw, power_airflow="model", **kw)
        for k in ("force", "moment", "inertial_force", "inertial_power", "parasite_power"):
            np.testing.assert_array_equal(full[k], model[k])
        same = np.array_equal(full["profile_power"], model["profile_power"])
        assert same == (sw == "kept")
        assert (full["Re"] == model["Re"]) == (sw == "kept")
    # with spanwise flow kept, "full" equals the kept model's power
    kept = rm.reference_evaluate(r, c, e, dr, spanwise_flow="kept", **kw)
    removed = rm.reference_evaluate(r, c, e, dr, spanwise_flow="removed", **kw)
    np.testing.assert_array_equal(kept["profile_power"], removed["profile_power"])
    assert kept["Re"] == removed["Re"]
