"""Means at the default N are within 0.1 % of N = 4096 (docs/model.md section 8; the issue's
convergence criterion), on the ten Table S6 kinematics (Aiello et al. 2021) with the example
wing at 200 strips."""

from __future__ import annotations

import numpy as np
import pytest

import mothbem as mb


@pytest.mark.parametrize("code", list(mb.species()))
def test_default_n_is_converged(code: str) -> None:
    moth = mb.example_moth(n_strips=200)
    kin = mb.table_s6_kinematics(code)
    ref = mb.evaluate(moth, kin, n_samples=4096)
    res = mb.evaluate(moth, kin)
    assert res.n_samples == mb.DEFAULT_N_SAMPLES
    df = np.linalg.norm(res.force_mean - ref.force_mean) / np.linalg.norm(ref.force_mean)
    assert df < 1e-3
    assert abs(res.moment_mean[1] - ref.moment_mean[1]) < 1e-3 * ref.weight * ref.r2
    assert res.power.total == pytest.approx(ref.power.total, rel=1e-3)
    assert res.mean_abs_inertial_power == pytest.approx(ref.mean_abs_inertial_power, rel=1e-3)
