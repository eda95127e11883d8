"""The kernel against closed-form answers computed by hand in the tests (docs/model.md, 4-7).

Each expected value below is written from the SI's equations directly (coefficients [7]-[8],
forces [5], [13], [15]), not from the library's output.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import mothbem as mb

RHO = 1.184

# Most hand-made motions here do not sweep, so their induced power is (rightly) undefined.
pytestmark = pytest.mark.filterwarnings("ignore::mothbem.UndefinedPowerWarning")


def c_l(a: float) -> float:
    """SI [7] with explicit trigonometry."""
    return 1.552 * math.sin(a) * math.cos(a) + 1.725 * math.sin(a) ** 2 * math.cos(a)


def c_d(a: float) -> float:
    """SI [8] with explicit trigonometry."""
    return 0.0596 * math.sin(a) * math.cos(a) + 3.598 * math.sin(a) ** 3


def moth_with(wing: mb.Wing, hinge=(0.0, 0.0), mass=1.5e-3, wing_mass=0.0) -> mb.Moth:
    return mb.Moth(
        wing=wing, body=mb.Body(mass=mass, wing_mass=wing_mass, length=0.04, hinge=hinge)
    )


def snapshot(n: int = 4, **states) -> mb.SampledKinematics:
    """A motion frozen at one state, sampled n times (the model is quasi-steady)."""
    full = {v: 0.0 for v in mb.VARIABLES}
    full.update(states)
    return mb.SampledKinematics(np.arange(n) * 0.01 / n, 0.01, 0.0, full)


def constant_kinematics(**means) -> mb.Kinematics:
    coeffs = {v: 0.0 for v in mb.VARIABLES}
    coeffs.update(means)
    return mb.Kinematics(n=20.0, beta_r=0.0, coeffs=coeffs)


@pytest.mark.parametrize("alpha", [0.15, 0.5, 1.0, 1.4, 2.0, 2.7])
@pytest.mark.parametrize("speed", [0.5, 3.0])
def test_translating_flat_plate(alpha: float, speed: float) -> None:
    """A rectangle moving forward at U, no flapping: 1/2 rho C(alpha_r) U^2 S per wing.

    Wing frame = body frame (beta = phi = theta = 0). The air comes from ahead, V = (-U, 0, 0):
    alpha_e = alpha; for alpha > pi/2 the plate's forward end (its trailing edge) is low and
    the lift points down. Drag is along -x.
    """
    wing = mb.Wing.rectangle(0.05, 0.02, n_strips=50)
    res = mb.evaluate(moth_with(wing), constant_kinematics(alpha=alpha, u=speed))
    a_r = alpha if alpha <= math.pi / 2 else math.pi - alpha
    q = 0.5 * RHO * speed**2 * wing.area
    lift_up = 2 * q * c_l(a_r) * (1.0 if alpha < math.pi / 2 else -1.0)
    drag = 2 * q * c_d(a_r)
    expect = np.array([-drag, 0.0, -lift_up])
    np.testing.assert_allclose(res.force_mean, expect, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(
        res.components["translational"].force,
        np.tile(expect, (res.n_samples, 1)),
        rtol=1e-12,
        atol=1e-15,
    )
    np.testing.assert_allclose(res.components["rotational"].force_mean, 0.0, atol=1e-18)
    np.testing.assert_allclose(res.components["added_mass"].force_mean, 0.0, atol=1e-18)


@pytest.mark.parametrize("alpha", [0.3, 0.8, math.pi / 2, 1.2])
def test_revolving_wing(alpha: float) -> None:
    """A wing revolving at dphi/dt = -Omega (the downstroke direction) at fixed alpha, in still
    air: lift 1/2 rho C_L Omega^2 S r2^2 per wing (up), drag 1/2 rho C_D Omega^2 S r2^2 against
    the motion (-x at phi = 0), with S r2^2 = sum c r^2 dr of a tapered wing.

    Pitching moment about a hinge at the COM: the translational force acts on the quarter-chord
    line, d = e - c/4 ahead of the span axis along the chord b = (cos a, 0, -sin a); per wing
    M_y = sum d (b_z dF_x - b_x dF_z).
    """
    n = 80
    R = 0.045
    dr = R / n
    r = (np.arange(n) + 0.5) * dr
    c = 0.02 * (1 - 0.6 * r / R)
    e = 0.3 * c
    wing = mb.Wing.from_strips(r, c, e)
    omega = 2 * math.pi * 25.0 * 1.2
    res = mb.evaluate(moth_with(wing), snapshot(alpha=alpha, phi=(0.0, -omega, 0.0)))
    sr2 = np.sum(c * r**2 * dr)
    lift = 2 * 0.5 * RHO * c_l(alpha) * omega**2 * sr2
    drag = 2 * 0.5 * RHO * c_d(alpha) * omega**2 * sr2
    np.testing.assert_allclose(res.force_mean, [-drag, 0.0, -lift], rtol=1e-12, atol=1e-16)
    # strip by strip: lift and drag of strip i ~ c_i r_i^2
    per_strip_x = -0.5 * RHO * c_d(alpha) * omega**2 * c * r**2 * dr
    per_strip_z = -0.5 * RHO * c_l(alpha) * omega**2 * c * r**2 * dr
    d = e - c / 4
    bx, bz = math.cos(alpha), -math.sin(alpha)
    my = 2 * np.sum(d * (bz * per_strip_x - bx * per_strip_z))
    assert res.moment_mean[1] == pytest.approx(my, rel=1e-10, abs=1e-18)
    assert res.power.reynolds > 0
    # the SI's radius of the second moment: S r2^2 = sum c r^2 dr
    assert wing.area * wing.r2**2 == pytest.approx(sr2, rel=1e-13)


@pytest.mark.parametrize("alpha", [0.4, 1.0, 1.5])
@pytest.mark.parametrize("form", ["potential_flow", "as_printed"])
def test_pure_sweep_acceleration_added_mass(alpha: float, form: str) -> None:
    """Still air, wing at rest at phi = 0, angular acceleration phi'' = A: only added mass,
    (pi rho / 4) A sin(alpha) sum(r c^2 dr) per wing along -n = (sin a, 0, cos a) (it resists
    the acceleration toward -x_w). Both pitch-term forms agree when alpha_h'' = 0."""
    wing = mb.Wing.rectangle(0.05, 0.018, e=0.004, n_strips=60)
    acc = 3.0e4
    res = mb.evaluate(
        moth_with(wing),
        snapshot(alpha=alpha, phi=(0.0, 0.0, acc)),
        options=mb.ModelOptions(added_mass=form),
    )
    src2 = np.sum(wing.r * wing.c**2 * wing.dr)
    mag = 2 * math.pi * RHO / 4 * acc * math.sin(alpha) * src2
    expect = mag * np.array([math.sin(alpha), 0.0, math.cos(alpha)])
    np.testing.assert_allclose(res.force_mean, expect, rtol=1e-12)
    np.testing.assert_allclose(res.components["added_mass"].force_mean, expect, rtol=1e-12)
    assert np.abs(res.components["translational"].force_mean).max() == 0.0


def test_added_mass_pitch_term_forms() -> None:
    """Pure pitching acceleration alpha_h'' = Q at rest: potential flow gives
    (pi rho/4) Q sum(h c^2 dr) along -n; as printed, (pi rho/4) Q sum(c^3/4 dr)."""
    c, e = 0.02, 0.003
    wing = mb.Wing.rectangle(0.05, c, e=e, n_strips=40)
    q = 5.0e4
    alpha = 0.7
    n_minus = np.array([math.sin(alpha), 0.0, math.cos(alpha)])
    pf = mb.evaluate(moth_with(wing), snapshot(alpha=(alpha, 0.0, q)))
    pr = mb.evaluate(
        moth_with(wing), snapshot(alpha=(alpha, 0.0, q)), options=mb.ModelOptions.as_printed()
    )
    s = wing.area
    np.testing.assert_allclose(
        pf.force_mean, 2 * math.pi * RHO / 4 * q * (e - c / 2) * c**2 / c * s * n_minus, rtol=1e-12
    )
    np.testing.assert_allclose(
        pr.force_mean, 2 * math.pi * RHO / 4 * q * c**3 / 4 / c * s * n_minus, rtol=1e-12
    )


def test_rotational_force() -> None:
    """Translating at U with a pitch rate alpha' = w: the rotational force [13] adds
    rho C_R |V| c^2 alpha' dr n per strip, C_R = pi (0.75 - e/c), at V = U everywhere."""
    c, e, U, w = 0.02, 0.004, 2.0, 40.0
    wing = mb.Wing.rectangle(0.05, c, e=e, n_strips=30)
    alpha = 0.6
    res = mb.evaluate(moth_with(wing), snapshot(alpha=(alpha, w, 0.0), u=U))
    n_hat = np.array([-math.sin(alpha), 0.0, -math.cos(alpha)])
    expect = 2 * RHO * math.pi * (0.75 - e / c) * U * c**2 * w * wing.length * n_hat
    np.testing.assert_allclose(res.components["rotational"].force_mean, expect, rtol=1e-12)


def test_hinge_lever_arm() -> None:
    """A hinge at (x_l, z_l) adds l1 x F to the moment: for the translating plate (no
    moment of its own about the hinge beyond the quarter-chord term) M_y gains z F_x - x F_z."""
    wing = mb.Wing.rectangle(0.05, 0.02, n_strips=20)  # axis at the quarter chord: d = 0
    kin = constant_kinematics(alpha=0.5, u=2.0)
    at_com = mb.evaluate(moth_with(wing), kin)
    x, z = 0.006, -0.002
    moved = mb.evaluate(moth_with(wing, hinge=(x, z)), kin)
    f = at_com.force_mean
    assert abs(at_com.moment_mean[1]) < 1e-15
    assert moved.moment_mean[1] == pytest.approx(z * f[0] - x * f[2], rel=1e-12)


@pytest.mark.parametrize("code", ["AF", "AL", "HE", "PM"])
def test_inertial_means_vanish_and_lateral_terms_cancel(code: str) -> None:
    """Over a period the inertial force and signed inertial power average to zero (they are
    time derivatives of periodic momentum and kinetic energy); the mirror rule cancels F_y,
    M_x and M_z of both wings exactly."""
    moth = mb.example_moth()
    res = mb.evaluate(moth, mb.table_s6_kinematics(code))
    scale_f = np.abs(res.inertial_force).max()
    assert np.abs(res.inertial_force.mean(axis=0)).max() < 1e-10 * scale_f
    assert abs(res.inertial_power.mean()) < 1e-10 * res.mean_abs_inertial_power
    assert res.mean_abs_inertial_power > 0
    assert np.all(res.force[:, 1] == 0.0)
    assert np.all(res.moment[:, 0] == 0.0) and np.all(res.moment[:, 2] == 0.0)
    assert np.all(res.inertial_force[:, 1] == 0.0)


def test_inertial_force_of_a_revolving_wing_is_centripetal() -> None:
    """A wing revolving at constant rate in a horizontal stroke plane: each wing pulls its
    hinge outward with (m_w/S) Omega^2 sum(c r dr); the two cancel (F_y = 0), and the power is
    zero (speed constant). At phi = pi/2 the span points along -x_b, so the pull is along -x
    for each wing and adds up."""
    wing = mb.Wing.rectangle(0.05, 0.02, n_strips=40)
    m_w = 5e-5
    omega = 150.0
    moth = moth_with(wing, wing_mass=m_w)
    res = mb.evaluate(moth, snapshot(phi=(math.pi / 2, omega, 0.0), alpha=0.5))
    pull = m_w / wing.area * omega**2 * np.sum(wing.c * wing.r * wing.dr)
    np.testing.assert_allclose(res.inertial_force.mean(axis=0), [-2 * pull, 0, 0], rtol=1e-12)
    np.testing.assert_allclose(res.inertial_power, 0.0, atol=1e-15)


def test_inertial_power_is_rate_of_kinetic_energy() -> None:
    """Pure sweep phi(t) = Phi sin(2 pi n t): KE = 1/2 I phi'^2 with I = (m_w/S) sum(c r^2 dr)
    per wing, so P = d(KE)/dt = 2 I phi' phi'' for both wings."""
    wing = mb.Wing.rectangle(0.05, 0.02, n_strips=40)
    m_w = 4e-5
    n, amp = 30.0, 1.0
    kin = constant_kinematics(alpha=1.2)
    kin = kin.replace(n=n, coeffs={"phi": [0, 0, 0, 0, amp, 0, 0]})
    res = mb.evaluate(moth_with(wing, wing_mass=m_w), kin, n_samples=64)
    t = res.t
    w = 2 * math.pi * n
    dphi, ddphi = amp * w * np.cos(w * t), -amp * w * w * np.sin(w * t)
    inertia = m_w / wing.area * np.sum(wing.c * wing.r**2 * wing.dr)
    np.testing.assert_allclose(
        res.inertial_power,
        2 * inertia * dphi * ddphi,
        rtol=1e-10,
        atol=1e-12 * np.abs(res.inertial_power).max(),
    )
    mean_abs = np.mean(np.abs(2 * inertia * dphi * ddphi))
    assert res.mean_abs_inertial_power == pytest.approx(mean_abs, rel=1e-10)


def test_parasite_and_induced_power_by_hand() -> None:
    """Parasite power [41]-[47] and induced speed [38]-[39] from the formulas, by hand."""
    wing = mb.Wing.rectangle(0.048, 0.018, n_strips=50)
    body = mb.Body(mass=1.6e-3, wing_mass=4e-5, length=0.045, hinge=(0.0, 0.0))
    moth = mb.Moth(wing=wing, body=body)
    chi, beta, u, w = 0.4, 0.3, 2.0, -0.2
    kin = constant_kinematics(chi=chi, beta=beta, alpha=1.1, u=u, w=w)
    kin = kin.replace(coeffs={"phi": [0.2, 1.0, 0, 0, 0, 0, 0]})
    res = mb.evaluate(moth, kin)
    m_b = 1.6e-3 - 8e-5
    w_b = math.sqrt(6 * m_b / (math.pi * 0.045 * 1000.0))
    chi_e = chi + math.atan2(w, u)
    s_b = math.pi / 4 * 0.045 * w_b * math.cos(chi_e)
    p_par = 0.5 * RHO * (0.977 * chi_e**2 + 0.1) * s_b * math.hypot(u, w) ** 3
    assert res.power.parasite == pytest.approx(p_par, rel=1e-12)
    v0 = math.sqrt(1.6e-3 * 9.81 / (2 * RHO * 2.0 * 0.048**2 * math.cos(beta)))
    vb = math.hypot(u, w)
    vind = math.sqrt(-(vb**2) / 2 + math.sqrt((1.2 * v0) ** 4 + vb**4 / 4))
    assert res.power.induced_speed_hover == pytest.approx(v0, rel=1e-6)  # phi_pp sampled
    assert res.power.induced_speed == pytest.approx(vind, rel=1e-6)
    assert res.power.induced == pytest.approx(
        vind * (1.6e-3 * 9.81 - res.power.profile_lift), rel=1e-6
    )
    assert res.power.total == pytest.approx(
        res.power.induced + res.power.profile + res.power.parasite, rel=1e-12
    )
    assert res.power.per_kg["total"] == pytest.approx(res.power.total / 1.6e-3)


def test_no_sweep_leaves_induced_power_undefined_with_a_warning() -> None:
    """A wing that does not sweep has no Rankine-Froude induced speed: forces are still
    computed; induced and profile power are NaN with a warning."""
    wing = mb.Wing.rectangle(0.05, 0.02, n_strips=20)
    kin = constant_kinematics(alpha=0.5, u=2.0, beta=0.3)
    with pytest.warns(mb.UndefinedPowerWarning, match="undefined"):
        res = mb.evaluate(moth_with(wing), kin)
    assert np.isnan(res.power.induced) and np.isnan(res.power.profile)
    assert not res.power.induced_defined
    assert np.isfinite(res.power.parasite)
    assert np.all(np.isfinite(res.force))
    with pytest.warns(mb.UndefinedPowerWarning):
        batch = mb.evaluate_batch(moth_with(wing), [kin, kin])
    assert np.isnan(batch.power["induced"]).all()


@pytest.mark.parametrize(
    "opts",
    [
        mb.ModelOptions(),
        mb.ModelOptions.as_printed(),
        mb.ModelOptions(pitch_rate="exact", spanwise_flow="removed"),
    ],
)
def test_strip_forces_sum_to_the_components(opts) -> None:
    """Per-strip forces (right wing) summed over the strips, x and z doubled, are the both-wing
    components; lift is perpendicular to drag strip by strip (drag lies along the airflow)."""
    moth = mb.example_moth(n_strips=40)
    kin = mb.table_s6_kinematics("HL")
    sf = mb.strip_forces(moth, kin, k_L=0.9, k_D=1.3, n_samples=64, options=opts)
    res = mb.evaluate(moth, kin, k_L=0.9, k_D=1.3, n_samples=64, options=opts)
    both = np.array([2.0, 0.0, 2.0])
    for name, per_strip in (
        ("translational", sf.translational),
        ("rotational", sf.rotational),
        ("added_mass", sf.added_mass),
    ):
        total = per_strip.sum(axis=1) * both
        scale = np.abs(res.components[name].force).max()
        np.testing.assert_allclose(total, res.components[name].force, atol=1e-11 * scale)
    dots = np.einsum("nsk,nsk->ns", sf.lift, sf.drag)
    mags = np.linalg.norm(sf.lift, axis=2) * np.linalg.norm(sf.drag, axis=2)
    assert np.all(np.abs(dots) <= 1e-9 * mags + 1e-30)
    assert sf.alpha_e.shape == (64, 40) and np.all((sf.alpha_e >= 0) & (sf.alpha_e <= np.pi))


def test_strip_forces_of_a_translating_plate() -> None:
    """Each strip of the translating rectangle carries 1/2 rho C(alpha) U^2 c dr."""
    wing = mb.Wing.rectangle(0.05, 0.02, n_strips=10)
    alpha, U = 0.5, 2.0
    sf = mb.strip_forces(moth_with(wing), constant_kinematics(alpha=alpha, u=U), n_samples=4)
    q = 0.5 * RHO * U**2 * wing.c * wing.dr
    np.testing.assert_allclose(sf.lift[0, :, 2], -q * c_l(alpha), rtol=1e-12)
    np.testing.assert_allclose(sf.drag[0, :, 0], -q * c_d(alpha), rtol=1e-12)
    np.testing.assert_allclose(sf.alpha_e, alpha, rtol=1e-12)
