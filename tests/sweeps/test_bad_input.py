"""Bad input to sweep: each an InputError before any work, with a message that helps."""

from __future__ import annotations

import pandas as pd
import pytest

import mothbem as mb
from mothbem.sweeps import MAX_CASES, chunks


@pytest.fixture(autouse=True)
def no_work(monkeypatch):
    def fail(*args):
        raise AssertionError("work started")

    monkeypatch.setattr(chunks, "run_chunk", fail)


@pytest.mark.parametrize(
    "vary, match",
    [
        ({"phi_amp": [1.0]}, "unknown parameter.*phi_amp.*known: n, beta_r"),
        ({}, "vary is empty"),
        ({"n": []}, "grid is empty"),
        ({"n": ["a"]}, "must be numbers"),
        ({"n": [float("nan")]}, "non-finite"),
        ({"swap": [("wings",)]}, "unknown part"),
        ({"swap": [("body",)]}, "donor"),
        (pd.DataFrame({"n": []}), "empty table"),
        (pd.DataFrame({"bogus": [1.0]}), "unknown parameter.*bogus"),
        ({"C_L.sin4": [1.0]}, r"unknown parameter.*C_L\.sin4.*C_L\.sin_cos"),
        ({"wagner.scale": [1.0, 0.0]}, r"vary\['wagner\.scale'\] = 0\.0.*wagner_scale must be > 0"),
        ("n=1", "mapping of name -> values or a DataFrame"),
    ],
)
def test_bad_vary(base, vary, match):
    with pytest.raises(mb.InputError, match=match):
        mb.sweep(*base, vary, progress=False)


def test_grid_past_the_limit_needs_chunk_size(base):
    vary = {"n": range(1001), "alpha_mean": range(1001)}
    with pytest.raises(mb.InputError, match=f"more than {MAX_CASES:,}.*chunk_size"):
        mb.sweep(*base, vary, progress=False)


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"task": "optimise"}, "task must be one of"),
        ({"n_zeros": 3}, "unknown option.*n_zeros"),
        ({"chunk_size": 0}, "chunk_size"),
        ({"donor": "x"}, "donor must be"),
        ({"parquet": "/no/such/dir/x.parquet"}, "cannot write"),
    ],
)
def test_bad_options(base, kw, match):
    with pytest.raises(mb.InputError, match=match):
        mb.sweep(*base, {"n": [25.0]}, progress=False, **kw)


def test_bad_moth(base):
    with pytest.raises(mb.InputError, match="moth must be"):
        mb.sweep("moth", base[1], {"n": [25.0]}, progress=False)


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"n_samples": 0}, "n_samples must be >= 1"),
        ({"n_samples": 10**9}, "n_samples must be <="),
        ({"k_L": float("nan")}, "k_L must be finite"),
        ({"k_L": None}, "k_L must be a real number"),
        ({"k_D": -1.0}, "k_D must be > 0"),
        ({"rho": "air"}, "rho must be a real number"),
        ({"options": "x"}, "options must be a mothbem.ModelOptions"),
        ({"constants": {}}, "constants must be a mothbem.Constants"),
        ({"aerodynamics": "manduca"}, "aerodynamics must be a mothbem.Aerodynamics"),
        ({"task": "trim", "solver": {"jacobian": "exakt"}}, "solver: jacobian must be one of"),
        ({"task": "trim", "solver": {"jacobain": "exact"}}, "solver has unknown key.*jacobain"),
        ({"task": "trim", "n_zeros": -1}, "n_zeros must be >= 1"),
        ({"task": "trim", "n_samples": 0}, "n_samples must be >= 1"),
        ({"task": "trim", "tol": 0.0}, "tol must be > 0"),
        ({"task": "trim", "max_starts": 0}, "max_starts must be >= 1"),
        ({"task": "trim", "k_L": float("inf")}, "k_L must be finite"),
        ({"task": "trim", "seed": 1.5}, "seed must be an integer"),
        ({"task": "trim", "method": "newton"}, "method must be one of"),
        ({"task": "trim", "condition": "fast"}, "condition"),
        ({"task": "trim", "bounds": {"n": (30.0, 20.0)}}, r"bounds\['n'\]: lower"),
        ({"task": "trim", "bounds_margin": -0.1}, "bounds_margin must be >= 0"),
        ({"task": "trim", "fixed": ["phi_amp"]}, "fixed has unknown parameter"),
        ({"task": "trim", "options": "x"}, "options must be a mothbem.ModelOptions"),
        ({"task": "trim", "aerodynamics": 1}, "aerodynamics must be a mothbem.Aerodynamics"),
        ({"task": "stability", "n_samples": 0}, "n_samples must be >= 1"),
        ({"task": "stability", "k_D": -1.0}, "k_D must be > 0"),
        ({"task": "stability", "tol": 0.0}, "tol must be > 0"),
        ({"task": "stability", "options": "x"}, "options must be a mothbem.ModelOptions"),
        ({"task": "stability", "condition": "fast"}, "condition"),
        ({"task": "stability", "n_zeros": 1}, r"unknown option\(s\) \['n_zeros'\]"),
        ({"task": "stability", "trim": {"n_zeros": 0}}, "n_zeros must be >= 1"),
        ({"task": "stability", "trim": {"tol": 0.1}}, r"trim: \['tol'\] are set by the sweep"),
        ({"task": "stability", "trim": 1}, "trim must be True, False or a mapping"),
    ],
)
def test_bad_option_values_are_refused_before_anything_is_written(base, tmp_path, kw, match):
    where = dict(checkpoint=tmp_path / "ck", parquet=tmp_path / "s.parquet")
    with pytest.raises(mb.InputError, match=match):
        mb.sweep(*base, {"n": [25.0]}, progress=False, **where, **kw)
    assert list(tmp_path.iterdir()) == []
