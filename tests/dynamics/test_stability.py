"""The linear model: A from the derivatives and the inertia, the modes' numbers from the
eigenvalues, a TrimResult's settings, the warning off equilibrium, tables and figures."""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest

import mothbem as mb
from mothbem.dynamics.derivatives import body_derivatives
from mothbem.exceptions import NotEquilibriumWarning


def test_system_matrix_is_the_equations_of_motion(moth, forward_trim):
    s = mb.stability(moth, forward_trim)
    best = forward_trim.best
    d = body_derivatives(moth, best.kinematics, k_L=best.k_L, k_D=best.k_D)
    m, iyy = s.inertia.mass, s.inertia.I_yy
    lon, lat = d.jacobian[:, :4], d.jacobian[:, 4:]
    expected = np.zeros((8, 8))
    expected[:4, :4] = [lon[0] / m, lon[2] / m, lon[4] / iyy, [0.0, 0.0, 1.0, 0.0]]
    # lateral: m (v' + u r) = Y; [[Ixx, Ixz], [Ixz, Izz]] (p', r') = (L, N); roll' = p, with
    # the body-long principal moments turned by the mean body angle into the frame
    chi = best.kinematics.mean("chi")
    ixx, _, izz = s.inertia.moments
    c, sn = math.cos(chi), math.sin(chi)
    j = np.array(
        [[c * c * ixx + sn * sn * izz, -c * sn * (ixx - izz)],
         [-c * sn * (ixx - izz), sn * sn * ixx + c * c * izz]]
    )  # fmt: skip
    expected[4, 4:] = lat[1] / m
    expected[4, 6] -= best.kinematics.mean("u")
    expected[5:7, 4:] = np.linalg.inv(j) @ lat[[3, 5]]
    expected[7, 5] = 1.0
    np.testing.assert_allclose(s.A, expected, rtol=1e-12, atol=1e-12 * np.abs(s.A).max())
    assert s.states == ("u", "w", "q", "chi", "v", "p", "r", "roll")
    assert np.all(s.B[4:] == 0.0) and s.controllable <= 4
    # A v = lambda v for each eigenpair
    for lam, v in zip(s.eigenvalues, s.eigenvectors.T):
        np.testing.assert_allclose(s.A @ v, lam * v, atol=1e-9 * np.abs(s.A).max())
    assert s.equilibrium and np.all(np.abs(s.residuals) <= 0.01)
    assert s.settings["k_L"] == best.k_L and s.settings["body_drag"] is True


def test_modes_numbers_from_their_eigenvalues(moth, hover_trim):
    s = mb.stability(moth, hover_trim)
    t = s.wingbeat_period
    longitudinal = [m for m in s.modes if not m.name.startswith("lateral")]
    assert len(longitudinal) == 3  # at hover: an oscillatory pair and two real modes
    for m in s.modes:
        lam = m.eigenvalue
        if m.kind == "oscillatory":
            assert m.period == pytest.approx(2 * math.pi / abs(lam.imag), rel=1e-14)
            assert m.in_wingbeats(m.period) == pytest.approx(m.period / t, rel=1e-14)
        if lam.real > 0:
            assert m.time_to_double == pytest.approx(math.log(2) / lam.real, rel=1e-14)
            assert m.time_to_half is None
        else:
            assert m.time_to_half == pytest.approx(math.log(2) / -lam.real, rel=1e-14)
        # the shape is the eigenvector, largest non-dimensional component 1
        v = np.array([m.shape.get(x, 0.0) for x in s.states])
        np.testing.assert_allclose(
            s.A @ v, lam * v, atol=1e-9 * np.abs(s.A).max() * np.abs(v).max()
        )
        scales = np.array([s.reference.state_scale(x) for x in s.states])
        assert np.abs(v / scales).max() == pytest.approx(1.0, rel=1e-12)
    names = [m.name for m in longitudinal]
    assert names == ["oscillatory", "fast subsidence", "slow subsidence"]
    text = repr(s)
    for name in names:
        assert name in text
    assert "controllable rank 4/8" in text and "lateral oscillatory" in text


def test_nondimensional_derivatives_and_reference(moth, hover_trim):
    s = mb.stability(moth, hover_trim)
    kin = hover_trim.best.kinematics
    u_ref = 2 * kin.pp("phi") * kin.n * moth.wing.r2
    c = moth.wing.mean_chord
    q = 0.5 * mb.Constants().rho * u_ref**2 * 2 * moth.wing.area
    assert s.reference.speed == pytest.approx(u_ref, rel=1e-14)
    assert s.nondimensional["X_u"] == pytest.approx(s.derivatives["X_u"] * u_ref / q, rel=1e-12)
    assert s.nondimensional["M_q"] == pytest.approx(
        s.derivatives["M_q"] * (u_ref / c) / (q * c), rel=1e-12
    )
    assert s.nondimensional["Z_chi"] == pytest.approx(s.derivatives["Z_chi"] / q, rel=1e-12)


def test_control_and_controllability(moth, forward_trim):
    s = mb.stability(moth, forward_trim)
    best = forward_trim.best
    sens = mb.sensitivity(
        moth, best.kinematics, wrt=["phi_pp", "alpha_mean"], k_L=best.k_L, k_D=best.k_D
    )
    # the control derivatives are the aerodynamic ones plus the body drag's (mb.sensitivity's
    # own outputs, exact): F_x + F_body_x
    for name in ("phi_pp", "alpha_mean"):
        fx = sens["F_x", name] + sens["F_body_x", name]
        assert s.control[name]["X"] == pytest.approx(fx, rel=1e-9)
        assert s.control[name]["M"] == pytest.approx(sens["M_y", name], rel=1e-9)
    j = list(s.control).index("phi_pp")
    assert s.B[2, j] == pytest.approx(s.control["phi_pp"]["M"] / s.inertia.I_yy, rel=1e-14)
    assert s.controllable == 4


def test_trim_result_and_explicit_arguments_agree(moth, forward_trim):
    best = forward_trim.best
    a = mb.stability(moth, forward_trim)
    b = mb.stability(moth, best.kinematics, k_L=best.k_L, k_D=best.k_D)
    np.testing.assert_allclose(a.A, b.A, rtol=1e-12)


def test_not_an_equilibrium_warns_and_shows_residuals(moth):
    kin = mb.example_kinematics()
    with pytest.warns(NotEquilibriumWarning, match="eps"):
        s = mb.stability(moth, kin)
    assert not s.equilibrium and "NOT an equilibrium" in repr(s)
    r = mb.evaluate(moth, kin)
    fx = r.force_mean[0] + r.body_drag.mean(axis=0)[0]
    assert s.residuals[0] == pytest.approx(fx / moth.weight(), rel=1e-9)
    assert issubclass(NotEquilibriumWarning, mb.MothbemWarning)


def test_tables_json_and_plot(tmp_path, moth, forward_trim):
    s = mb.stability(moth, forward_trim)
    modes = s.to_pandas()
    assert list(modes.index) == [m.name for m in s.modes]
    der = s.table("derivatives")
    assert der.loc["X_u", "value"] == s.derivatives["X_u"]
    assert set(der["method"]) == {"exact"}
    assert der.loc["Y_v", "unit"] == "N per m/s" and der.loc["N_r", "unit"] == "N m per rad/s"
    assert set(s.table("control").columns) == {"X", "Z", "M"}
    with pytest.raises(mb.InputError, match="kind"):
        s.table("nope")
    text = json.dumps(s.as_dict())
    back = json.loads(text)
    np.testing.assert_array_equal(np.array(back["A"]), s.A)
    fig = s.plot(tmp_path / "modes.png")
    assert (tmp_path / "modes.png").stat().st_size > 0 and len(fig.axes) == 2


def test_bad_input(moth):
    with pytest.raises(mb.InputError, match="moth"):
        mb.stability("moth", mb.example_kinematics())
    with pytest.raises(mb.InputError, match="kinematics"):
        mb.stability(moth, {"u": 1.0})
    with pytest.raises(mb.InputError, match="condition"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            mb.stability(moth, mb.example_kinematics(), condition="fast")
