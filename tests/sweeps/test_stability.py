"""``task="stability"`` sweeps: each row's modes equal mb.stability of the same case, built here
independently (tests.sweeps.test_local.direct_case) and sorted here; the columns are fixed and
their only NaN the documented fill; failed and untrimmed cases are rows; options are checked
before any work; the Parquet file and the CLI's CSV read back to the same numbers.
(The same sweep on a real LocalCluster: tests/sweeps/test_distributed.py.)"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pandas as pd
import pytest

import mothbem as mb
from mothbem.equilibrium import PARAMETERS
from mothbem.exceptions import NotEquilibriumWarning
from mothbem.sweeps import MAX_MODES, STABILITY_OUTPUTS, read_provenance
from tests.cli_process import run_cli
from tests.sweeps.test_local import direct_case

N_SAMPLES = 64
KW = dict(n_samples=N_SAMPLES, progress=False)
CASES = pd.DataFrame({"n": [24.0, 27.0, -1.0], "wing_scale": [1.0, 0.9, 1.0]})


def expected_modes(s: mb.Stability) -> list[complex]:
    """One eigenvalue a mode (a complex pair by its Im > 0 member), Re falling then Im falling:
    from the eigenvalues themselves, not from the sweep's sorting or Stability.modes."""
    lams = [complex(v) for v in s.eigenvalues]
    tol = 1e-9 * max(abs(v) for v in lams)
    one = [v for v in lams if v.imag > tol or abs(v.imag) <= tol]
    return sorted(one, key=lambda v: (-v.real, -v.imag))


def check_row_against(row: pd.Series, s: mb.Stability) -> None:
    """The row's modes, flags and residuals against the direct analysis ``s``."""
    lams = expected_modes(s)
    assert row.n_modes == len(lams)
    for i, lam in enumerate(lams, start=1):
        assert row[f"lambda_{i}_re"] == pytest.approx(lam.real, rel=1e-12, abs=1e-12)
        assert row[f"lambda_{i}_im"] == pytest.approx(abs(lam.imag), rel=1e-12, abs=1e-12)
        kind = row[f"mode_{i}_kind"]
        if abs(lam.imag) > 1e-9 * abs(lam):
            assert kind == "oscillatory"
            assert row[f"mode_{i}_period_s"] == pytest.approx(2 * math.pi / lam.imag, rel=1e-12)
        else:
            assert kind == ("subsidence" if lam.real < 0 else "divergence")
        t = math.log(2) / abs(lam.real)
        which = "half" if lam.real < 0 else "double"
        assert row[f"mode_{i}_time_to_{which}_s"] == pytest.approx(t, rel=1e-12)
        wingbeats = row[f"mode_{i}_time_to_{which}_wingbeats"]
        assert wingbeats == pytest.approx(t * row.point_n, rel=1e-12)  # a wingbeat is 1/n
    for i in range(len(lams) + 1, MAX_MODES + 1):
        assert row[f"mode_{i}_kind"] == "none" and math.isnan(row[f"lambda_{i}_re"])
    assert row.stable == all(v.real < 0 for v in lams)
    np.testing.assert_allclose([row.eps1, row.eps2, row.eps3], s.residuals, rtol=1e-12)
    assert row.equilibrium == s.equilibrium


def allowed_nan(row: pd.Series) -> set[str]:
    """The columns the documented fill may leave NaN in an ok row."""
    out = set()
    for i in range(1, MAX_MODES + 1):
        mode = [c.format(i=i) for c in mb.sweeps.stability.MODE_COLUMNS]
        if i > row.n_modes:
            out |= set(mode)
            continue
        re = row[f"lambda_{i}_re"]
        if row[f"mode_{i}_kind"] != "oscillatory":
            out |= {f"mode_{i}_period_s", f"mode_{i}_period_wingbeats"}
        if not re < 0:
            out |= {f"mode_{i}_time_to_half_s", f"mode_{i}_time_to_half_wingbeats"}
        if not re > 0:
            out |= {f"mode_{i}_time_to_double_s", f"mode_{i}_time_to_double_wingbeats"}
    return out


def check_sweep(frame: pd.DataFrame, base) -> None:
    """The ok rows equal mb.stability of their case; the failed row says why."""
    assert list(frame.columns) == [*CASES.columns, *STABILITY_OUTPUTS, "status", "message"]
    assert list(frame.status) == ["ok", "ok", "failed"]
    for _, row in frame[frame.status == "ok"].iterrows():
        moth, kin, k_L, k_D = direct_case(base, None, row.to_dict())
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NotEquilibriumWarning)
            s = mb.stability(moth, kin, k_L=k_L, k_D=k_D, n_samples=N_SAMPLES)
        check_row_against(row, s)
        nan = {c for c in STABILITY_OUTPUTS if isinstance(row[c], float) and math.isnan(row[c])}
        assert nan <= allowed_nan(row)
        assert row.point_n == row.n and not row.trimmed
    failed = frame.iloc[2]
    assert failed.message == "InputError: n must be > 0, got -1.0"
    assert failed.n_modes == 0 and failed.mode_1_kind == "none"


def test_rows_equal_direct_stability_and_parquet_reads_back(base, tmp_path):
    path = tmp_path / "stab.parquet"
    with pytest.warns(NotEquilibriumWarning, match="2 of 3 case"):  # the failed one is not
        frame = mb.sweep(*base, CASES, task="stability", parquet=path, n_workers=2, **KW)
    check_sweep(frame, base)
    back = pd.read_parquet(path)
    pd.testing.assert_frame_equal(back, frame, check_dtype=False)  # NaN where NaN
    for c in STABILITY_OUTPUTS:  # the numbers themselves, exactly as written
        if frame[c].dtype.kind == "f":
            np.testing.assert_array_equal(back[c].to_numpy(), frame[c].to_numpy())
    prov = read_provenance(path)
    assert prov["status"] == "failed" and prov["settings"]["sweep_task"] == "stability"
    assert prov["settings"]["cases_by_status"] == {"ok": 2, "failed": 1, "not trimmed": 0}
    assert all(m.startswith("not an equilibrium (eps = ") for m in frame.message[:2])


def test_speed_cases_equal_the_analysis_at_that_condition(base):
    with pytest.warns(NotEquilibriumWarning):
        frame = mb.sweep(*base, {"speed": [0.0, 2.0]}, task="stability", **KW)
    for _, row in frame.iterrows():
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NotEquilibriumWarning)
            s = mb.stability(base[0], base[1], condition=row.speed, n_samples=N_SAMPLES)
        check_row_against(row, s)
    assert frame.lambda_1_re[0] != pytest.approx(frame.lambda_1_re[1], rel=1e-3)


def test_trim_first_analyses_the_trims_best_point(base):
    settings = {"n_zeros": 1, "max_starts": 20}
    frame = mb.sweep(*base, {"k_L": [1.0]}, task="stability", trim=settings, **KW)
    row = frame.iloc[0]
    res = mb.trim(
        *base,
        body_drag=True,
        inertial=True,
        n_workers=1,
        progress=False,
        n_samples=N_SAMPLES,
        **settings,
    )
    assert res.trimmed and row.status == "ok" and row.trimmed and row.equilibrium
    check_row_against(row, mb.stability(base[0], res))
    for p in PARAMETERS:
        assert row[f"point_{p}"] == pytest.approx(res.best.params[p], rel=1e-12, abs=1e-15)
    assert max(abs(row.eps1), abs(row.eps2), abs(row.eps3)) <= 0.01


def test_an_untrimmed_case_is_analysed_at_its_best_point(base):
    # a moth four times as heavy cannot be held up within the trim's bounds
    heavy = {"mass": [4 * base[0].body.mass]}
    with warnings.catch_warnings():
        warnings.simplefilter("error", NotEquilibriumWarning)  # its status says it
        frame = mb.sweep(*base, heavy, task="stability", trim={"n_zeros": 1, "max_starts": 3}, **KW)
    row = frame.iloc[0]
    assert row.status == "not trimmed" and not row.trimmed and not row.equilibrium
    assert row.message.startswith("no zero: ") and row.n_modes >= 1
    assert read_status(frame) == "not trimmed"


def read_status(frame: pd.DataFrame) -> str:
    return frame.attrs["provenance"]["status"]


def test_warn_false_is_quiet_and_default_warns(base):
    moth, kin = base
    with pytest.warns(NotEquilibriumWarning):
        a = mb.stability(moth, kin, n_samples=N_SAMPLES)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        b = mb.stability(moth, kin, n_samples=N_SAMPLES, warn=False)
    np.testing.assert_array_equal(a.eigenvalues, b.eigenvalues)
    assert not b.equilibrium


@pytest.mark.parametrize(
    "opts, named",
    [
        ({"solver": {}}, "solver"),  # a trim's keyword, not the analysis'
        ({"trim": "yes"}, "trim"),
        ({"trim": {"k_L": 1.2}}, "k_L"),  # the model is the sweep's own options
        ({"tol": -1.0}, "tol"),
        ({"body_drag": "yes"}, "body_drag"),
        ({"n_samples": 0}, "n_samples"),
        ({"condition": "fast"}, "condition"),
        ({"trim": {"n_zeros": -1}}, "n_zeros"),
    ],
)
def test_bad_options_are_refused_before_any_work(base, tmp_path, opts, named):
    ck = tmp_path / "ck"
    with pytest.raises(mb.InputError, match=named):
        mb.sweep(*base, {"n": [25.0]}, task="stability", checkpoint=ck, **{**KW, **opts})
    assert not ck.exists()


def test_command_line_stability_sweep_in_a_subprocess(base, tmp_path):
    moth, kin = base
    mb.write_moth(moth, tmp_path / "m.toml")
    mb.write_kinematics(kin, tmp_path / "k.toml")
    args = ["m.toml", "k.toml", "--vary", "n=24,27", "--n-samples", str(N_SAMPLES)]
    p = run_cli("sweep", *args, "--task", "stability", "--out", "s.csv", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    back = pd.read_csv(tmp_path / "s.csv", comment="#")
    with pytest.warns(NotEquilibriumWarning):
        direct = mb.sweep(*base, {"n": [24.0, 27.0]}, task="stability", **KW)
    assert list(back.columns) == list(direct.columns)
    for c in ("lambda_1_re", "lambda_2_re", "eps1", "mode_5_time_to_half_s"):
        # NaN where NaN; pandas 2.0's default CSV parser can be an ulp off the written digits
        np.testing.assert_allclose(back[c], direct[c], rtol=1e-13)
    assert list(back.mode_1_kind) == list(direct.mode_1_kind)
    assert list(back.mode_5_kind) == list(direct.mode_5_kind)
    assert list(direct.n_modes) == [6, 6]  # three longitudinal and three lateral modes
    p = run_cli("sweep", *args, "--trim-first", "--out", "t.csv", cwd=tmp_path)
    assert p.returncode == 2 and "--trim-first" in p.stderr and not (tmp_path / "t.csv").exists()


def test_checkpoint_resumes_to_the_same_frame(base, tmp_path, monkeypatch):
    ck = tmp_path / "ck"
    opts = dict(task="stability", checkpoint=ck, chunk_size=2, **KW)
    with pytest.warns(NotEquilibriumWarning):
        first = mb.sweep(*base, CASES, **opts)
    calls = []
    real = mb.sweeps.run.chunks.run_chunk
    monkeypatch.setattr(mb.sweeps.run.chunks, "run_chunk", lambda *a: calls.append(1) or real(*a))
    with pytest.warns(NotEquilibriumWarning):
        again = mb.sweep(*base, CASES, **opts)
    assert calls == []  # every chunk came from the checkpoint
    pd.testing.assert_frame_equal(again, first)


def test_command_line_trim_first_holds_the_varied_frequency(base, tmp_path, capsys):
    from mothbem.cli.app import main

    moth, kin = base
    mb.write_moth(moth, tmp_path / "m.toml")
    mb.write_kinematics(kin, tmp_path / "k.toml")
    out = tmp_path / "s.parquet"
    args = ["sweep", str(tmp_path / "m.toml"), str(tmp_path / "k.toml"), "--vary", "n=26"]
    args += ["--task", "stability", "--trim-first", "--trim-fixed", "n"]
    code = main([*args, "--n-samples", str(N_SAMPLES), "--out", str(out)])
    assert code == 0, capsys.readouterr().err
    row = pd.read_parquet(out).iloc[0]
    res = mb.trim(
        moth,
        kin.replace(n=26.0),
        fixed=["n", "chi_pp", "beta_pp"],  # --trim-fixed adds to the trim's default
        body_drag=True,
        inertial=True,
        n_workers=1,
        progress=False,
        n_samples=N_SAMPLES,
    )
    assert row.trimmed and row.point_n == 26.0
    check_row_against(row, mb.stability(moth, res))
