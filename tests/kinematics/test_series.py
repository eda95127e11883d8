"""Fourier kinematics: the Rust sampler, the numpy series and the two entry paths agree."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import mothbem as mb
from mothbem import _core
from mothbem.conventions import fourier

coef = st.lists(st.floats(-1.0, 1.0), min_size=7, max_size=7)


@settings(max_examples=40, deadline=None)
@given(
    rows=st.lists(coef, min_size=7, max_size=7), n=st.floats(1.0, 80.0), beta_r=st.floats(-0.2, 0.2)
)
def test_rust_sampler_matches_direct_series(rows, n, beta_r) -> None:
    """States sampled in Rust equal x(t), x'(t), x''(t) written out term by term here."""
    table = np.array(rows)
    N = 32
    got = _core.sample_fourier(table, n, beta_r, N)
    t = np.arange(N) / (n * N)
    for v in range(7):
        a = table[v]
        x = np.full(N, a[0])
        dx = np.zeros(N)
        ddx = np.zeros(N)
        for k in (1, 2, 3):
            w = 2 * math.pi * k * n
            ak, bk = a[k], a[3 + k]
            x += ak * np.cos(w * t) + bk * np.sin(w * t)
            dx += w * (-ak * np.sin(w * t) + bk * np.cos(w * t))
            ddx += -w * w * (ak * np.cos(w * t) + bk * np.sin(w * t))
        scale = 1 + np.abs(table[v]).sum() * (2 * math.pi * 3 * n) ** 2
        np.testing.assert_allclose(got[v, 0], x, atol=1e-12 * scale)
        np.testing.assert_allclose(got[v, 1], dx, atol=1e-12 * scale)
        np.testing.assert_allclose(got[v, 2], ddx, atol=1e-12 * scale)
        np.testing.assert_allclose(fourier.series(a, n, t, 2), ddx, atol=1e-12 * scale)


def test_fourier_and_sampled_paths_agree() -> None:
    """The same motion entered as Fourier coefficients and as sampled states gives the same
    forces (two sampling implementations: Rust and numpy). Induced and profile power differ
    slightly: the Fourier path uses the series' exact phi_pp, the sampled path the samples'."""
    moth = mb.example_moth(n_strips=50)
    kin = mb.table_s6_kinematics("HL")
    a = mb.evaluate(moth, kin, n_samples=64)
    b = mb.evaluate(moth, kin.sample(64))
    np.testing.assert_allclose(a.t, b.t, rtol=1e-15)
    for name in ("force", "moment", "inertial_force", "inertial_power", "parasite_power"):
        x, y = getattr(a, name), getattr(b, name)
        np.testing.assert_allclose(x, y, atol=1e-11 * np.abs(x).max())
    assert a.power.parasite == pytest.approx(b.power.parasite, rel=1e-11)
    assert a.power.total == pytest.approx(b.power.total, rel=1e-3)
    pp_samples = np.ptp(kin("phi", a.t))
    assert kin.pp("phi") >= pp_samples
    v0_ratio = a.power.induced_speed_hover / b.power.induced_speed_hover
    assert v0_ratio == pytest.approx(np.sqrt(pp_samples / kin.pp("phi")), rel=1e-9)


def test_peak_to_peak_and_setting_mean_pp() -> None:
    """p-p of 0.3 cos + 0.4 sin is 2 * 0.5; setting mean and p-p rescales the harmonics."""
    a = [0.2, 0.3, 0, 0, 0.4, 0, 0]
    assert fourier.peak_to_peak(a) == pytest.approx(1.0, abs=1e-12)
    kin = mb.Kinematics(n=10.0, beta_r=0.0, coeffs={**{v: 0.0 for v in mb.VARIABLES}, "phi": a})
    new = kin.with_mean_pp("phi", mean=0.5, pp=2.0)
    np.testing.assert_allclose(new.coeffs["phi"], [0.5, 0.6, 0, 0, 0.8, 0, 0], atol=1e-12)
    # a waveform with harmonics: p-p by brute force on a fine grid
    b = [0.1, 0.8, -0.1, 0.05, 0.3, 0.2, -0.02]
    t = np.linspace(0, 1, 200001)
    x = fourier.series(b, 1.0, t)
    assert fourier.peak_to_peak(b) == pytest.approx(x.max() - x.min(), abs=1e-9)
    assert mb.table_s6_kinematics("AF").pp("chi") == pytest.approx(
        math.radians(mb.table_s4("AF")["chi_pp"]), abs=math.radians(0.01)
    )


def _dense_extrema(c: np.ndarray, lo: float = 0.0, hi: float = 1.0, m: int = 1 << 20):
    """Independent reference: min and max of each series (rows of ``c``) on a grid of ``m``
    points, and the grid's worst error ``max|x''| (h / 2)^2 / 2`` (``h`` the spacing)."""
    s = lo + (hi - lo) * np.arange(m + 1) / m
    k = 2.0 * np.pi * np.arange(1, 4)
    ph = np.multiply.outer(s, k)  # (m + 1, 3)
    x = c[:, :1] + c[:, 1:4] @ np.cos(ph).T + c[:, 4:] @ np.sin(ph).T
    curv = np.abs(c[:, 1:]) @ np.concatenate([k, k]) ** 2
    return x.min(axis=1), x.max(axis=1), curv * ((hi - lo) / m / 2) ** 2 / 2


def test_extremum_and_peak_to_peak_match_a_dense_grid() -> None:
    """fourier.extremum is the one extremum (and p-p) of a series: against a 2^20-point grid it
    is never below the grid's value and above it by no more than the grid's own error, also
    for nearly tied peaks (a grid of 256 alone picks the lower one of the first row here) and
    in a window of a quarter period either side of 0 (the extraction's onset refinement)."""
    rng = np.random.default_rng(7)
    c = np.vstack(
        [
            [0.41343496, -0.37402665, 1.16700311, 0.41312561, -0.78657141, -0.47118192, 0.22757962],
            [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0],  # two equal maxima a half period apart
            [0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],  # constant: p-p exactly 0
            rng.normal(size=(40, 7)),
            rng.normal(size=(40, 7)) * [1, 1, 0.3, 0.1, 0.5, 0.2, 0.05],  # Table S6-like
        ]
    )
    lo_ref, hi_ref, err = _dense_extrema(c)
    s_min, lo = fourier.extremum(c, -1.0)
    s_max, hi = fourier.extremum(c, 1.0)
    tol = err + 1e-13
    assert np.all(hi >= hi_ref - 1e-13) and np.all(hi <= hi_ref + tol)
    assert np.all(lo <= lo_ref + 1e-13) and np.all(lo >= lo_ref - tol)
    # the returned phase is where the value is
    np.testing.assert_allclose(fourier.series_rows(c, s_max), hi, rtol=0, atol=1e-15)
    np.testing.assert_allclose(fourier.series_rows(c, s_min), lo, rtol=0, atol=1e-15)
    pp = fourier.peak_to_peaks(c)
    np.testing.assert_array_equal(pp, hi - lo)
    assert pp[2] == 0.0
    assert fourier.peak_to_peak(c[0]) == pp[0]  # the scalar form is the same definition
    assert fourier.extrema(c[0]) == (lo[0], hi[0])
    assert pp[0] == pytest.approx(hi_ref[0] - lo_ref[0], abs=1e-9)
    # a window, as the onset refinement uses it: a maximum inside it (not at its ends, where
    # the series need not have a maximum at all) is found as in a whole period
    m = 1 << 16
    s = -0.25 + 0.5 * np.arange(m + 1) / m
    x = fourier.series(c, 1.0, s)
    w_hi_ref, j = x.max(axis=1), np.argmax(x, axis=1)
    interior = (j > m // 32) & (j < m - m // 32)
    assert interior.sum() > 40
    w_s, w_hi = fourier.extremum(c, 1.0, lo=-0.25, hi=0.25, samples=128)
    err = _dense_extrema(c)[2] * (0.5 * (1 << 20) / m) ** 2  # the grid error at this spacing
    assert np.all((w_hi >= w_hi_ref - 1e-13)[interior])
    assert np.all((w_hi <= w_hi_ref + err + 1e-13)[interior])
    np.testing.assert_allclose(w_s[interior], s[j[interior]], rtol=0, atol=1e-4)
    with pytest.raises(mb.InputError, match="coeffs"):
        fourier.extremum(np.zeros(6))
    with pytest.raises(mb.InputError, match="sign"):
        fourier.extremum(c, 0.5)


def test_forward_speed_condition() -> None:
    """Flight condition (2): u gets a0 = U, its harmonics and w unchanged."""
    kin = mb.table_s6_kinematics("EA")
    fast = kin.with_forward_speed(2.0)
    assert fast.coeffs["u"][0] == 2.0
    np.testing.assert_array_equal(fast.coeffs["u"][1:], kin.coeffs["u"][1:])
    np.testing.assert_array_equal(fast.coeffs["w"], kin.coeffs["w"])


def test_fit_recovers_coefficients() -> None:
    """A least-squares fit at known n recovers exact third-order coefficients."""
    rng = np.random.default_rng(3)
    a = rng.normal(size=7)
    t = np.sort(rng.uniform(0, 0.05, 60))
    coef, rms = fourier.fit_series(t, fourier.series(a, 20.0, t), 20.0)
    np.testing.assert_allclose(coef, a, atol=1e-10)
    assert rms < 1e-12


@settings(max_examples=40, deadline=None)
@given(c=coef, shift=st.floats(-2.0, 2.0))
def test_phase_shift_is_the_series_at_shifted_time(c, shift) -> None:
    """phase_shift(c, s) evaluated at t equals the series of c evaluated at t + s T."""
    n = 25.0
    t = np.linspace(0.0, 1.0 / n, 17)
    shifted = fourier.phase_shift(c, shift)
    np.testing.assert_allclose(
        fourier.series(shifted, n, t), fourier.series(c, n, t + shift / n), atol=1e-12
    )
    assert shifted[0] == c[0]


def test_portable_and_vector_kernels_agree() -> None:
    """The strip loops run with AVX-512VL or AVX2 intrinsics where the CPU has them;
    MOTHBEM_SIMD=0|1 caps the level (0: portable loops). All must give the same means to
    ~1e-12 (run in subprocesses: the level is read once per process)."""
    import json
    import os
    import subprocess
    import sys

    code = (
        "import json, mothbem as mb; r = mb.evaluate(mb.example_moth(), "
        "mb.table_s6_kinematics('PM')); print(json.dumps([*r.force_mean, *r.moment_mean, "
        "r.power.total]))"
    )
    out = {}
    for level in ("0", "1", "2"):
        env = {**os.environ, "MOTHBEM_SIMD": level}
        proc = subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
        )
        out[level] = np.array(json.loads(proc.stdout))
    np.testing.assert_allclose(out["0"], out["1"], rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(out["0"], out["2"], rtol=1e-12, atol=1e-18)


@settings(max_examples=25, deadline=None)
@given(c=coef, N=st.sampled_from([16, 33, 64, 512]))
def test_kernel_phi_pp_is_the_python_extremum(c, N) -> None:
    """The one extremum on both sides of the language boundary: the kernel's p-p of phi (which
    sets the induced speed) equals fourier.extremum's, whatever the samples an evaluation
    takes; and both match a 2^20-point grid (the twin-minimum case the oracle tests found)."""
    moth = mb.example_moth()
    for phi in (np.array(c), np.array([0.5, 0.80859375, 0.048828125, -0.068359375, 0, 0, 0])):
        kin = mb.example_kinematics().replace(coeffs={"phi": phi})
        raw = _core.evaluate_fourier(
            mb.model.kernel.kernel_model(moth, None, None, None)[1],
            np.ascontiguousarray(kin.as_array()),
            kin.n,
            kin.beta_r,
            1.0,
            1.0,
            N,
            False,
        )
        want = fourier.extremum(phi, 1.0)[1] - fourier.extremum(phi, -1.0)[1]
        assert raw["phi_pp"] == pytest.approx(float(want), rel=1e-14, abs=1e-14)
        lo_ref, hi_ref, err = _dense_extrema(phi[None])
        assert raw["phi_pp"] <= float(hi_ref[0] - lo_ref[0]) + 2 * float(err[0]) + 1e-13
        assert raw["phi_pp"] >= float(hi_ref[0] - lo_ref[0]) - 1e-13


def test_with_condition_is_the_recorded_kinematics_or_the_forward_speed() -> None:
    kin = mb.example_kinematics()
    assert kin.with_condition("recorded") is kin
    at = kin.with_condition(1.5)
    assert at.coeffs["u"][0] == 1.5 and at == kin.with_forward_speed(1.5)
    from mothbem.kinematics.series import check_condition

    assert check_condition(2) == 2.0 and isinstance(check_condition(2), float)
    for bad in ("hover", True, float("nan")):
        with pytest.raises(mb.InputError, match="condition"):
            kin.with_condition(bad)
