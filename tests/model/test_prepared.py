"""PreparedModel: the trim's once-converted kernel input, against the public calls it stands
in for (evaluate_batch and mean_jacobian make the same conversion on every call)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import mothbem as mb
from mothbem.equilibrium.bounds import parameter_directions
from mothbem.kinematics.series import VARIABLES
from mothbem.model.evaluation import PreparedModel, mean_jacobian

MOTH = mb.example_moth(n_strips=60)
KIN = mb.example_kinematics()


def _batch(size: int):
    rng = np.random.default_rng(11)
    table = np.repeat(KIN.as_array()[None], size, axis=0).copy()
    table[:, :5, 0] += rng.uniform(-0.05, 0.05, (size, 5))
    return table, KIN.n * rng.uniform(0.95, 1.05, size), rng.uniform(-0.03, 0.03, size)


@pytest.mark.parametrize("with_power", [False, True])
def test_means_are_evaluate_batch(with_power):
    table, n, beta_r = _batch(5)
    k_L, k_D = np.linspace(0.8, 1.2, 5), np.linspace(1.3, 0.7, 5)
    prep = PreparedModel(MOTH, n_samples=128)
    got = prep.means(table, n, beta_r, k_L, k_D, with_power=with_power)
    # one Kinematics at a time through the public path
    for b in range(5):
        kin = mb.Kinematics.from_array(n[b], beta_r[b], table[b])
        want = mb.evaluate(MOTH, kin, k_L=k_L[b], k_D=k_D[b], n_samples=128)
        np.testing.assert_allclose(got.force_mean[b], want.force_mean, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(got.moment_mean[b], want.moment_mean, rtol=1e-12, atol=1e-17)
        # the wingstroke means of the series (the rectangle rule over the periodic samples)
        for field, series in (("inertial_force_mean", want.inertial_force),
                              ("body_drag_mean", want.body_drag)):  # fmt: skip
            np.testing.assert_allclose(
                getattr(got, field)[b], series.mean(axis=0), rtol=1e-12, atol=1e-15
            )
        assert bool(got.induced_defined[b]) == want.power.induced_defined
        for field, value in (
            ("profile_power", want.power.profile),
            ("induced_power", want.power.induced),
            ("total_power", want.power.total),
        ):
            if with_power:
                np.testing.assert_allclose(getattr(got, field)[b], value, rtol=1e-12)
            else:  # not computed: NaN
                assert np.isnan(getattr(got, field)[b])
        np.testing.assert_allclose(got.parasite_power[b], want.power.parasite, rtol=1e-12)
        np.testing.assert_allclose(
            got.mean_abs_inertial_power[b], want.power.mean_abs_inertial, rtol=1e-12
        )
    assert len(got) == 5
    assert repr(got) == f"KernelMeans(5 items, {'with powers' if with_power else 'forces only'})"
    with pytest.raises(dataclasses.FrozenInstanceError):
        got.force_mean = got.moment_mean  # type: ignore[misc]


def test_jacobian_is_mean_jacobian_on_either_thread_layout():
    table = KIN.as_array()
    pp0 = np.array([KIN.pp(v) for v in VARIABLES[:5]])
    d = parameter_directions(table, pp0, ["n", "phi_pp", "alpha_mean", "k_L"])
    kw = dict(k_L=0.9, k_D=1.1, with_power=True)
    want = mean_jacobian(MOTH, table, KIN.n, KIN.beta_r, d, n_samples=96, **kw)
    prep = PreparedModel(MOTH, n_samples=96)
    for parallel in (True, False):
        got = prep.jacobian(table, KIN.n, KIN.beta_r, d, parallel=parallel, **kw)
        assert got["outputs"] == want["outputs"]
        np.testing.assert_array_equal(got["jacobian"], want["jacobian"])  # to the bit
        np.testing.assert_array_equal(got["values"], want["values"])
    # its own n_samples for the Jacobian: the 64-sample means (d/dk_L of the lift part is
    # the lift part's mean, which the sampling changes)
    coarse = prep.jacobian(table, KIN.n, KIN.beta_r, d, n_samples=64, **kw)
    ref = mean_jacobian(MOTH, table, KIN.n, KIN.beta_r, d, n_samples=64, **kw)
    np.testing.assert_array_equal(coarse["jacobian"], ref["jacobian"])
    assert not np.array_equal(coarse["jacobian"], want["jacobian"])


def test_bad_input_is_named_before_any_work():
    with pytest.raises(mb.InputError, match="moth must be a mothbem.Moth"):
        PreparedModel(MOTH.wing)  # type: ignore[arg-type]
    with pytest.raises(mb.InputError, match="n_samples"):
        PreparedModel(MOTH, n_samples=0)
    prep = PreparedModel(MOTH, n_samples=32)
    table, n, beta_r = _batch(2)
    with pytest.raises(mb.InputError, match=r"coeffs must have shape \(B, 7, 7\)"):
        prep.means(table[:, :6], n, beta_r, np.ones(2), np.ones(2))
    bad = table.copy()
    bad[1, 2, 3] = np.nan
    with pytest.raises(mb.InputError, match="batch item 1"):
        prep.means(bad, n, beta_r, np.ones(2), np.ones(2))
    assert repr(prep) == "PreparedModel('example hawkmoth', 60 strips, 32 samples)"
