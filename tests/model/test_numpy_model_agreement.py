"""The plain-numpy baseline of the benchmark (benches/numpy_model.py) agrees with mb.evaluate.

benches/numpy_model.py is written from docs/model.md sections 1-7 without the Rust kernel; here it
is compared with the kernel on Table S6 kinematics with the example moth, to ~1e-9 relative
(in practice they agree to ~1e-15).

Powers: the kernel takes phi_pp in the hover induced speed V_ind0 [39] as the series' exact
max - min over the period for Fourier kinematics (docs/model.md section 2), as the numpy model does,
so every power term agrees to rounding.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

import mothbem as mb

_PATH = Path(__file__).resolve().parents[2] / "benches" / "numpy_model.py"
_spec = importlib.util.spec_from_file_location("mothbem_bench_numpy_model", _PATH)
numpy_model = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(numpy_model)

CODES = ["EA", "AL", "HL", "SO"]  # two hawkmoths, two silkmoths
RTOL = 1e-9
POWERS = ("profile", "induced", "parasite", "total")


@pytest.fixture(scope="module")
def moth():
    return mb.example_moth()


def _close(actual, desired, scale, what):
    """Elementwise |a - d| <= RTOL * max(|d|, scale): relative, with a floor for zero entries."""
    a, d = np.asarray(actual, float), np.asarray(desired, float)
    err = np.max(np.abs(a - d) / np.maximum(np.abs(d), scale))
    assert err <= RTOL, f"{what}: relative difference {err:.3e} > {RTOL:g}"


@pytest.mark.parametrize("code", CODES)
def test_forces_moments_inertia(moth, code):
    kin = mb.table_s6_kinematics(code)
    N = mb.DEFAULT_N_SAMPLES
    ref = mb.evaluate(moth, kin, n_samples=N)
    out = numpy_model.numpy_evaluate(moth, kin, n_samples=N)
    W = moth.weight()
    L = W * moth.wing.r2
    _close(out["force_mean"], ref.force_mean, 1e-3 * W, "mean force")
    _close(out["moment_mean"], ref.moment_mean, 1e-3 * L, "mean moment")
    _close(out["force"], ref.force, 1e-3 * W, "force series")
    _close(out["moment"], ref.moment, 1e-3 * L, "moment series")
    for name, (f, m) in out["components"].items():
        _close(f, ref.components[name].force_mean, 1e-3 * W, f"{name} force")
        _close(m, ref.components[name].moment_mean, 1e-3 * L, f"{name} moment")
    P = ref.mean_abs_inertial_power
    _close(out["mean_abs_inertial_power"], P, 0.0, "mean |P_inr|")
    _close(out["inertial_power"], ref.inertial_power, 1e-3 * P, "P_inr series")
    _close(out["inertial_force"], ref.inertial_force, 1e-3 * W, "inertial force series")
    _close(out["power"]["parasite"], ref.power.parasite, 0.0, "parasite power")
    _close(out["power"]["reynolds"], ref.power.reynolds, 0.0, "Reynolds number")


@pytest.mark.parametrize("code", CODES)
def test_powers_exact_phi_pp(moth, code):
    """With the series' exact phi_pp on both sides, every power term agrees to rounding."""
    kin = mb.table_s6_kinematics(code)
    ref = mb.evaluate(moth, kin, n_samples=256)
    out = numpy_model.numpy_evaluate(moth, kin, n_samples=256)  # exact phi_pp of the series
    for k in POWERS:
        _close(out["power"][k], getattr(ref.power, k), 0.0, f"{k} power")
