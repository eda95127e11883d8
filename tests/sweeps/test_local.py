"""Local sweeps: every output equals a direct mb.evaluate / mb.trim of the same case, built here
independently (Body, scale_to, configure, Kinematics.with_mean_pp), and failed cases are rows."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pandas as pd
import pytest

import mothbem as mb
from mothbem.configurations import configure
from mothbem.equilibrium import PARAMETERS
from mothbem.exceptions import UndefinedPowerWarning
from mothbem.sweeps import EVALUATE_OUTPUTS, TRIM_OUTPUTS, read_provenance

N_SAMPLES = 128


def direct_case(base, donor, row):
    """The case's moth, kinematics and k, built by hand from the row (not the sweep's code)."""
    moth, kin = base
    if isinstance(row.get("swap"), str) and row["swap"]:
        c = configure(base, donor, row["swap"].split("+"))
        moth, kin = c.moth, c.kinematics
    if "wing_scale" in row:
        s = row["wing_scale"]
        moth = moth.replace(wing=moth.wing.scaled(moth.wing.length * s, moth.wing.area * s * s))
    if "mass" in row:
        b = moth.body
        moth = moth.replace(body=mb.Body(row["mass"], b.wing_mass, b.length, b.hinge))
    kin = kin.replace(n=row.get("n"), beta_r=row.get("beta_r"))
    for v in ("chi", "beta", "phi", "theta", "alpha"):
        if f"{v}_mean" in row or f"{v}_pp" in row:
            kin = kin.with_mean_pp(v, row.get(f"{v}_mean"), row.get(f"{v}_pp"))
    if "speed" in row:
        kin = kin.with_forward_speed(row["speed"])
    return moth, kin, row.get("k_L", 1.0), row.get("k_D", 1.0)


def test_evaluate_sweep_matches_direct_evaluations(base, donor):
    vary = {
        "swap": [(), ("body",), ("wing_size", "frequency")],
        "wing_scale": [0.9, 1.1],
        "phi_pp": [1.8, 2.1],
        "alpha_mean": [1.35, 1.5],
        "k_L": [0.9, 1.2],
    }
    df = mb.sweep(*base, vary, donor=donor, n_samples=N_SAMPLES, progress=False)
    assert len(df) == 3 * 2 * 2 * 2 * 2
    assert list(df.columns[:5]) == list(vary)
    assert (df.status == "ok").all()
    for _, r in df.iterrows():
        row = r.to_dict()
        moth, kin, kl, kd = direct_case(base, donor, row)
        res = mb.evaluate(moth, kin, kl, kd, n_samples=N_SAMPLES)
        w = moth.body.mass * mb.Constants().g
        np.testing.assert_allclose(
            [r.Fx_over_mg, r.Fz_over_mg, r.My_Nm],
            [res.force_mean[0] / w, res.force_mean[2] / w, res.moment_mean[1]],
            rtol=1e-12,
            atol=1e-15,
        )
        np.testing.assert_allclose([r.eps1, r.eps2, r.eps3], res.residuals, rtol=1e-12, atol=1e-15)
        assert r.P_total_W == pytest.approx(res.power.total, rel=1e-12)
        assert r.P_total_per_kg == pytest.approx(res.power.total / moth.body.mass, rel=1e-12)


def test_speed_cases_are_the_kinematics_at_that_speed(base):
    """``speed`` sets u's mean as Kinematics.with_forward_speed does (the flight condition)."""
    vary = {"speed": [0.0, 1.5, 3.0], "phi_pp": [1.9, 2.1]}
    df = mb.sweep(*base, vary, n_samples=N_SAMPLES, progress=False)
    assert (df.status == "ok").all()
    for _, r in df.iterrows():
        kin = base[1].with_mean_pp("phi", None, r.phi_pp).with_condition(r.speed)
        res = mb.evaluate(base[0], kin, n_samples=N_SAMPLES)
        np.testing.assert_allclose([r.eps1, r.eps2, r.eps3], res.residuals, rtol=1e-12, atol=1e-15)
    assert df.eps1[0] != pytest.approx(df.eps1[4], rel=1e-3)  # the speed changes the answer
    opts = dict(task="trim", n_zeros=1, max_starts=10, n_samples=N_SAMPLES, progress=False)
    row = mb.sweep(*base, {"speed": [2.0]}, **opts).iloc[0]
    direct = {k: v for k, v in opts.items() if k != "task"}
    res = mb.trim(base[0], base[1].with_forward_speed(2.0), n_workers=1, **direct)
    assert row.trimmed == res.trimmed
    for p in PARAMETERS:
        assert row[f"trimmed_{p}"] == pytest.approx(res.best.params[p], rel=1e-12, abs=1e-15)


def test_speed_and_a_condition_are_refused_together_and_checked_once(base):
    with pytest.raises(mb.InputError, match=r"condition=2\.0 and vary\['speed'\]"):
        mb.sweep(*base, {"speed": [1.0]}, task="trim", condition=2.0, progress=False)
    with pytest.warns(mb.exceptions.PlausibilityWarning, match="speed 25 m/s") as rec:
        mb.sweep(*base, {"speed": [1.0, 25.0]}, n_samples=N_SAMPLES, progress=False)
    assert len([w for w in rec if issubclass(w.category, mb.exceptions.PlausibilityWarning)]) == 1


def test_failed_cases_are_rows_not_a_failed_sweep(base):
    cases = pd.DataFrame(
        {"mass": [1.5e-3, 1e-6, 1.6e-3], "phi_pp": [2.0, 2.0, -1.0], "n": [25.0, 25.0, 25.0]}
    )
    df = mb.sweep(*base, cases, n_samples=N_SAMPLES, progress=False)
    assert list(df.status) == ["ok", "failed", "failed"]
    assert "body mass" in df.message[1] and "phi_pp must be >= 0" in df.message[2]
    assert np.isnan(df.eps1[1]) and np.isfinite(df.eps1[0])
    ok = mb.sweep(*base, cases.iloc[:1], n_samples=N_SAMPLES, progress=False)
    assert ok.eps1[0] == df.eps1[0]  # a failed neighbour changes nothing


def test_trim_sweep_matches_direct_trims(base):
    opts = dict(n_zeros=2, max_starts=20, n_samples=N_SAMPLES, seed=0)
    vary = {"phi_pp": [1.9, 2.1], "mass": [1.5e-3, 1.6e-3]}
    df = mb.sweep(*base, vary, task="trim", progress=False, **opts)
    assert set(TRIM_OUTPUTS) <= set(df.columns)
    for _, r in df.iterrows():
        moth, kin, kl, kd = direct_case(base, None, r.to_dict())
        res = mb.trim(moth, kin, k_L=kl, k_D=kd, progress=False, n_workers=1, **opts)
        assert r.trimmed == res.trimmed and r.status == ("ok" if res.trimmed else "not trimmed")
        for p in PARAMETERS:
            assert r[f"trimmed_{p}"] == res.best.params[p]
        np.testing.assert_array_equal([r.eps1, r.eps2, r.eps3], res.best.residuals)
        assert r.distance == res.best.distance and r.max_abs_eps == res.best.max_residual
        ev = mb.evaluate(moth, res.best.kinematics, res.best.k_L, res.best.k_D, n_samples=N_SAMPLES)
        assert r.P_total_W == ev.power.total


def test_parquet_is_written_with_provenance(base, tmp_path):
    path = tmp_path / "s.parquet"
    df = mb.sweep(*base, {"n": [24.0, 26.0]}, n_samples=N_SAMPLES, progress=False, parquet=path)
    back = pd.read_parquet(path)
    pd.testing.assert_frame_equal(back, df)
    prov = read_provenance(path)
    assert prov["settings"]["sweep_task"] == "evaluate" and prov["settings"]["n_cases"] == 2
    assert df.attrs["provenance"]["status"] == "complete"
    assert list(df.columns) == ["n", *EVALUATE_OUTPUTS, "status", "message"]
    assert [p.name for p in tmp_path.iterdir()] == ["s.parquet"]  # no temporary left


def _aero(base, **changes):
    """``base`` with coefficients changed by dataclasses.replace (not with_coefficients)."""
    lift = {k[4:]: v for k, v in changes.items() if k.startswith("C_L.")}
    top = {"rotational": changes["C_R"]} if "C_R" in changes else {}
    return dataclasses.replace(base, lift=dataclasses.replace(base.lift, **lift), **top)


TRIM = dict(n_zeros=1, max_starts=10, n_samples=N_SAMPLES, seed=0)


@pytest.mark.parametrize(
    "model",
    [
        {"aerodynamics": mb.Aerodynamics().with_coefficients({"C_L.sin_cos": 1.2})},
        {"body_drag": True, "inertial": True},
    ],
    ids=["aerodynamics", "body_drag+inertial"],
)
def test_trim_sweep_forces_are_those_of_the_trims_model(base, model):
    df = mb.sweep(*base, {"phi_pp": [1.9, 2.1]}, task="trim", progress=False, **TRIM, **model)
    aero = model.get("aerodynamics")
    for _, r in df.iterrows():
        moth, kin, _, _ = direct_case(base, None, r.to_dict())
        res = mb.trim(moth, kin, progress=False, n_workers=1, **TRIM, **model)
        b = res.best
        ev = mb.evaluate(moth, b.kinematics, b.k_L, b.k_D, n_samples=N_SAMPLES, aerodynamics=aero)
        force = ev.force_mean.copy()
        if model.get("body_drag"):
            force += ev.body_drag.mean(axis=0) + ev.inertial_force.mean(axis=0)
        w = moth.body.mass * mb.Constants().g
        np.testing.assert_allclose(
            [r.Fx_over_mg, r.Fz_over_mg], force[[0, 2]] / w, rtol=1e-12, atol=1e-15
        )
        assert r.My_Nm == pytest.approx(ev.moment_mean[1], rel=1e-12)
        assert r.P_total_W == pytest.approx(ev.power.total, rel=1e-12)
        # the force columns are the force of the row's own residuals
        np.testing.assert_allclose([r.Fx_over_mg, r.Fz_over_mg], [r.eps1, r.eps2 - 1], atol=1e-9)
        np.testing.assert_array_equal([r.eps1, r.eps2, r.eps3], b.residuals)


def test_swept_coefficients_equal_direct_evaluations(base):
    start = mb.Aerodynamics.dickinson_1999()
    vary = {"C_L.sin_cos": [0.5, 1.2], "C_R": [0.8, 1.3], "n": [25.0, 26.0]}
    df = mb.sweep(*base, vary, aerodynamics=start, n_samples=N_SAMPLES, progress=False)
    assert (df.status == "ok").all() and len(df) == 8
    for _, r in df.iterrows():
        aero = _aero(start, **{"C_L.sin_cos": r["C_L.sin_cos"], "C_R": r.C_R})
        res = mb.evaluate(base[0], base[1].replace(n=r.n), n_samples=N_SAMPLES, aerodynamics=aero)
        np.testing.assert_allclose([r.eps1, r.eps2, r.eps3], res.residuals, rtol=1e-12, atol=1e-15)
        assert r.P_total_W == pytest.approx(res.power.total, rel=1e-12)
    table = mb.sweep(*base, df[list(vary)], aerodynamics=start, n_samples=N_SAMPLES, progress=False)
    pd.testing.assert_frame_equal(table, df)  # a table of cases gives the same rows


def test_aerodynamics_option_and_a_swept_coefficient_in_a_trim(base):
    start = mb.Aerodynamics.dickinson_1999()
    plain = mb.sweep(*base, {"n": [25.0]}, aerodynamics=start, n_samples=N_SAMPLES, progress=False)
    res = mb.evaluate(base[0], base[1].replace(n=25.0), n_samples=N_SAMPLES, aerodynamics=start)
    eps = plain.loc[0, ["eps1", "eps2", "eps3"]].to_numpy(dtype=float)
    np.testing.assert_allclose(eps, res.residuals, rtol=1e-12)
    df = mb.sweep(*base, {"C_R": [0.7]}, task="trim", progress=False, **TRIM)
    aero = _aero(mb.Aerodynamics(), C_R=0.7)
    direct = mb.trim(*base, progress=False, n_workers=1, aerodynamics=aero, **TRIM)
    eps = df.loc[0, ["eps1", "eps2", "eps3"]].to_numpy(dtype=float)
    np.testing.assert_allclose(eps, direct.best.residuals, rtol=1e-12, atol=1e-15)
    assert df.trimmed_alpha_mean[0] == pytest.approx(direct.best.params["alpha_mean"], rel=1e-12)


def test_undefined_power_is_said_in_the_message(base):
    vary = {"phi_pp": [0.0, 2.0], "beta_mean": [0.5, 1.8]}
    with pytest.warns(UndefinedPowerWarning, match="3 of 4 case"):
        df = mb.sweep(*base, vary, n_samples=N_SAMPLES, progress=False)
    for _, r in df.iterrows():
        moth, kin, _, _ = direct_case(base, None, r.to_dict())
        with warnings.catch_warnings(record=True) as seen:
            warnings.simplefilter("always")
            res = mb.evaluate(moth, kin, n_samples=N_SAMPLES)
        undefined = any(issubclass(w.category, UndefinedPowerWarning) for w in seen)
        assert np.isnan(res.power.total) == undefined
        assert r.status == "ok"  # the forces are fine
        np.testing.assert_allclose([r.eps1, r.eps2, r.eps3], res.residuals, rtol=1e-12, atol=1e-15)
        if undefined:
            assert np.isnan(r.P_total_W) and np.isnan(r.P_total_per_kg)
            assert r.message.startswith("power undefined: induced and profile power")
        else:
            assert r.message == "" and r.P_total_W == pytest.approx(res.power.total, rel=1e-12)
    assert sum(np.isnan(df.P_total_W)) == 3


def test_provenance_counts_the_statuses(base, tmp_path):
    cases = pd.DataFrame({"mass": [1.5e-3, 1e-6, 1.6e-3]})
    path = tmp_path / "s.parquet"
    df = mb.sweep(*base, cases, n_samples=N_SAMPLES, progress=False, parquet=path)
    for prov in (df.attrs["provenance"], read_provenance(path)):
        assert prov["status"] == "failed"
        assert prov["settings"]["cases_by_status"] == {"ok": 2, "failed": 1, "not trimmed": 0}
    # a trim with a budget of one evaluation cannot find a zero
    budget = dict(max_evaluations=1, n_samples=64, progress=False)
    tr = mb.sweep(*base, {"n": [25.0]}, task="trim", **budget)
    direct = mb.trim(base[0], base[1].replace(n=25.0), n_workers=1, **budget)
    assert not direct.trimmed and list(tr.status) == ["not trimmed"]
    assert tr.max_abs_eps[0] == direct.best.max_residual
    assert tr.attrs["provenance"]["status"] == "not trimmed"
    assert tr.attrs["provenance"]["settings"]["cases_by_status"]["not trimmed"] == 1
