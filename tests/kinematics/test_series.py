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
