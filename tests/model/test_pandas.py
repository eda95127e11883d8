"""Evaluation results as pandas DataFrames: every column is the array it names."""

from __future__ import annotations

import numpy as np

import mothbem as mb


def test_evaluation_to_pandas():
    moth, kin = mb.example_moth(), mb.example_kinematics()
    res = mb.evaluate(moth, kin, n_samples=64)
    df = res.to_pandas()
    np.testing.assert_array_equal(df.index.to_numpy(), res.t)
    np.testing.assert_array_equal(df["Fz_N"].to_numpy(), res.force[:, 2])
    np.testing.assert_array_equal(df["My_Nm"].to_numpy(), res.moment[:, 1])
    np.testing.assert_array_equal(df["P_inertial_W"].to_numpy(), res.inertial_power)
    np.testing.assert_array_equal(df["P_profile_W"].to_numpy(), res.profile_power)
    total = sum(df[f"Fz_{k}_N"] for k in res.components)  # the components add up to the total
    np.testing.assert_allclose(total.to_numpy(), res.force[:, 2], rtol=1e-12, atol=1e-15)
    assert df["Fz_N"].mean() == np.float64(res.force[:, 2].mean())


def test_batch_to_pandas():
    moth, kin = mb.example_moth(), mb.example_kinematics()
    kins = [kin.replace(n=f) for f in (24.0, 26.0)]
    df = mb.evaluate_batch(moth, kins, n_samples=64).to_pandas()
    assert len(df) == 2
    for i, k in enumerate(kins):
        one = mb.evaluate(moth, k, n_samples=64)
        np.testing.assert_allclose(
            df.loc[i, ["eps1", "eps2", "eps3"]].to_numpy(float), one.residuals, atol=1e-12
        )
        assert df.loc[i, "P_total_W"] == np.float64(one.power.total) or np.isclose(
            df.loc[i, "P_total_W"], one.power.total, rtol=1e-12
        )
