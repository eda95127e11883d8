"""The wingbeat-resolved simulation: a falling body in closed form, the two integrators against
each other, the averaged model's growth rates (the averaging theorem), divergence, the
controller, and the written trajectory read back."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import mothbem as mb
from mothbem.dynamics.derivatives import LATERAL, LONGITUDINAL
from mothbem.dynamics.inertia import moth_inertia

from .conftest import flat


def _no_air(integrator):
    # the wings flap in (almost) no air and have no mass: the body falls freely
    moth = mb.example_moth().replace(
        body=mb.Body(mass=1.5e-3, wing_mass=0.0, length=0.045, hinge=(0.01, -0.003))
    )
    kin = flat(1.0)
    air = mb.Constants(rho=1e-30)
    return mb.simulate(
        moth,
        kin,
        wingbeats=3,
        constants=air,
        integrator=integrator,
        start="mean",
        body_drag=False,
    ), kin


@pytest.mark.parametrize("integrator", ["collocation", "solve_ivp"])
def test_a_body_without_air_falls_in_closed_form(integrator):
    sim, kin = _no_air(integrator)
    g = mb.Constants().g
    t = sim.t
    np.testing.assert_allclose(sim.state[:, 0], 1.0, atol=1e-12)  # u stays
    np.testing.assert_allclose(sim.state[:, 1], g * t, rtol=1e-9, atol=1e-12)  # w = g t
    np.testing.assert_allclose(sim.state[:, 2], 0.0, atol=1e-12)  # no moment
    np.testing.assert_allclose(sim.state[:, 3], kin.mean("chi"), atol=1e-12)
    np.testing.assert_allclose(sim.position[:, 0], t, rtol=1e-9, atol=1e-12)  # x = u t
    # z = g t^2 / 2, the trapezoidal path's error is g dt^2 / 12 per step, summed: g t dt^2/12
    dt = t[1] - t[0]
    np.testing.assert_allclose(sim.position[:, 2], 0.5 * g * t**2, rtol=0, atol=g * t[-1] * dt**2)
    assert sim.status == "ok" and sim.wingbeats == 3


def test_the_two_integrators_agree(moth, forward_trim):
    # independent integrators: the collocation at 512 phases and scipy's RK45 (rtol 1e-7)
    a = mb.simulate(moth, forward_trim, wingbeats=1, n_samples=512)
    b = mb.simulate(
        moth, forward_trim, wingbeats=1, n_samples=512, integrator="solve_ivp", rtol=1e-7
    )
    scale = np.array([1.0, 1.0, 10.0, 0.1])  # m/s, m/s, rad/s, rad: the changes' size
    np.testing.assert_allclose(a.state[-1] / scale, b.state[-1] / scale, rtol=0, atol=2e-3)
    np.testing.assert_allclose(a.wingbeat_mean / scale, b.wingbeat_mean / scale, rtol=0, atol=2e-3)


def _growth(moth, trim, n_samples, wingbeats=5, amplitude=1e-3):
    """Per-wingbeat growth factor of each mode: start along its eigenvector (real part, the
    largest non-dimensional component ``amplitude``), subtract the unperturbed run, project the
    wingbeat means on the mode's left eigenvector, and take the mean factor over wingbeats 1 to
    ``wingbeats``."""
    s = mb.stability(moth, trim, n_samples=n_samples)
    ref = mb.simulate(moth, trim, wingbeats=wingbeats + 1, n_samples=n_samples)
    left = np.linalg.inv(s.eigenvectors)
    out = {}
    for m in s.modes:
        if m.name.startswith("lateral"):
            continue  # the simulation is longitudinal
        i = int(np.argmin(np.abs(s.eigenvalues - m.eigenvalue)))
        v = np.array([m.shape[x] for x in LONGITUDINAL])
        pert = dict(zip(LONGITUDINAL, (amplitude * v.real).tolist()))
        sim = mb.simulate(
            moth, trim, wingbeats=wingbeats + 1, n_samples=n_samples, perturbation=pert
        )
        c = (sim.wingbeat_mean - ref.wingbeat_mean) @ left[i][:4]
        factor = abs(c[wingbeats] / c[1]) ** (1.0 / (wingbeats - 1))
        out[m.name] = (factor, float(np.exp(m.eigenvalue.real * s.wingbeat_period)), m)
    return out


@pytest.mark.parametrize("which", ["hover_trim", "forward_trim"])
def test_averaging_theorem(moth, which, request):
    # issue 22 point 3: for each mode resolved over wingbeats (its time to half or double at
    # least one wingbeat, |Re(lambda)| T <= ln 2), the simulated growth per wingbeat matches
    # exp(Re(lambda) T) within 10 %; the averaged model uses the simulation's phases
    trim = request.getfixturevalue(which)
    growth = _growth(moth, trim, n_samples=128)
    resolved = 0
    for name, (factor, expected, m) in growth.items():
        if abs(m.eigenvalue.real) * m.wingbeat_period > np.log(2):
            continue
        resolved += 1
        assert factor == pytest.approx(expected, rel=0.10), name
    assert resolved >= 2


def test_divergence_is_reported_at_a_bound(moth, forward_trim):
    sim = mb.simulate(
        moth, forward_trim, wingbeats=30, perturbation={"q": 1.0}, bounds={"chi": 0.2}
    )
    assert sim.status == "diverged" and "pitch attitude" in sim.message
    assert sim.wingbeats < 30 and np.all(np.isfinite(sim.state))
    assert np.abs(sim.state[:, 3] - forward_trim.best.kinematics.mean("chi")).max() <= 0.2


def test_controller(moth, hover_trim):
    seen = []

    def nothing(mean):
        seen.append(mean["wingbeat"])
        return {}

    a = mb.simulate(moth, hover_trim, wingbeats=3, controller=nothing)
    b = mb.simulate(moth, hover_trim, wingbeats=3)
    np.testing.assert_array_equal(a.state, b.state)
    assert seen == [0, 1]
    # more stroke amplitude: more lift, the moth climbs (w more negative) than without
    c = mb.simulate(moth, hover_trim, wingbeats=3, controller=lambda mean: {"phi_pp": 0.2})
    assert c.wingbeat_mean[-1, 1] < b.wingbeat_mean[-1, 1] - 1e-3
    with pytest.raises(mb.InputError, match="unknown"):
        mb.simulate(moth, hover_trim, wingbeats=2, controller=lambda mean: {"chi_mean": 0.1})


def test_csv_round_trip(tmp_path, moth, hover_trim):
    import pandas as pd

    sim = mb.simulate(moth, hover_trim, wingbeats=2, perturbation={"u": 0.05})
    path = tmp_path / "trajectory.csv"
    sim.to_pandas().to_csv(path)
    # pandas' round-trip parser: its default parser was an ulp off in pandas 2.0
    back = pd.read_csv(path, index_col="t_s", float_precision="round_trip")
    np.testing.assert_allclose(back.index.to_numpy(), sim.t, rtol=1e-15)
    np.testing.assert_allclose(
        back[["u_m_s", "w_m_s", "q_rad_s", "chi_rad"]].to_numpy(), sim.state, rtol=1e-15
    )
    fig = sim.plot(tmp_path / "response.png")
    assert (tmp_path / "response.png").stat().st_size > 0 and fig.axes


def test_bad_input(moth, hover_trim):
    with pytest.raises(mb.InputError, match="perturbation"):
        mb.simulate(moth, hover_trim, wingbeats=2, perturbation={"yaw": 0.1})
    with pytest.raises(mb.InputError, match="wingbeats"):
        mb.simulate(moth, hover_trim, wingbeats=0)
    with pytest.raises(mb.InputError, match="integrator"):
        mb.simulate(moth, hover_trim, wingbeats=1, integrator="euler")


def test_six_dof_flight_without_lateral_disturbance_is_the_longitudinal(moth, forward_trim):
    # a lateral state named at 0 flies six degrees of freedom with each wing in its own
    # airflow; the mirror-image airflow keeps the lateral states at 0 and the longitudinal
    # ones on the longitudinal flight's path (the fast kernel's mirror rule)
    pert = {"u": 0.02, "q": 0.5}
    a = mb.simulate(moth, forward_trim, wingbeats=3, perturbation=pert)
    b = mb.simulate(moth, forward_trim, wingbeats=3, perturbation={**pert, "v": 0.0})
    assert b.states == ("u", "w", "q", "chi", "v", "p", "r", "roll") and a.states == LONGITUDINAL
    scale = np.array([1.0, 1.0, 10.0, 0.1])
    np.testing.assert_allclose(b.state[:, :4] / scale, a.state / scale, rtol=0, atol=1e-9)
    assert np.all(b.state[:, 4:] == 0.0) and np.all(b.position[:, 1] == 0.0)
    frame = b.to_pandas()
    assert {"v_m_s", "roll_rad", "y_m"} <= set(frame.columns)


@pytest.mark.parametrize("which", ["hover_trim", "forward_trim"])
def test_averaging_theorem_lateral(moth, which, request):
    # issue 22 point 3 for the lateral modes: started along a lateral mode's eigenvector, the
    # six-degree-of-freedom flight's wingbeat means grow per wingbeat as exp(Re(lambda) T)
    # within 10 %. The theorem needs every mode of the block slow against the wingbeat; the
    # example's own lateral fast subsidence halves in a tenth of a wingbeat (docs/dynamics.md
    # section 8), so the check flies a moth with 100 times its moments of inertia, whose
    # lateral modes all take more than a wingbeat
    trim = request.getfixturevalue(which)
    moments = moth_inertia(moth, trim.best.kinematics).moments
    heavy = dataclasses.replace(
        moth, body=dataclasses.replace(moth.body, inertia=tuple(100.0 * x for x in moments))
    )
    n, wingbeats, amplitude = 128, 5, 1e-3
    s = mb.stability(heavy, trim, n_samples=n)
    ref = mb.simulate(heavy, trim, wingbeats=wingbeats + 1, n_samples=n, perturbation={"v": 0.0})
    left = np.linalg.inv(s.eigenvectors)
    lateral = [m for m in s.modes if m.name.startswith("lateral")]
    assert len(lateral) == 3
    for m in lateral:
        assert abs(m.eigenvalue.real) * m.wingbeat_period <= np.log(2)  # resolved
        i = int(np.argmin(np.abs(s.eigenvalues - m.eigenvalue)))
        v = np.array([m.shape[x] for x in LATERAL])
        pert = dict(zip(LATERAL, (amplitude * v.real).tolist()))
        sim = mb.simulate(heavy, trim, wingbeats=wingbeats + 1, n_samples=n, perturbation=pert)
        c = (sim.wingbeat_mean - ref.wingbeat_mean) @ left[i]
        factor = abs(c[wingbeats] / c[1]) ** (1.0 / (wingbeats - 1))
        expected = float(np.exp(m.eigenvalue.real * s.wingbeat_period))
        assert factor == pytest.approx(expected, rel=0.10), m.name
