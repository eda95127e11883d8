"""Agreement of mothbem's public API with the independent numpy oracle.

Every time series and wingstroke mean of :func:`mothbem.evaluate` is compared with
:func:`reference_model.reference_evaluate` (written from docs/model.md alone) on random but
physically sensible moths and kinematics, for all eight combinations of the three model
switches and for both entry paths (Fourier :class:`mothbem.Kinematics` and
:class:`mothbem.SampledKinematics`). Tolerances are relative to each signal's scale:
``|lib - ref| <= 1e-9 * max|ref|``.

Run with ``-s`` to see the largest relative differences observed per quantity. Set the
environment variable ``MOTHBEM_ORACLE_EXAMPLES`` (default 10) for more hypothesis examples per
test, e.g. ``MOTHBEM_ORACLE_EXAMPLES=200 pytest -s tests/test_reference_agreement.py``.

The reference's ``power_airflow`` default (``"full"``: with ``spanwise_flow="removed"`` the
power estimates still use the complete airflow, so the switch changes only the aerodynamic
forces) is the convention these tests pin.
"""

from __future__ import annotations

import itertools
import math
import os
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tests.oracle import reference_model as rm

mb = pytest.importorskip("mothbem")
if not hasattr(mb, "evaluate"):  # pragma: no cover - library still being built
    pytest.skip("mothbem.evaluate is not available yet", allow_module_level=True)

TOL = 1e-9
N_SAMPLES = 64
OPTION_COMBOS = [
    dict(added_mass=a, pitch_rate=p, spanwise_flow=s)
    for a, p, s in itertools.product(
        ("potential_flow", "as_printed"), ("planar", "exact"), ("kept", "removed")
    )
]
OPTION_IDS = ["-".join(o.values()) for o in OPTION_COMBOS]

#: largest |lib - ref| / scale seen per quantity, printed at the end of the module
MAX_REL: dict[str, float] = {}

N_EXAMPLES = int(os.environ.get("MOTHBEM_ORACLE_EXAMPLES", "10"))
SETTINGS = settings(
    max_examples=N_EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)


@pytest.fixture(scope="module", autouse=True)
def _report_max_differences():
    yield
    if MAX_REL:
        width = max(len(k) for k in MAX_REL)
        print("\nlargest relative differences, library vs reference:")
        for k in sorted(MAX_REL):
            print(f"  {k:<{width}}  {MAX_REL[k]:.3e}")


# --------------------------------------------------------------------------- strategies


def _f(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def _series(draw, a0, harm, a1=None, b1=None):
    """Seven coefficients: mean in a0, harmonics in +-harm, optional ranges for a1 and b1."""
    co = [draw(_f(*a0))] + [draw(_f(-harm, harm)) for _ in range(6)]
    if a1 is not None:
        co[1] = draw(_f(*a1))
    if b1 is not None:
        co[4] = draw(_f(*b1))
    return co


@st.composite
def kinematics_coeffs(draw):
    """Table S6-like magnitudes (rad, m/s)."""
    return {
        "chi": _series(draw, (0.2, 0.8), 0.05),
        "beta": _series(draw, (0.3, 1.2), 0.05),
        "phi": _series(draw, (0.2, 0.6), 0.1, a1=(0.6, 1.2)),
        "theta": _series(draw, (-0.1, 0.1), 0.08),
        "alpha": _series(draw, (1.1, 1.5), 0.1, b1=(-0.8, -0.4)),
        "u": _series(draw, (0.0, 3.0), 0.2),
        "w": _series(draw, (-0.3, 0.3), 0.1),
    }


@st.composite
def wings(draw):
    """Random tapered wings: equal-width strips, chords 5-25 mm, 0 <= e <= c."""
    ns = draw(st.integers(20, 48))
    R = draw(_f(0.02, 0.06))
    c_root = draw(_f(0.008, 0.025))
    c_tip = draw(_f(0.005, c_root))
    bump = draw(_f(-0.004, 0.004))
    f0 = draw(_f(0.0, 1.0))
    f1 = draw(_f(-0.5, 0.5))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    dr = R / ns
    r = (np.arange(ns) + 0.5) * dr
    x = r / R
    c = c_root + (c_tip - c_root) * x + bump * np.sin(np.pi * x)
    c = np.clip(c * (1 + 0.1 * rng.uniform(-1, 1, ns)), 0.005, 0.025)
    frac = np.clip(f0 + f1 * x + 0.05 * rng.uniform(-1, 1, ns), 0.0, 1.0)
    e = frac * c
    return r, c, e, np.full(ns, dr)


@st.composite
def moths(draw):
    mass = draw(_f(0.5e-3, 3e-3))
    return dict(
        wing=draw(wings()),
        mass=mass,
        wing_mass=mass * draw(_f(0.02, 0.08)),
        body_length=draw(_f(0.015, 0.05)),
        hinge_xz=(draw(_f(-0.01, 0.01)), draw(_f(-0.01, 0.01))),
    )


@st.composite
def cases(draw):
    return dict(
        moth=draw(moths()),
        coeffs=draw(kinematics_coeffs()),
        n=draw(_f(10.0, 70.0)),
        beta_r=draw(_f(-0.1, 0.1)),
        k_L=draw(_f(0.5, 2.0)),
        k_D=draw(_f(0.5, 2.0)),
    )


# --------------------------------------------------------------------------- helpers


def build_moth(m):
    r, c, e, _ = m["wing"]
    wing = mb.Wing.from_strips(r, c, e)
    body = mb.Body(
        mass=m["mass"],
        wing_mass=m["wing_mass"],
        length=m["body_length"],
        hinge=tuple(m["hinge_xz"]),
    )
    return mb.Moth(wing=wing, body=body)


def run_reference(case, states, period, opts, phi_pp=None):
    m = case["moth"]
    r, c, e, dr = m["wing"]
    return rm.reference_evaluate(
        r,
        c,
        e,
        dr,
        mass=m["mass"],
        wing_mass=m["wing_mass"],
        body_length=m["body_length"],
        hinge_xz=m["hinge_xz"],
        states=states,
        period=period,
        beta_r=case["beta_r"],
        k_L=case["k_L"],
        k_D=case["k_D"],
        phi_pp=phi_pp,
        **opts,
    )


def _record(name, value):
    if not math.isnan(value):
        MAX_REL[name] = max(MAX_REL.get(name, 0.0), value)


def check_array(name, lib, ref, scale=None, tol=TOL):
    """``|lib - ref| <= tol * scale`` elementwise, scale = max|ref| unless given."""
    lib = np.asarray(lib, dtype=float)
    ref = np.asarray(ref, dtype=float)
    assert lib.shape == ref.shape, f"{name}: shape {lib.shape} != {ref.shape}"
    if np.all(np.isnan(ref)):
        assert np.all(np.isnan(lib)), f"{name}: expected NaN (undefined), got {lib}"
        return
    if scale is None:
        scale = float(np.max(np.abs(ref)))
    diff = float(np.max(np.abs(lib - ref))) if lib.size else 0.0
    if scale > 0:
        _record(name, diff / scale)
    else:
        _record(name + " (abs)", diff)
    assert diff <= tol * scale + 1e-300, (
        f"{name}: max |lib - ref| = {diff:.3e}, scale {scale:.3e}, "
        f"relative {diff / scale if scale else float('inf'):.3e}"
    )


def check_scalar(name, lib, ref, scale=None, tol=TOL):
    lib = float(lib)
    ref = float(ref)
    if math.isnan(ref):
        assert math.isnan(lib), f"{name}: expected NaN (undefined), got {lib}"
        return
    scale = abs(ref) if scale is None else scale
    diff = abs(lib - ref)
    _record(name, diff / scale if scale > 0 else diff)
    assert diff <= tol * scale + 1e-300, (
        f"{name}: lib {lib!r} vs ref {ref!r}, relative {diff / scale if scale else diff:.3e}"
    )


def compare(res, ref, *, check_t=True):
    """Compare every output of an EvaluationResult with the reference dict."""
    if check_t:
        check_array("t", res.t, ref["t"])
    check_array("force", res.force, ref["force"])
    check_array("moment", res.moment, ref["moment"])
    check_array(
        "force_mean", res.force_mean, ref["force"].mean(axis=0), scale=np.abs(ref["force"]).max()
    )
    check_array(
        "moment_mean",
        res.moment_mean,
        ref["moment"].mean(axis=0),
        scale=np.abs(ref["moment"]).max(),
    )
    for comp in ("translational", "rotational", "added_mass"):
        cres = res.components[comp]
        check_array(f"{comp}.force", cres.force, ref["force_" + comp])
        check_array(f"{comp}.moment", cres.moment, ref["moment_" + comp])
        if hasattr(cres, "force_mean"):
            check_array(
                f"{comp}.force_mean",
                cres.force_mean,
                ref["force_" + comp].mean(axis=0),
                scale=np.abs(ref["force_" + comp]).max(),
            )
            check_array(
                f"{comp}.moment_mean",
                cres.moment_mean,
                ref["moment_" + comp].mean(axis=0),
                scale=np.abs(ref["moment_" + comp]).max(),
            )
    check_array("inertial_force", res.inertial_force, ref["inertial_force"])
    check_array("inertial_power", res.inertial_power, ref["inertial_power"])
    check_scalar(
        "mean_abs_inertial_power", res.mean_abs_inertial_power, ref["mean_abs_inertial_power"]
    )
    p = res.power
    check_scalar("power.profile", p.profile, ref["P_profile"])
    check_scalar("power.induced", p.induced, ref["P_induced"])
    check_scalar(
        "power.parasite", p.parasite, ref["P_parasite"], scale=max(abs(ref["P_parasite"]), 1e-300)
    )
    check_scalar("power.total", p.total, ref["P_total"])
    check_scalar("power.induced_speed", p.induced_speed, ref["V_ind"])
    check_scalar("power.reynolds", p.reynolds, ref["Re"])
    # optional extras of the library's result, compared when present
    if hasattr(p, "induced_speed_hover"):
        check_scalar("power.induced_speed_hover", p.induced_speed_hover, ref["V_ind0"])
    if hasattr(p, "cd_profile"):
        check_scalar("power.cd_profile", p.cd_profile, ref["CD_pro"])
    if hasattr(p, "profile_lift"):
        check_scalar("power.profile_lift", p.profile_lift, ref["F_up"])
    if hasattr(p, "mean_abs_inertial"):
        check_scalar("power.mean_abs_inertial", p.mean_abs_inertial, ref["mean_abs_inertial_power"])
    if hasattr(res, "profile_power"):
        check_array("profile_power", res.profile_power, ref["profile_power"])
    if hasattr(res, "parasite_power"):
        check_array(
            "parasite_power",
            res.parasite_power,
            ref["parasite_power"],
            scale=max(np.abs(ref["parasite_power"]).max(), 1e-300),
        )
    if hasattr(res, "speed_r2"):
        check_array("speed_r2", res.speed_r2, ref["speed_r2"])
    if hasattr(res, "alpha_e_r2"):
        # arccos is ill-conditioned near 0 and pi: compare cosines instead of angles; and only
        # where the airflow at r2 is more than rounding (at a reversal with no other motion it
        # is ~1e-17 m/s, and the direction of that rounding noise is no angle of attack)
        moving = np.asarray(ref["speed_r2"]) > 1e-9 * max(np.max(ref["speed_r2"]), 1e-300)
        check_array(
            "cos(alpha_e_r2)",
            np.cos(res.alpha_e_r2)[moving],
            np.cos(ref["alpha_e_r2"])[moving],
            scale=1.0,
        )
    if hasattr(res, "chi_e"):
        # chi_e is compared only where the body moves (at zero speed it is a convention)
        mask = ref["body_speed"] > 1e-9  # below, the "velocity" is rounding error
        check_array("chi_e", np.asarray(res.chi_e)[mask], ref["chi_e"][mask], scale=1.0)


def evaluate_both_paths(case, opts, n_samples=N_SAMPLES):
    """Reference and library for one case: Fourier path (whose phi_pp is the series' exact
    peak-to-peak, docs/model.md section 2) and sampled path (phi_pp over the samples)."""
    moth = build_moth(case["moth"])
    n = case["n"]
    states = rm.fourier_states(case["coeffs"], n, n_samples)
    ref = run_reference(case, states, 1.0 / n, opts)
    ref_f = run_reference(
        case, states, 1.0 / n, opts, phi_pp=rm.exact_peak_to_peak(case["coeffs"]["phi"], n)
    )
    options = mb.ModelOptions(**opts)
    kin = mb.Kinematics(n=n, beta_r=case["beta_r"], coeffs=case["coeffs"])
    res_f = mb.evaluate(
        moth, kin, k_L=case["k_L"], k_D=case["k_D"], n_samples=n_samples, options=options
    )
    t = rm.fourier_times(n, n_samples)
    skin = mb.SampledKinematics(t, 1.0 / n, case["beta_r"], states)
    res_s = mb.evaluate(moth, skin, k_L=case["k_L"], k_D=case["k_D"], options=options)
    return ref, res_f, res_s, ref_f


# --------------------------------------------------------------------------- tests


@pytest.mark.parametrize("opts", OPTION_COMBOS, ids=OPTION_IDS)
@SETTINGS
@given(case=cases())
def test_fourier_and_sampled_paths_agree_with_reference(opts, case):
    ref, res_f, res_s, ref_f = evaluate_both_paths(case, opts)
    compare(res_f, ref_f)
    compare(res_s, ref)


@st.composite
def arbitrary_states(draw, N):
    """Sampled states whose values and derivatives are drawn independently.

    They are not the derivatives of one another: every model term is a pointwise function of
    (x, dx, ddx), so this exercises each term separately. The values stay in the sensible
    ranges; the rates are of wingbeat magnitude.
    """
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    n = draw(_f(10.0, 70.0))
    om = 2 * np.pi * n
    ranges = {
        "chi": (0.2, 0.8, 0.3),
        "beta": (0.3, 1.2, 0.3),
        "phi": (-0.8, 1.5, 1.0),
        "theta": (-0.2, 0.2, 0.2),
        "alpha": (0.6, 2.5, 0.8),
        "u": (0.0, 3.0, 0.0),
        "w": (-0.3, 0.3, 0.0),
    }
    states = {}
    for k, (lo, hi, rate) in ranges.items():
        x = rng.uniform(lo, hi, N)
        dx = rate * om * rng.uniform(-1, 1, N)
        ddx = rate * om**2 * rng.uniform(-1, 1, N)
        states[k] = (x, dx, ddx)
    return n, states


@pytest.mark.parametrize("opts", OPTION_COMBOS, ids=OPTION_IDS)
@settings(
    max_examples=max(1, N_EXAMPLES // 2),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(m=moths(), ns=arbitrary_states(32), beta_r=_f(-0.1, 0.1), k_L=_f(0.5, 2.0), k_D=_f(0.5, 2.0))
def test_sampled_path_with_independent_derivatives(opts, m, ns, beta_r, k_L, k_D):
    n, states = ns
    case = dict(moth=m, beta_r=beta_r, k_L=k_L, k_D=k_D)
    N = states["phi"][0].shape[0]
    ref = run_reference(case, states, 1.0 / n, opts)
    skin = mb.SampledKinematics(rm.fourier_times(n, N), 1.0 / n, beta_r, states)
    res = mb.evaluate(build_moth(m), skin, k_L=k_L, k_D=k_D, options=mb.ModelOptions(**opts))
    compare(res, ref)


@SETTINGS
@given(case=cases())
def test_default_options_are_potential_flow_planar_kept(case):
    moth = build_moth(case["moth"])
    n = case["n"]
    states = rm.fourier_states(case["coeffs"], n, N_SAMPLES)
    ref = run_reference(
        case, states, 1.0 / n, {}, phi_pp=rm.exact_peak_to_peak(case["coeffs"]["phi"], n)
    )
    kin = mb.Kinematics(n=n, beta_r=case["beta_r"], coeffs=case["coeffs"])
    res = mb.evaluate(moth, kin, k_L=case["k_L"], k_D=case["k_D"], n_samples=N_SAMPLES)
    compare(res, ref)


def _example_case(**over):
    r, c, e, dr = rm.example_wing(30)
    case = dict(
        moth=dict(wing=(r, c, e, dr), **rm.example_body()),
        coeffs=rm.example_coeffs(),
        n=30.0,
        beta_r=0.05,
        k_L=1.1,
        k_D=0.9,
    )
    case.update(over)
    return case


@pytest.mark.parametrize("opts", OPTION_COMBOS, ids=OPTION_IDS)
def test_example_moth_at_higher_resolution(opts):
    """One fixed moth at N = 128 (a non-random, reproducible case)."""
    ref, res_f, res_s, ref_f = evaluate_both_paths(_example_case(), opts, n_samples=128)
    compare(res_f, ref_f)
    compare(res_s, ref)


@pytest.mark.parametrize("what", ["no_sweep", "vertical_stroke_plane"])
def test_undefined_induced_power_is_nan(what):
    co = rm.example_coeffs()
    if what == "no_sweep":
        co["phi"] = [0.4] + [0.0] * 6
    else:
        co["beta"] = [np.pi / 2 + 0.05] + [0.0] * 6
    case = _example_case(coeffs=co)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref, res_f, res_s, _ = evaluate_both_paths(case, OPTION_COMBOS[0])
    assert math.isnan(ref["P_induced"]) and math.isnan(ref["P_profile"])
    for res in (res_f, res_s):
        assert math.isnan(res.power.induced)
        assert math.isnan(res.power.profile)
        assert math.isnan(res.power.total)
        assert math.isnan(res.power.induced_speed)
        if hasattr(res, "profile_power"):
            assert np.all(np.isnan(res.profile_power))
        check_scalar("power.parasite", res.power.parasite, ref["P_parasite"])
        check_scalar("power.reynolds", res.power.reynolds, ref["Re"])
        check_array("force", res.force, ref["force"])


def test_hover_zero_body_speed():
    """u = w = 0: no parasite power, V_ind = 1.2 V_ind0."""
    co = rm.example_coeffs()
    co["u"] = [0.0] * 7
    co["w"] = [0.0] * 7
    ref, res_f, res_s, ref_f = evaluate_both_paths(_example_case(coeffs=co), OPTION_COMBOS[0])
    for res, r in ((res_f, ref_f), (res_s, ref)):
        compare(res, r)
        assert res.power.parasite == 0.0
