"""Sweeps on a real LocalCluster of two worker processes: the same numbers as locally, the
checkpoint shared with local runs, and a clear error for a closed or unreachable client or a
missing dask."""

from __future__ import annotations

import sys

import pandas as pd
import pytest

import mothbem as mb
from mothbem.sweeps import ClusterError, distributed

dd = pytest.importorskip("distributed")

VARY = {"n": [24.0, 25.5, 27.0], "phi_pp": [1.9, 2.1], "wing_scale": [0.95, 1.05]}
KW = dict(n_samples=64, progress=False)


@pytest.fixture(scope="module")
def client():
    cluster = dd.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    )
    c = dd.Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_evaluate_on_cluster_equals_local(base, client):
    local = mb.sweep(*base, VARY, chunk_size=3, **KW)
    remote = mb.sweep(*base, VARY, chunk_size=3, client=client, **KW)
    pd.testing.assert_frame_equal(remote, local)  # identical numbers, same order


def test_trim_on_cluster_equals_local(base, client):
    vary = {"phi_pp": [1.9, 2.1], "k_L": [0.9, 1.1]}
    opts = dict(n_zeros=1, max_starts=10, chunk_size=1, **KW)
    local = mb.sweep(*base, vary, task="trim", **opts)
    remote = mb.sweep(*base, vary, task="trim", client=client, **opts)
    pd.testing.assert_frame_equal(remote, local)


def test_stability_on_cluster_equals_direct_analyses_and_local(base, client, tmp_path):
    """The worker processes' rows: each equal to mb.stability of its case (to 1e-12), the
    failed case a row with its message, the Parquet file the same numbers, and the same
    frame as a local run."""
    from tests.sweeps.test_stability import CASES, check_sweep

    path = tmp_path / "stab.parquet"
    opts = dict(task="stability", chunk_size=1, **KW)
    with pytest.warns(mb.exceptions.NotEquilibriumWarning, match="2 of 3"):
        remote = mb.sweep(*base, CASES, client=client, parquet=path, **opts)
    check_sweep(remote, base)
    pd.testing.assert_frame_equal(pd.read_parquet(path), remote, check_dtype=False)
    with pytest.warns(mb.exceptions.NotEquilibriumWarning):
        local = mb.sweep(*base, CASES, **opts)
    pd.testing.assert_frame_equal(remote, local)


def test_checkpoint_from_the_cluster_resumes_locally(base, client, tmp_path, monkeypatch):
    ck = tmp_path / "ck"
    half = {"n": VARY["n"], "phi_pp": VARY["phi_pp"], "wing_scale": VARY["wing_scale"]}
    remote = mb.sweep(*base, half, chunk_size=4, client=client, checkpoint=ck, **KW)
    calls = []
    real = distributed.chunks.run_chunk
    monkeypatch.setattr(distributed.chunks, "run_chunk", lambda *a: calls.append(1) or real(*a))
    again = mb.sweep(*base, half, chunk_size=4, checkpoint=ck, **KW)
    assert calls == []
    pd.testing.assert_frame_equal(again, remote)


def test_closed_client_is_refused_before_any_work(base, client):
    other = dd.Client(client.scheduler.address)
    other.close()
    with pytest.raises(ClusterError, match="closed"):
        mb.sweep(*base, VARY, client=other, **KW)


def test_coefficients_and_undefined_power_on_cluster_equal_local(base, client):
    vary = {"C_L.sin_cos": [1.2, 1.5], "phi_pp": [0.0, 2.0]}
    with pytest.warns(mb.exceptions.UndefinedPowerWarning, match="2 of 4"):
        local = mb.sweep(*base, vary, chunk_size=2, **KW)
    with pytest.warns(mb.exceptions.UndefinedPowerWarning, match="2 of 4"):
        remote = mb.sweep(*base, vary, chunk_size=2, client=client, **KW)
    pd.testing.assert_frame_equal(remote, local)
    with pytest.warns(mb.exceptions.UndefinedPowerWarning):
        direct = mb.evaluate(
            base[0],
            base[1].with_mean_pp("phi", None, 0.0),
            n_samples=KW["n_samples"],
            aerodynamics=mb.Aerodynamics(lift=mb.model.Polar(sin_cos=1.2, sin2_cos=1.725)),
        )
    assert remote.eps2[0] == pytest.approx(direct.residuals[1], rel=1e-12)
    assert remote.message[0].startswith("power undefined: ")  # said on the worker's rows too


@pytest.fixture
def no_work(monkeypatch, tmp_path):
    """No chunk may run, and nothing may be written under tmp_path."""

    def fail(*args):
        raise AssertionError("work started")

    monkeypatch.setattr(distributed.chunks, "run_chunk", fail)
    yield tmp_path
    assert list(tmp_path.iterdir()) == []


def test_unreachable_scheduler_is_refused_before_the_checkpoint(base, monkeypatch, no_work):
    monkeypatch.setattr(distributed, "TIMEOUT", 1.0)
    with pytest.raises(ClusterError, match="cannot reach"):
        mb.sweep(*base, VARY, client="tcp://127.0.0.1:9", checkpoint=no_work / "ck", **KW)


@pytest.mark.parametrize(
    "address, why",
    [("foo", "missing port"), ("tcp://localhost:abc", "invalid literal"), ("xyz://a:1", "scheme")],
)
def test_malformed_address_names_client(base, no_work, address, why):
    with pytest.raises(mb.InputError, match=f"client: '{address}' is not a Dask scheduler.*{why}"):
        mb.sweep(*base, VARY, client=address, checkpoint=no_work / "ck", **KW)


def test_not_a_client(base):
    with pytest.raises(mb.InputError, match="dask.distributed.Client"):
        mb.sweep(*base, VARY, client=42, **KW)


def test_missing_dask_names_the_extra(base, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(
        mb.exceptions.MissingDependencyError, match=r'pip install "mothbem\[distributed\]"'
    ):
        mb.sweep(*base, VARY, client="tcp://127.0.0.1:9", **KW)
