"""Exact local sensitivities against central differences of the kernel's own values.

The differences are taken through :func:`mothbem.evaluate_batch` (the kernel's value path,
which shares no code with the forward mode) by moving each parameter as the trim does
(:meth:`Kinematics.with_mean_pp`, ``replace(n=...)``, the trim factors, and
:meth:`Aerodynamics.with_coefficients`). The model has jumps and kinks (a strip's lift changes
sides as its flow crosses the plate's normal), which a difference must not straddle: the fixed
points compare a difference where two step sizes agree; the random test compares every
derivative, with the central difference or, past a jump on one side, a one-sided one.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import mothbem as mb
from mothbem.exceptions import InputError
from mothbem.sensitivities.local import DEFAULT_WRT, OUTPUTS, POWER_OUTPUTS_UNDEFINED, Sensitivity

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
    elif name in (aero or mb.Aerodynamics.manduca()).coefficients():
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


#: Rows that are the mean of a time derivative of a periodic quantity (the wings' momentum,
#: their kinetic energy): 0 analytically at every point, so their derivatives are 0 too.
ZERO_MEAN = ("F_inertial_x", "F_inertial_y", "F_inertial_z", "P_inertial")


def batch_outputs(bm):
    """:data:`OUTPUTS` (but :data:`ZERO_MEAN`, NaN) of each item of a batch, (20, B)."""
    f, m, p = bm.force_mean, bm.moment_mean, bm.power
    cols = [bm.residuals[:, 0], bm.residuals[:, 1], bm.residuals[:, 2]]
    cols += [f[:, 0], f[:, 1], f[:, 2], m[:, 0], m[:, 1], m[:, 2]]
    cols += [np.full(len(bm), np.nan)] * 3 + [bm.body_drag_mean[:, k] for k in range(3)]
    cols += [np.full(len(bm), np.nan), p["profile"], p["induced"], p["parasite"], p["total"]]
    return np.array(cols)


def moved(kin, name, x, k_L, k_D):
    """``kin``, ``k_L``, ``k_D`` with trim unknown ``name`` set to ``x``, as the trim does."""
    if name in ("k_L", "k_D"):
        return kin, (x if name == "k_L" else k_L), (x if name == "k_D" else k_D)
    if name in ("n", "beta_r"):
        return kin.replace(**{name: x}), k_L, k_D
    var, kind = name.rsplit("_", 1)
    return kin.with_mean_pp(var, **{kind: x}), k_L, k_D


def differences(kin, s, k_L, k_D, h=1e-7):
    """Central, forward and backward differences (the one-sided ones of second order) of every
    output in every parameter of ``s``, from one batch by the kernel's value path: (3, 20, P),
    and the outputs at the point. The step is ``h max(1, |x|)``."""
    steps = h * np.maximum(1.0, np.abs(s.point))
    cases = [(kin, k_L, k_D)]
    for name, x0, d in zip(s.names, s.point, steps):
        cases += [moved(kin, name, x0 + k * d, k_L, k_D) for k in (-2, -1, 1, 2)]
    bm = mb.evaluate_batch(
        MOTH, [c[0] for c in cases], np.array([c[1] for c in cases]), [c[2] for c in cases]
    )
    y = batch_outputs(bm)
    y0, ym2, ym1, yp1, yp2 = y[:, :1], y[:, 1::4], y[:, 2::4], y[:, 3::4], y[:, 4::4]
    central = (yp1 - ym1) / (2 * steps)
    forward = (-3 * y0 + 4 * yp1 - yp2) / (2 * steps)
    backward = (3 * y0 - 4 * ym1 + ym2) / (2 * steps)
    return np.stack([central, forward, backward]), y0[:, 0]


def _f(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def series(draw, a0, harm, lead):
    """Seven Fourier coefficients: ``a0`` in its range, the first sine harmonic ``b1`` in
    ``lead`` (away from 0: every angle has a waveform, so each p-p is a parameter), the other
    five harmonics in ``+-harm``."""
    co = [draw(_f(*a0))] + [draw(_f(-harm, harm)) for _ in range(6)]
    co[4] = draw(_f(*lead))
    return co


@st.composite
def points(draw):
    """Random Table S6-like kinematics, every harmonic drawn, in ranges where the model is
    smooth and defined (phi sweeps, the stroke plane short of vertical, alpha near 90 deg),
    and trim factors."""
    table = [
        draw(series((0.3, 0.8), 0.02, (0.01, 0.04))),  # chi
        draw(series((0.3, 0.8), 0.02, (0.01, 0.04))),  # beta
        draw(series((0.2, 0.5), 0.1, (-0.15, -0.02))),  # phi (its a1 below)
        draw(series((-0.1, 0.1), 0.06, (-0.1, -0.03))),  # theta
        draw(series((1.2, 1.6), 0.1, (-0.8, -0.4))),  # alpha
        draw(series((0.5, 2.5), 0.05, (-0.05, 0.05))),  # u
        draw(series((-0.3, 0.3), 0.05, (-0.05, 0.05))),  # w
    ]
    table[2][1] = draw(_f(0.7, 1.1))  # the stroke
    kin = mb.Kinematics.from_array(draw(_f(20.0, 32.0)), draw(_f(-0.1, 0.1)), table)
    return kin, draw(_f(0.7, 1.3)), draw(_f(0.6, 1.8))


# About 0.1 s an example: one sensitivity and one batch of 57 evaluations.
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(point=points())
def test_random_kinematics_every_derivative_matches_differences(point):
    kin, k_L, k_D = point
    wrt = [*DEFAULT_WRT, "chi_pp", "beta_pp"]  # every trim unknown: no series is constant
    s = mb.sensitivity(MOTH, kin, wrt=wrt, k_L=k_L, k_D=k_D)
    fd, y = differences(kin, s, k_L, k_D)
    # Tolerance: 1e-6 of the row's largest derivative, for the order of the kernel's sums and
    # the truncation of the differences (h^2 times a third derivative, ~1e-14 at h = 1e-7),
    # plus 4e-8 |y|, over four times the rounding of a difference (eps |y| / h = 2.2e-9 |y|
    # central, up to four times that one-sided). A wrong derivative misses it by orders of
    # magnitude. The strip lift changes sides discontinuously where a strip's flow crosses
    # the plate's normal, and the model has kinks (docs/model.md 11); a difference across a
    # jump is off by ~jump / h. So each derivative must match the central difference or,
    # where a jump or kink lies within 2 h on one side, the one-sided difference of the other
    # side. Measured on 1000 random examples (HYPOTHESIS_PROFILE=explore): the central
    # difference alone missed in 11, this rule in none (at h = 1e-6: 105 and 7).
    compared = [i for i, o in enumerate(OUTPUTS) if o not in ZERO_MEAN]
    exact = s.jacobian[compared]
    tol = 1e-6 * np.abs(exact).max(axis=1, keepdims=True) + 4e-8 * np.abs(y[compared, None])
    ok = (np.abs(fd[:, compared] - exact) <= tol).any(axis=0)
    assert ok.all(), [(OUTPUTS[compared[i]], s.names[j]) for i, j in zip(*np.nonzero(~ok))]
    weight = MOTH.body.mass * 9.81
    for o in ZERO_MEAN:  # the analytic 0, to the rounding of terms of size m g
        assert np.all(np.abs(s.jacobian[OUTPUTS.index(o)]) <= 1e-12 * weight), o


def test_aerodynamic_coefficients_match_differences():
    wrt = ["C_R", "C_L.sin_cos", "C_D.sin3", "added_mass.translational", "added_mass.pitch"]
    s = mb.sensitivity(MOTH, KIN, wrt=wrt + ["phi_mean"])
    check_against_differences(s, KIN)
    # nothing but the aerodynamic force and moment depends on them
    for out in ("P_total", "P_inertial", "F_inertial_z", "F_body_x"):
        assert np.all(s.jacobian[OUTPUTS.index(out), :5] == 0.0)


def test_wagner_scale_matches_differences():
    # the delay's scale enters nonlinearly; its exact derivative is the per-sample slope of
    # the Wagner factor (as the calibration uses it): against central differences in it
    aero = mb.Aerodynamics(wagner=True, wagner_scale=1.3)
    s = mb.sensitivity(MOTH, KIN, wrt=["wagner.scale", "C_L.sin_cos", "n"], aerodynamics=aero)
    assert s.point[0] == 1.3
    fd = central(KIN, "wagner.scale", 1.3, 1e-6, aero=aero)
    exact = s.jacobian[[OUTPUTS.index(r) for r in ROWS], 0]
    # rounding eps |y| / h ~ 2e-10 |y|, truncation h^2 times a third derivative ~ 1e-12:
    # within 1e-7 of the largest
    assert np.all(np.abs(exact - fd) <= 1e-7 * np.abs(exact).max()), (exact, fd)
    assert abs(s["eps2", "wagner.scale"]) > 1e-3  # the delay does move the lift
    assert s["P_total", "wagner.scale"] == 0.0  # the model's powers ignore the coefficients
    check_against_differences(s, KIN, aero=aero)


def test_undefined_power_warns_and_keeps_the_forces():
    kin = KIN.with_mean_pp("phi", pp=0.0)  # no sweep: no actuator disc, no induced power
    wrt = ["n", "alpha_mean", "theta_mean", "k_L", "k_D"]
    with pytest.warns(mb.UndefinedPowerWarning, match="induced and profile power are undef"):
        s = mb.sensitivity(MOTH, kin, wrt=wrt)
    assert s.settings["power_defined"] is False
    bad = [OUTPUTS.index(o) for o in POWER_OUTPUTS_UNDEFINED]
    assert np.all(np.isnan(s.values[bad])) and np.all(np.isnan(s.jacobian[bad]))
    good = [i for i, o in enumerate(OUTPUTS) if o not in POWER_OUTPUTS_UNDEFINED]
    assert np.all(np.isfinite(s.values[good])) and np.all(np.isfinite(s.jacobian[good]))
    with pytest.warns(mb.UndefinedPowerWarning):  # the value path says the same
        fd, y = differences(kin, s, 1.0, 1.0)
    rows = [i for i in good if OUTPUTS[i] not in ZERO_MEAN]
    exact = s.jacobian[rows]
    # the tolerance of the random test below
    tol = 1e-6 * np.abs(exact).max(axis=1, keepdims=True) + 4e-8 * np.abs(y[rows, None])
    assert (np.abs(fd[:, rows] - exact) <= tol).any(axis=0).all()
    assert np.abs(s["F_z", "n"]) > 1e-6  # the forces are there to compare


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


def test_an_output_at_rounding_level_has_no_elasticity():
    # the wings' mean inertial force is zero over a periodic wingstroke: what the sum leaves
    # (about 1e-18 N beside aerodynamic forces of 1e-2 N) has no relative change
    s = mb.sensitivity(MOTH, KIN, wrt=["n", "phi_pp"])
    forces = [i for i, o in enumerate(OUTPUTS) if o.startswith("F_")]
    big = max(abs(s.values[i]) for i in forces)
    for name in ("F_inertial_x", "F_inertial_z"):
        i = OUTPUTS.index(name)
        assert abs(s.values[i]) <= 1e-12 * big  # the premise: noise of a zero sum
        assert np.isnan(s.elasticities[i]).all(), name
    # by hand: the floor is 1e-12 of the largest of the outputs' kind
    vals = np.zeros(len(OUTPUTS))
    i_fx, i_mx, i_fb = OUTPUTS.index("F_x"), OUTPUTS.index("M_x"), OUTPUTS.index("F_body_x")
    vals[i_fx], vals[i_fb], vals[i_mx] = 2.0, 1.5e-12, 1.5e-12  # F_body_x: 0.75e-12 of F_x
    jac = np.ones((len(OUTPUTS), 1))
    t = dataclasses.replace(s, names=("n",), point=np.array([3.0]), values=vals, jacobian=jac)
    assert t.elasticities[i_fx, 0] == pytest.approx(3.0 / 2.0)
    assert np.isnan(t.elasticities[i_fb, 0])  # below the forces' floor
    assert t.elasticities[i_mx, 0] == pytest.approx(3.0 / 1.5e-12)  # the largest moment


def test_forward_speed_condition_is_the_kinematics_at_that_speed():
    a = mb.sensitivity(MOTH, KIN, wrt=["n", "k_L"], condition=1.5)
    b = mb.sensitivity(MOTH, KIN.with_forward_speed(1.5), wrt=["n", "k_L"])
    np.testing.assert_array_equal(a.jacobian, b.jacobian)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"wrt": ["phi_amplitude"]}, r"unknown parameter\(s\) \['phi_amplitude'\]; known: \['n'"),
        ({"wrt": ["wagner.scale"]}, r"'wagner.scale' needs the Wagner delay on"),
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
    with pytest.raises(InputError, match="kinematics must be a mothbem.Kinematics"):
        mb.sensitivity(MOTH, KIN.sample(64))


def test_output_names_are_the_kernels_after_the_residuals():
    """OUTPUTS (Python) puts the three residuals before the kernel's own 17 outputs, by name
    and in the kernel's order (rust/src/tangent.rs OUTPUTS), which the rows are read by."""
    from mothbem.equilibrium.problem import parameter_directions
    from mothbem.model.evaluation import mean_jacobian

    kin = mb.example_kinematics()
    table = np.array(kin.as_array())
    pp = np.array([kin.pp(v) for v in ("chi", "beta", "phi", "alpha", "theta")])
    jac = mean_jacobian(
        mb.example_moth(n_strips=20), table, kin.n, kin.beta_r,
        parameter_directions(table, pp, ["k_L"]), n_samples=16,
    )  # fmt: skip
    assert OUTPUTS[:3] == ("eps1", "eps2", "eps3")
    assert list(OUTPUTS[3:]) == list(jac["outputs"])
    # the residuals are read from rows 0, 2, 4 of the kernel's: F_x, F_z, M_y
    assert [OUTPUTS[3 + i] for i in (0, 2, 4)] == ["F_x", "F_z", "M_y"]


def test_body_states_match_central_differences():
    # wrt the body's motion (docs/model.md section 12): u and chi by mb.evaluate of shifted
    # kinematics (the fast kernel path), v and roll by mean_jacobian's values at +-h of the
    # body motion (each wing in its own airflow); q's column against the sampled states whose
    # chi' and beta' carry it is tests/dynamics/test_derivatives.py's
    from mothbem.model.evaluation import mean_jacobian

    moth, kin = mb.example_moth(), mb.example_kinematics()
    s = mb.sensitivity(moth, kin, wrt=["u", "v", "chi", "roll", "q"])
    rows = [OUTPUTS.index(n) for n in ("F_x", "F_y", "F_z", "M_x", "M_y", "M_z")]

    def evaluated(k):
        r = mb.evaluate(moth, k)
        return np.concatenate([r.force_mean, r.moment_mean])

    def shifted(d, **shift):
        c = kin.coeffs
        return kin.replace(
            coeffs={v: c[v] + np.r_[x * d, 0, 0, 0, 0, 0, 0] for v, x in shift.items()}
        )

    def body(b):
        dirs = {"dcoeffs": np.zeros((1, 7, 7)), "dn": np.ones(1)}
        dirs.update({k: np.zeros(1) for k in ("dbeta_r", "dk_L", "dk_D")})
        raw = mean_jacobian(moth, np.array(kin.as_array()), kin.n, kin.beta_r, dirs, body=b)
        return np.asarray(raw["values"])[:6]

    h = 1e-6
    fd = {
        "u": (evaluated(shifted(h, u=1)) - evaluated(shifted(-h, u=1))) / (2 * h),
        "chi": (evaluated(shifted(h, chi=1, beta=-1)) - evaluated(shifted(-h, chi=1, beta=-1)))
        / (2 * h),
        "v": (body({"v": h}) - body({"v": -h})) / (2 * h),
        "roll": (body({"roll": h}) - body({"roll": -h})) / (2 * h),
    }
    scale = np.abs(s.jacobian[rows]).max()
    for name, want in fd.items():
        got = s.jacobian[rows, s.names.index(name)]
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-6 * scale, err_msg=name)
    assert s.point[s.names.index("u")] == pytest.approx(kin.mean("u"))
    assert s.point[s.names.index("v")] == 0.0
    with pytest.raises(InputError, match="unknown parameter"):
        mb.sensitivity(moth, kin, wrt=["yaw"])
