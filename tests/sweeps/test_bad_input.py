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
