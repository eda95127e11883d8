"""Exact local sensitivities against central differences of the kernel's own values.

The differences are taken through :func:`mothbem.evaluate_batch` (the kernel's value path,
which shares no code with the forward mode) by moving each parameter as the trim does
(:meth:`Kinematics.with_mean_pp`, ``replace(n=...)``, the trim factors, and
:meth:`Aerodynamics.with_coefficients`). The model has kinks (a strip's lift changes sides as
its flow crosses the plate's normal), so a difference is compared only where it has converged:
where two step sizes agree.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import mothbem as mb
from mothbem.exceptions import InputError
from mothbem.sensitivities.local import DEFAULT_WRT, OUTPUTS, Sensitivity

MOTH = mb.example_moth()
KIN = mb.example_kinematics()
ROWS = ["eps1", "eps2", "eps3", "F_x", "F_z", "M_y", "P_total"]


def values_at(kin, name, x, k_L=1.0, k_D=1.0, aero=None):
    """The compared outputs with parameter ``name`` set to ``x``, by the kernel's value path."""
    kw = {"k_L": k_L, "k_D": k_D}
    if name in ("k_L", "k_D"):
        kw[name] = x
    elif name in ("n", "beta_r"):
        kin = kin.replace(**{name: x})
    elif name in mb.Aerodynamics.coefficient_names():
        aero = (aero or mb.Aerodynamics.manduca()).with_coefficients({name: x})
    else:
        var, kind = name.rsplit("_", 1)
        kin = kin.with_mean_pp(var, **{kind: x})
    out = mb.evaluate_batch(MOTH, [kin], aerodynamics=aero, **kw)
    f, m = out.force_mean[0], out.moment_mean[0]
    return np.concatenate([out.residuals[0], [f[0], f[2], m[1], out.power["total"][0]]])


def central(kin, name, x0, h, **kw):
    return (values_at(kin, name, x0 + h, **kw) - values_at(kin, name, x0 - h, **kw)) / (2 * h)


def check_against_differences(s, kin, rel=1e-6, **kw):
    """Every converged difference agrees with the exact derivative; most are converged."""
    rows = [OUTPUTS.index(r) for r in ROWS]
    scale = np.maximum(np.abs(s.jacobian[rows]).max(axis=1), 1e-12)
    compared = 0
    for j, name in enumerate(s.names):
        x0 = s.point[j]
        h = 1e-6 * max(1.0, abs(x0))
        coarse, fine = central(kin, name, x0, h, **kw), central(kin, name, x0, h / 4, **kw)
        converged = np.abs(coarse - fine) <= 1e-7 * scale
        exact = s.jacobian[rows, j]
        bad = converged & (np.abs(exact - fine) > rel * scale)
        assert not bad.any(), (name, np.array(ROWS)[bad], exact[bad], fine[bad])
        compared += int(converged.sum())
    assert compared >= 0.6 * len(ROWS) * len(s.names)


def test_default_parameters_are_the_trims_twelve_and_match_differences():
    s = mb.sensitivity(MOTH, KIN)
    assert s.names == DEFAULT_WRT and len(s.names) == 12
    assert "chi_pp" not in s.names and "beta_pp" not in s.names
    assert s.jacobian.shape == (len(OUTPUTS), 12)
    check_against_differences(s, KIN)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    n=st.floats(20.0, 32.0),
    phi_pp=st.floats(1.6, 2.2),
    alpha_mean=st.floats(1.2, 1.7),
    theta_mean=st.floats(-0.1, 0.1),
    k_L=st.floats(0.7, 1.3),
    k_D=st.floats(0.6, 1.8),
)
def test_random_kinematics_match_differences(n, phi_pp, alpha_mean, theta_mean, k_L, k_D):
    kin = (
        KIN.replace(n=n)
        .with_mean_pp("phi", pp=phi_pp)
        .with_mean_pp("alpha", mean=alpha_mean)
        .with_mean_pp("theta", mean=theta_mean)
    )
    wrt = ["n", "beta_r", "beta_mean", "phi_pp", "alpha_mean", "alpha_pp", "chi_pp", "k_L", "k_D"]
    s = mb.sensitivity(MOTH, kin, wrt=wrt, k_L=k_L, k_D=k_D)
    check_against_differences(s, kin, k_L=k_L, k_D=k_D)


def test_aerodynamic_coefficients_match_differences():
    wrt = ["C_R", "C_L.sin_cos", "C_D.sin3", "added_mass.translational", "added_mass.pitch"]
    s = mb.sensitivity(MOTH, KIN, wrt=wrt + ["phi_mean"])
    check_against_differences(s, KIN)
    # nothing but the aerodynamic force and moment depends on them
    for out in ("P_total", "P_inertial", "F_inertial_z", "F_body_x"):
        assert np.all(s.jacobian[OUTPUTS.index(out), :5] == 0.0)


def test_arrays_are_read_only_copies():
    s = mb.sensitivity(MOTH, KIN, wrt=["n", "phi_pp"])
    for a in (s.point, s.values, s.jacobian):
        with pytest.raises(ValueError, match="read-only"):
            a[0] = 1.0
    point = np.array([1.0, 2.0])
    t = Sensitivity(s.names, point, s.outputs, s.values, s.jacobian)
    point[0] = 5.0
    assert t.point[0] == 1.0


def test_general_polars_and_model_switches_match_differences():
    aero = mb.Aerodynamics.dickinson_1999()
    opts = mb.ModelOptions(pitch_rate="exact", spanwise_flow="removed", added_mass="as_printed")
    wrt = ["n", "phi_pp", "alpha_mean"]
    s = mb.sensitivity(MOTH, KIN, wrt=wrt, aerodynamics=aero, options=opts)
    rows = [OUTPUTS.index(r) for r in ROWS[:6]]
    for j, name in enumerate(s.names):
        x0 = s.point[j]
        h = 1e-6 * max(1.0, abs(x0))

        def at(x, name=name):
            kin = (
                KIN.replace(n=x)
                if name == "n"
                else KIN.with_mean_pp(name.rsplit("_", 1)[0], **{name.rsplit("_", 1)[1]: x})
            )
            o = mb.evaluate_batch(MOTH, [kin], aerodynamics=aero, options=opts)
            f, m = o.force_mean[0], o.moment_mean[0]
            return np.concatenate([o.residuals[0], [f[0], f[2], m[1]]])

        fd = (at(x0 + h) - at(x0 - h)) / (2 * h)
        scale = np.abs(s.jacobian[rows]).max(axis=1)
        assert np.all(np.abs(s.jacobian[rows, j] - fd) <= 1e-5 * scale), name


def test_elasticities_table_and_item():
    s = mb.sensitivity(MOTH, KIN, wrt=["n", "phi_pp", "phi_mean"])
    i, j = OUTPUTS.index("F_z"), s.names.index("n")
    assert s.elasticities[i, j] == pytest.approx(s.jacobian[i, j] * KIN.n / s.values[i])
    assert s["F_z", "n"] == s.jacobian[i, j]
    assert s.values[OUTPUTS.index("F_z")] == pytest.approx(
        mb.evaluate(MOTH, KIN).force_mean[2], rel=1e-12
    )
    t = s.table()
    assert list(t.columns) == ["n", "phi_pp", "phi_mean"] and list(t.index) == list(OUTPUTS)
    assert t.loc["F_z", "n"] == s.jacobian[i, j]
    e = s.table("elasticity")
    assert e.loc["F_z", "n"] == pytest.approx(s.elasticities[i, j])
    assert "Sensitivity(20 outputs x 3 parameters" in repr(s)
    with pytest.raises(KeyError, match="phi_pp"):
        s["F_z", "theta_pp"]
    with pytest.raises(InputError, match="kind"):
        s.table("hessian")


def test_forward_speed_condition_is_the_kinematics_at_that_speed():
    a = mb.sensitivity(MOTH, KIN, wrt=["n", "k_L"], condition=1.5)
    b = mb.sensitivity(MOTH, KIN.with_forward_speed(1.5), wrt=["n", "k_L"])
    np.testing.assert_array_equal(a.jacobian, b.jacobian)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"wrt": ["phi_amplitude"]}, r"unknown parameter\(s\) \['phi_amplitude'\]; known: \['n'"),
        ({"wrt": ["wagner.scale"]}, "enters nonlinearly"),
        ({"wrt": ["n", "n"]}, "each parameter once"),
        ({"wrt": []}, "at least one"),
        ({"condition": "hover"}, "condition must be 'recorded' or a forward speed"),
        ({"k_L": float("nan")}, "k_L"),
        ({"n_samples": 0}, "n_samples"),
    ],
)
def test_bad_input_names_the_parameter(kwargs, match):
    with pytest.raises(InputError, match=match):
        mb.sensitivity(MOTH, KIN, **kwargs)


def test_not_kinematics():
    with pytest.raises(InputError, match="kin must be a mothbem.Kinematics"):
        mb.sensitivity(MOTH, KIN.sample(64))
