"""The thin call path of ``mb.evaluate`` (issue 21 point 4): its numbers against the batch path
(another Python path into another kernel entry point) and against a kernel model built by
hand, with the conversion cache in between."""

from __future__ import annotations

import gc

import numpy as np
import pytest

import mothbem as mb
from mothbem import _core
from mothbem.conventions.constants import Constants
from tests.model.helpers import kernel_model

KIN = mb.example_kinematics()


def _kinematics(count: int) -> list[mb.Kinematics]:
    rng = np.random.default_rng(21)
    out = []
    for _ in range(count):
        table = np.array(KIN.as_array())
        table[:5, 0] += rng.uniform(-0.05, 0.05, 5)
        out.append(mb.Kinematics.from_array(KIN.n * rng.uniform(0.95, 1.05), 0.0, table))
    return out


@pytest.mark.parametrize("with_power", [True, False])
def test_evaluate_means_are_the_batch_paths(with_power):
    moth = mb.example_moth(n_strips=20)
    kins = _kinematics(4)
    k_L, k_D = np.array([0.8, 1.0, 1.1, 1.3]), np.array([1.2, 0.9, 1.0, 0.7])
    batch = mb.evaluate_batch(moth, kins, k_L, k_D, n_samples=64, with_power=with_power)
    for b, kin in enumerate(kins):
        one = mb.evaluate(moth, kin, k_L[b], k_D[b], n_samples=64, with_power=with_power)
        # the wings' mean inertial force is zero over the wingstroke: both sides are rounding
        # noise of sums of the series, so they agree to the series' own scale
        inr, drag = one.inertial_force, one.body_drag
        for got, want, series in ((one.force_mean, batch.force_mean[b], None),
                                  (one.moment_mean, batch.moment_mean[b], None),
                                  (one.residuals, batch.residuals[b], None),
                                  (inr.mean(axis=0), batch.inertial_force_mean[b], inr),
                                  (drag.mean(axis=0), batch.body_drag_mean[b], None)):  # fmt: skip
            scale = np.max(np.abs(want if series is None else series))
            np.testing.assert_allclose(got, want, rtol=1e-14, atol=1e-14 * scale)
        if with_power:
            assert one.power is not None and batch.power is not None
            np.testing.assert_allclose(one.power.total, batch.power["total"][b], rtol=1e-14)
            np.testing.assert_allclose(one.power.induced, batch.power["induced"][b], rtol=1e-14)
        else:
            assert one.power is None and batch.power is None
        # the totals are the sums of the components, in their order
        comps = [one.components[c] for c in mb.model.COMPONENTS]
        np.testing.assert_allclose(
            one.force, comps[0].force + comps[1].force + comps[2].force, rtol=1e-15, atol=0
        )
        np.testing.assert_allclose(one.t, np.arange(64) / (64 * kin.n), rtol=1e-15, atol=1e-18)


def _by_hand(moth, kin, **overrides):
    """The kernel's evaluation with a model built by hand (no conversion, no cache)."""
    b = moth.body
    model = kernel_model(
        moth.wing.strip_table, mass=b.mass, wing_mass=b.wing_mass, length=b.length,
        hinge_x=b.hinge[0], hinge_z=b.hinge[1], **overrides,
    )  # fmt: skip
    table = np.ascontiguousarray(kin.as_array())
    return _core.evaluate_fourier(model, table, kin.n, kin.beta_r, 1.0, 1.0, 64, True)


def test_the_conversion_cache_never_confuses_moths_or_settings():
    """New moths (whose ids Python reuses once the old ones are freed) of different masses, and
    one moth with different air densities: each evaluation is the hand-built model's."""
    wing = mb.example_moth(n_strips=12).wing
    for mass in np.linspace(1.2e-3, 2.4e-3, 12):
        moth = mb.Moth(wing, mb.Body(mass=float(mass), wing_mass=5e-5, length=0.04))
        got = mb.evaluate(moth, KIN, n_samples=64)
        want = _by_hand(moth, KIN)
        np.testing.assert_allclose(got.power.induced, want["induced"], rtol=1e-14)
        np.testing.assert_allclose(got.weight, float(mass) * Constants().g, rtol=1e-15)
        del moth, got
        gc.collect()
    moth = mb.Moth(wing, mb.Body(mass=1.6e-3, wing_mass=5e-5, length=0.04))
    for rho in (1.225, 0.6, 1.225):
        got = mb.evaluate(moth, KIN, n_samples=64, rho=rho)
        want = _by_hand(moth, KIN, rho=rho)
        f = sum(want[f"force_{c}"] for c in mb.model.COMPONENTS)
        np.testing.assert_allclose(got.force_mean, f, rtol=1e-14, atol=1e-14 * np.abs(f).max())
    # every aerodynamic force is proportional to the air density (docs/model.md section 4)
    half = mb.evaluate(moth, KIN, n_samples=64, constants=Constants(rho=0.6125)).force_mean
    full = mb.evaluate(moth, KIN, n_samples=64, constants=Constants(rho=1.225)).force_mean
    np.testing.assert_allclose(half, full / 2, rtol=1e-13, atol=1e-13 * np.abs(full).max())
